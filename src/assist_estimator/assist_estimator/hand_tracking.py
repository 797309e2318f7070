"""The hand_tracker node's logic without ROS: measured samples in, estimate and status out.

Samples (stamps and ``now`` in seconds of one clock; positions m, velocities m/s, world)
are checked before the filter sees them, in two kinds:

- **timing** — older than ``stale_after_s`` on arrival, more than ``FUTURE_TOLERANCE_S``
  in the future, or going back against the stream's last accepted stamp: the sample is
  dropped and counted, like a missing one (the filter predicts over it, eq. 2.16). A late
  sample says nothing against the source, and a loaded machine delivers some late;
- **content** — through one :class:`~assist_common.input_guard.InputGuard`: ``pose``
  refused when not finite, outside the plausible box (|x|, |y|, |z| ≤ ``box_half_m``
  around the seated person) or farther from the last accepted position than
  ``max_speed_mps``·Δt + ``jump_tol_m``; ``twist`` (H = I only) when not finite or a
  component beyond ±``max_speed_mps``; a wrong frame or a pose whose quaternion is not
  unit (:meth:`HandTracker.refuse`, ``frame`` / ``orientation``) too.

This is the plausibility bound the Mahalanobis gate of
:class:`~assist_estimator.hand_kalman.HandKalman` cannot give: with a large R (r = 10)
a 10 m jump is only ~3σ, passes a 5σ gate and drags the estimate metres off; here it is
refused outright, and a sustained jump is refused as long as it lasts (the track is
then lost after ``kf.lost_after_s`` and restarts on plausible samples). Accepted samples
are paired by stamp (:class:`~assist_estimator.sample_pairing.SamplePairer`) and fused.

:meth:`HandTracker.output` at a publish time gives the estimate predicted to it, or None:

- no sample yet (``waiting``), the track lost (``holding``, nothing published, so the
  consumer's input goes stale and it holds);
- the input stale: no accepted pose for longer than ``stale_after_s`` (a dropout, a
  stopped or restarting publisher): ``holding`` with the reason, for /diagnostics — the
  prediction is still published (eq. 2.16 bridges a dropout; the transport graph's 1 s one
  is bridged by design) until the track is lost after ``kf.lost_after_s``;
- a content refusal not yet followed by ``resume_after`` good samples (``holding``): the
  estimate is withheld — samples accepted meanwhile are still fused, but the source has
  just produced garbage, so the track is not handed on until the source has proven itself
  again (every controller's policy: a refused input holds at the next tick);
- otherwise the prediction (``running``; filter status ``tracking`` or ``predicting``
  through a dropout).

Rejections are counted by reason: ``frame``, ``orientation``, ``nonfinite``, ``stale``,
``future``, ``out_of_order``, ``implausible`` (box or jump), ``no_twist``, plus the filter's own
(``gated`` …); ``rejected_inputs`` is their sum.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from assist_common.input_guard import InputGuard, StreamSpec
from assist_common.task_status import TaskState, TaskStatus

from .hand_kalman import Estimate, HandKalman
from .sample_pairing import SamplePairer

POSE, TWIST = 'pose', 'twist'
FUTURE_TOLERANCE_S = 0.05
REASONS = ('frame', 'orientation', 'nonfinite', 'stale', 'future', 'out_of_order', 'implausible', 'no_twist')


def reason_code(text: str) -> str:
    """The counter a refusal of :class:`InputGuard` goes to, from its reason text."""
    t = text.lower()
    for needle, code in (('frame', 'frame'), ('not finite', 'nonfinite'), ('in the future', 'future'),
                         ('old (timeout', 'stale'), ('goes back', 'out_of_order'),
                         ('plausible box', 'implausible'), ('jumps by', 'implausible')):
        if needle in t:
            return code
    return 'other'


@dataclass(frozen=True)
class HandTrackerConfig:
    stale_after_s: float = 0.5     # older samples are refused on arrival, s
    max_speed_mps: float = 2.0     # plausible hand speed (the scenarios: ≤ 0.2 m/s)
    jump_tol_m: float = 0.1        # on top of speed·Δt (tremor σ 1 cm)
    box_half_m: float = 2.0        # plausible hand positions: a cube around the person, m
    resume_after: int = 3          # good samples after a refused one before publishing again


@dataclass(frozen=True)
class TrackerOutput:
    estimate: Estimate | None      # what to publish (None: nothing)
    state: TaskState
    reason: str
    filter_status: str             # init | tracking | predicting | lost
    values: dict = field(default_factory=dict)


class HandTracker:
    def __init__(self, kf: HandKalman, cfg: HandTrackerConfig = HandTrackerConfig()) -> None:
        self.kf, self.cfg = kf, cfg
        self.use_twist = kf.measure == 'position_velocity'
        b, v = cfg.box_half_m, cfg.max_speed_mps
        # timing (stale, future, order) is checked first in _timing: the guard only refuses content
        streams = {POSE: StreamSpec(cfg.stale_after_s, required=False, max_speed=v, jump_tol=cfg.jump_tol_m,
                                    box=([-b] * 3, [b] * 3))}
        if self.use_twist:
            streams[TWIST] = StreamSpec(cfg.stale_after_s, required=False, box=([-v] * 3, [v] * 3))
        self.guard = InputGuard(streams, future_tolerance_s=FUTURE_TOLERANCE_S, resume_after=cfg.resume_after)
        self.pairer = SamplePairer(need_twist=self.use_twist)
        self.refused = {r: 0 for r in REASONS}
        self.last_refusal = ''

    # -- inputs ------------------------------------------------------------------
    def _count(self, code: str, text: str) -> None:
        self.refused[code] = self.refused.get(code, 0) + 1
        self.last_refusal = text

    def refuse(self, stream: str, code: str, text: str) -> None:
        """A message refused before its content was read (wrong frame)."""
        self.guard.reject(stream, text)
        self._count(code, f'{stream}: {text}')

    def _timing(self, stream: str, stamp: float, now: float) -> tuple[str, str] | None:
        if not math.isfinite(stamp):
            return None                                  # a content fault: the guard refuses it
        if stamp > now + FUTURE_TOLERANCE_S:
            return 'future', f'{stream}: stamp is {stamp - now:.3f} s in the future'
        if now - stamp > self.cfg.stale_after_s:
            return 'stale', f'{stream}: stamp is {now - stamp:.3f} s old (timeout {self.cfg.stale_after_s} s)'
        last = self.guard.stamp(stream)
        if last is not None and stamp < last:
            return 'out_of_order', f'{stream}: stamp goes back by {last - stamp:.3f} s'
        return None

    def _accept(self, stream: str, stamp: float, value, now: float) -> bool:
        late = self._timing(stream, float(stamp), now)
        if late is not None:
            self._count(*late)
            return False
        if self.guard.accept(stream, stamp, value, now):
            return True
        text = self.guard.last_reject or stream
        self._count(reason_code(text), text)
        return False

    def add_pose(self, stamp: float, position, now: float) -> list:
        """A measured position; returns the filter's outcomes of the samples it completed."""
        p = np.asarray(position, float).reshape(3)
        if not self._accept(POSE, stamp, p, now):
            return []
        return self._fuse(self.pairer.add_pose(float(stamp), p), now)

    def add_twist(self, stamp: float, velocity, now: float) -> list:
        if not self.use_twist:
            return []
        v = np.asarray(velocity, float).reshape(3)
        if not self._accept(TWIST, stamp, v, now):
            return []
        return self._fuse(self.pairer.add_twist(float(stamp), v), now)

    def _fuse(self, samples, now: float) -> list:
        out = []
        for t, p, v in samples:
            if self.use_twist and v is None:
                self._count('no_twist', f'no twist for the pose at {t:.3f}')
                continue
            out.append(self.kf.update(t, p, v, now=now))
        return out

    # -- output ------------------------------------------------------------------
    @property
    def rejected(self) -> dict[str, int]:
        """Every refusal by reason: this module's and the filter's."""
        out = dict(self.refused)
        for k, n in self.kf.counters.rejected.items():
            out[k] = out.get(k, 0) + n
        return out

    def output(self, now: float) -> TrackerOutput:
        if not self.kf.initialised:
            return TrackerOutput(None, TaskState.WAITING, 'no hand sample yet', 'init', self.values('init'))
        est = self.kf.predict_to(now)
        status = est.status
        hold = self.guard.hold_reason(now)
        if status == 'lost':
            return TrackerOutput(None, TaskState.HOLDING, f'track lost: no accepted sample for '
                                 f'{est.age_s:.2f} s (> {self.kf.lost_after_s} s)', status, self.values(status))
        if hold is not None:
            return TrackerOutput(None, TaskState.HOLDING, f'estimate withheld: {hold}', status,
                                 self.values(status))
        age = self.guard.age(POSE, now)
        if age > self.cfg.stale_after_s:
            return TrackerOutput(est, TaskState.HOLDING, f'input stale: newest accepted pose {age:.2f} s old '
                                 f'(> {self.cfg.stale_after_s} s); predicting, track lost after '
                                 f'{self.kf.lost_after_s} s', status, self.values(status))
        reason = '' if status == 'tracking' else f'predicting: last sample {est.age_s:.2f} s ago'
        return TrackerOutput(est, TaskState.RUNNING, reason, status, self.values(status))

    def values(self, status: str) -> dict:
        c = self.kf.counters
        rejected = self.rejected
        return {'status': status, 'accepted': c.accepted,
                **{f'rejected_{k}': n for k, n in rejected.items()},
                'covariance_repairs': c.repaired, 'covariance_resets': c.resets, 'track_restarts': c.restarts}

    def task_status(self, out: TrackerOutput, t: float | None = None, **more) -> TaskStatus:
        return TaskStatus(out.state, out.reason, t, sum(self.rejected.values()), {**out.values, **more})
