"""The simulated person of any task: ground truth at time t, and 'as measured'.

``HumanSim.for_task(task, params)`` builds the task's motion model. ``truth(t)``
is the snapshot at task time t [s]; ``measured(k)`` is measurement sample k
(taken at t_k = k / rate) with white noise on every position, velocity and path
point, or ``None`` during a dropout. Deterministic for a given seed.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol


from .dressing_arm import DressingArm
from .feeding_scene import FeedingScene
from .glass_reference import GlassReference
from .measurement import MeasurementModel, dropout_windows
from .snapshot import Snapshot
from .transport_path import TransportHand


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
            m = p.human.measurement
            return cls(task, FeedingScene.from_params(p),
                       MeasurementModel(m.rate_hz, m.noise_std_m, dropout_windows(m.dropouts), p.seed))
        if task == 'dressing':
            m = p.measurement
            return cls(task, DressingArm.from_params(p),
                       MeasurementModel(m.rate_hz, m.noise_std_m, dropout_windows(m.dropouts), p.seed))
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
