"""The simulated person of any task: ground truth at time t, and 'as measured'.

``HumanSim.for_task(task, params)`` builds the task's motion model. ``truth(t)``
is the snapshot at task time t [s]; ``measured(k)`` is measurement sample k
(taken at t_k = k / rate) with white noise on every position, velocity and path
point, or ``None`` when it is lost (dropout window or ``dropout_prob``).
:class:`MeasuredFeed` hands the samples out as a subscriber of human_sim's
``/human/measured/...`` receives them: sample k at t_k + latency_s, stamped t_k.
Deterministic for a given seed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol


from .dressing_arm import DressingArm
from .feeding_scene import FeedingScene
from .glass_reference import GlassReference
from .measurement import MeasurementModel, dropout_windows
from .sample_schedule import SampleSchedule
from .snapshot import Snapshot
from .transport_path import TransportHand


def _measurement(m, seed: int) -> MeasurementModel:
    """From :class:`assist_common.params.base.Measurement`."""
    return MeasurementModel(m.rate_hz, m.noise_std_m, dropout_windows(m.dropouts), seed,
                            m.latency_s, m.dropout_prob)


class MotionModel(Protocol):
    def snapshot(self, t: float) -> Snapshot: ...


@dataclass(frozen=True)
class HumanSim:
    task: str
    motion: Any
    measurement: MeasurementModel

    @classmethod
    def for_task(cls, task: str, p) -> 'HumanSim':
        if task == 'feeding':
            return cls(task, FeedingScene.from_params(p), _measurement(p.human.measurement, p.seed))
        if task == 'dressing':
            return cls(task, DressingArm.from_params(p), _measurement(p.measurement, p.seed))
        if task == 'transport':
            hand = TransportHand.from_params(p)
            return cls(task, hand, hand.measurement)
        if task == 'glass':
            return cls(task, GlassReference.from_params(p),
                       MeasurementModel(p.reference.rate_hz, 0.0, (), p.seed))
        raise ValueError(f'unknown task {task!r}')

    def truth(self, t: float) -> Snapshot:
        return self.motion.snapshot(max(t, 0.0))

    def measured(self, k: int) -> Snapshot | None:
        m = self.measurement
        if m.dropped(k):
            return None
        s = self.truth(m.sample_time(k))
        for name, (pos, quat) in s.poses.items():
            s.poses[name] = (pos + m.noise(f'{name}/pose', k), quat)
        for name, vel in s.twists.items():
            s.twists[name] = vel + m.noise(f'{name}/twist', k)
        for name, pts in s.paths.items():
            s.paths[name] = pts + m.noise(f'{name}/path', k, pts.size).reshape(pts.shape)
        return s

    def measured_until(self, t: float) -> list[Snapshot]:
        """All measurement samples taken in [0, t], dropouts left out."""
        out = []
        for k in range(self.measurement.samples_until(t)):
            s = self.measured(k)
            if s is not None:
                out.append(s)
        return out


class MeasuredFeed:
    """What a subscriber of ``/human/measured/...`` has received by task time t (no ROS).

    Sample k (taken at t_k = k / rate_hz, stamped t_k) arrives at t_k + latency_s, once,
    in order; lost samples never arrive. :meth:`arrived` returns the samples that
    arrived in (t_prev, t] of the previous call (the first call: in [0, t]); each
    snapshot's ``t`` is its stamp. The human_sim node publishes on the same schedule.
    """

    def __init__(self, sim: HumanSim):
        self.sim = sim
        self.schedule = SampleSchedule(sim.measurement.rate_hz, math.inf)

    def arrived(self, t: float) -> list[Snapshot]:
        out = []
        for k in self.schedule.due(t - self.sim.measurement.latency_s):
            s = self.sim.measured(k)
            if s is not None:
                out.append(s)
        return out
