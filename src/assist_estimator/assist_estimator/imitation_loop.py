"""The imitation controller's loop without ROS: hand input in, end-effector command and
task state out (the imitation_controller node and ``assist sim transport`` both run it).

Inputs (stamps and ``now`` in seconds of one clock; positions in m, world frame):

- mode ``kalman`` — :meth:`ImitationLoop.estimate`: the tracker's estimate (p̂, v̂) at
  its stamp s; the hand at tick time is p̂ + v̂·(now + lookahead − s) (eqs. 2.15-2.16);
- mode ``direct`` — :meth:`ImitationLoop.pose` / :meth:`ImitationLoop.twist`: measured
  samples, paired by stamp; the hand is the previous sample (eqs. 2.1-2.4,
  :class:`~assist_estimator.imitation.DirectImitation`).

Every input goes through one :class:`~assist_common.input_guard.InputGuard`: refused
when not finite, stale on arrival (older than ``input_timeout_s``), in the future, out of
order, outside the plausible box (|x|, |y|, |z| ≤ ``hand_box_half_m`` around the seated
person) or moving faster than ``hand_max_speed_mps``·Δt + ``hand_jump_tol_m`` since the
last accepted sample (an estimate whose velocity exceeds ``hand_max_speed_mps`` is refused as well);
:meth:`ImitationLoop.refuse` counts inputs refused before (wrong frame, track lost).

Each :meth:`ImitationLoop.tick` (``now``; task time t, None before the start):

1. t unknown or < 0: ``waiting``, nothing commanded;
2. done or failed: the last command, zero velocity;
3. t > ``time_limit_s``: ``failed`` (the box was never placed);
4. the guard's hold reason (no input yet, input older than ``input_timeout_s``, a refused
   sample not yet followed by ``resume_after`` good ones): ``holding`` — the last command
   with zero velocity (``waiting`` if nothing was ever commanded); the robot never moves
   toward the person on old or implausible data;
5. otherwise command = hand + o, ramped back from the held command after a hold at
   ≤ ``resume_speed_mps`` (:class:`~assist_estimator.resume_ramp.ResumeRamp`), whatever
   held it (a refused sample, a stale or restarted stream, the start of a hold in either
   mode). In direct mode the hand is the *previous* sample (eq. 2.3), so entering a hold
   forgets the samples before it: after a stale stream the first sample back would
   otherwise target the last one before the gap, end the ramp within one step of the held
   command, and the next sample, centimetres on, would be a plain step;
6. kalman mode with ``blind_model`` ``bounded``: once no hand sample has arrived for
   ``blind_after_s`` (:meth:`ImitationLoop.measured` tells it of every sample the sensor
   delivered), the command follows the prediction for at most ``blind_travel_m`` of box
   travel, then brakes at ``blind_decel_mps2`` to rest and holds (``holding``, the reason
   says how long the hand has been unseen) until a sample arrives, then ramps back
   (:class:`~assist_estimator.blind_motion.BlindMotion`); ``constant_velocity`` (the
   thesis) follows the prediction for as long as the tracker publishes it;
7. ``done`` when :class:`~assist_estimator.placement.PlacementDetector` says the box is
   placed (the hand moved more than ``min_travel_m``, was then still for ``settle_s`` and
   the command is still, within ``tolerance_final_m``) and no ramp is under way.

Nothing here knows the person's script: the end comes from the controller's input.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from assist_common.input_guard import InputGuard, StreamSpec
from assist_common.task_status import TaskState, TaskStatus

from .blind_motion import FOLLOWING, BlindMotion
from .imitation import DirectImitation
from .placement import PlacementDetector
from .resume_ramp import ResumeRamp
from .sample_pairing import SamplePairer

ESTIMATE, POSE, TWIST = 'hand_estimate', 'hand_pose', 'hand_twist'
MODES = ('kalman', 'direct')
BLIND_MODELS = ('constant_velocity', 'bounded')


@dataclass(frozen=True)
class ImitationConfig:
    mode: str                          # 'kalman' | 'direct'
    offset: tuple[float, float, float]  # o, m
    period_s: float                    # nominal tick period, s (the ramp's step)
    input_timeout_s: float             # older input is stale, s
    settle_s: float                    # w of the placement test, s
    tolerance_final_m: float           # tol of the placement test, m
    time_limit_s: float                # not placed by then: failed, s
    lookahead_s: float = 0.0           # kalman: predict the hand this far ahead, s
    hand_max_speed_mps: float = 2.0    # plausible hand speed (the scenarios: ≤ 0.2 m/s)
    hand_jump_tol_m: float = 0.1       # on top of speed·Δt (tremor: σ 1 cm per sample)
    hand_box_half_m: float = 2.0       # plausible hand positions: a cube around the person
    resume_speed_mps: float = 0.3      # ramp speed after a hold (> the hand's to catch it)
    min_travel_m: float = 0.1          # the hand must have carried the box this far
    resume_after: int = 3              # good samples after a refused one before acting again
    blind_model: str = 'constant_velocity'   # kalman: what the box does while the hand is unseen
    blind_after_s: float = 0.15        # no sample for this long: blind, s
    blind_travel_m: float = 0.01       # bounded: box travel allowed blind, m
    blind_decel_mps2: float = 1.0      # bounded: then to rest at this deceleration, m/s²

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f'mode must be one of {MODES}, got {self.mode!r}')
        if self.blind_model not in BLIND_MODELS:
            raise ValueError(f'blind_model must be one of {BLIND_MODELS}, got {self.blind_model!r}')
        for name in ('period_s', 'input_timeout_s', 'settle_s', 'tolerance_final_m', 'time_limit_s',
                     'hand_max_speed_mps', 'hand_box_half_m', 'resume_speed_mps', 'blind_after_s',
                     'blind_decel_mps2'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f'{name} must be finite and > 0, got {v}')
        for name in ('lookahead_s', 'hand_jump_tol_m', 'min_travel_m', 'blind_travel_m'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f'{name} must be finite and >= 0, got {v}')

    @classmethod
    def from_params(cls, p, period_s: float | None = None, **node_level) -> 'ImitationConfig':
        """From :class:`~assist_common.params.transport.TransportParams`; ``period_s``
        defaults to 1 / imitation.rate_hz; ``node_level``: the node's own knobs."""
        im = p.imitation
        b = im.blind
        return cls(mode=im.mode, offset=tuple(float(x) for x in p.box.offset),
                   period_s=float(period_s) if period_s is not None else 1.0 / im.rate_hz,
                   input_timeout_s=im.input_timeout_s, settle_s=im.settle_s,
                   tolerance_final_m=im.tolerance_final_m, time_limit_s=p.time_limit_s,
                   blind_model=b.model, blind_after_s=b.after_s, blind_travel_m=b.travel_m,
                   blind_decel_mps2=b.decel_mps2, **node_level)


@dataclass(frozen=True)
class ImitationStep:
    """One tick's outcome. ``position`` None: command nothing (nothing usable yet)."""

    state: TaskState
    reason: str
    t: float | None
    position: np.ndarray | None = None
    velocity: np.ndarray | None = None
    ramping: bool = False
    input_age_s: float = math.inf
    values: dict = field(default_factory=dict)


class ImitationLoop:
    def __init__(self, cfg: ImitationConfig) -> None:
        self.cfg = cfg
        self.offset = np.asarray(cfg.offset, float).reshape(3)
        b = cfg.hand_box_half_m
        box = ([-b] * 3, [b] * 3)
        hand = dict(max_speed=cfg.hand_max_speed_mps, jump_tol=cfg.hand_jump_tol_m, box=box)
        vmax = cfg.hand_max_speed_mps
        if cfg.mode == 'kalman':
            streams = {ESTIMATE: StreamSpec(cfg.input_timeout_s, **hand)}
        else:
            streams = {POSE: StreamSpec(cfg.input_timeout_s, **hand),
                       TWIST: StreamSpec(cfg.input_timeout_s, required=False, box=([-vmax] * 3, [vmax] * 3))}
        self.guard = InputGuard(streams, resume_after=cfg.resume_after)
        self.direct = DirectImitation(self.offset)
        self.pairer = SamplePairer(need_twist=True)
        self.ramp = ResumeRamp(cfg.resume_speed_mps, cfg.period_s)
        self.placement = PlacementDetector(cfg.settle_s, cfg.tolerance_final_m, cfg.min_travel_m)
        self.blind = (BlindMotion(cfg.blind_travel_m, cfg.blind_decel_mps2, cfg.period_s)
                      if cfg.mode == 'kalman' and cfg.blind_model == 'bounded' else None)
        self._seen: float | None = None                # stamp of the newest hand sample delivered
        self._velocity = np.zeros(3)                   # last commanded velocity, m/s
        self.blind_ticks = 0
        self._estimate: tuple[float, np.ndarray, np.ndarray] | None = None
        self.command: np.ndarray | None = None        # last commanded position, m
        self.state = TaskState.WAITING
        self.reason = 'waiting for the task start'
        self.holding_ticks = 0
        self.done_at: float | None = None

    # -- inputs ------------------------------------------------------------------
    def estimate(self, stamp: float, position, velocity, now: float) -> bool:
        """Kalman mode: the tracker's estimate at ``stamp``. False when refused."""
        v = np.asarray(velocity, float).reshape(3)
        if not np.all(np.isfinite(v)):
            self.guard.reject(ESTIMATE, 'velocity is not finite')
            return False
        speed = float(np.linalg.norm(v))
        if speed > self.cfg.hand_max_speed_mps:
            self.guard.reject(ESTIMATE, f'velocity {speed:.2f} m/s above the plausible '
                                        f'{self.cfg.hand_max_speed_mps} m/s')
            return False
        p = np.asarray(position, float).reshape(3)
        if not self.guard.accept(ESTIMATE, stamp, p, now):
            return False
        self._estimate = (float(stamp), p.copy(), v.copy())
        return True

    def pose(self, stamp: float, position, now: float) -> bool:
        """Direct mode: a measured hand position sampled at ``stamp``."""
        return self._direct(POSE, stamp, position, now, self.pairer.add_pose)

    def twist(self, stamp: float, velocity, now: float) -> bool:
        """Direct mode: the measured hand velocity of the sample at ``stamp``."""
        return self._direct(TWIST, stamp, velocity, now, self.pairer.add_twist)

    def _direct(self, stream: str, stamp: float, vector, now: float, add) -> bool:
        """``vector`` (3,) of ``stream`` through the guard, then paired by ``add`` into the
        samples of the direct estimate; False when the guard refuses it."""
        x = np.asarray(vector, float).reshape(3)
        if not self.guard.accept(stream, stamp, x, now):
            return False
        for s in add(float(stamp), x):
            self.direct.add_sample(*s)
        return True

    def measured(self, stamp: float, now: float) -> None:
        """A hand sample taken at ``stamp`` was delivered (whatever the tracker makes of it):
        the hand is being measured."""
        if math.isfinite(stamp) and stamp <= now + 0.05 and (self._seen is None or stamp > self._seen):
            self._seen = float(stamp)

    def refuse(self, stream: str, reason: str) -> None:
        """An input refused before it got here (wrong frame, track lost): hold as for any refusal."""
        self.guard.reject(stream, reason)

    @property
    def streams(self) -> tuple[str, ...]:
        return tuple(self.guard.streams)

    @property
    def input_stream(self) -> str:
        return ESTIMATE if self.cfg.mode == 'kalman' else POSE

    # -- loop --------------------------------------------------------------------
    def _hand(self, now: float) -> tuple[np.ndarray, np.ndarray] | None:
        if self.cfg.mode == 'kalman':
            if self._estimate is None:
                return None
            stamp, p, v = self._estimate
            return p + v * (now + self.cfg.lookahead_s - stamp), v
        return self.direct.hand()

    def _step(self, state: TaskState, reason: str, t, position=None, velocity=None, **kw) -> ImitationStep:
        self.state, self.reason = state, reason
        return ImitationStep(state, reason, t, position, velocity, values=self.values(), **kw)

    def _held(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        return (None, None) if self.command is None else (self.command.copy(), np.zeros(3))

    def replan_from(self, position) -> None:
        """The arm stands at ``position`` [m] after it was moved without this loop (the UR
        program ran again): the command starts there and ramps to the hand."""
        p = np.asarray(position, float).reshape(3)
        if np.all(np.isfinite(p)) and not self.state.terminal:
            self.command = p.copy()
            self.ramp.engage()

    def tick(self, now: float, t: float | None, stop_reason: str | None = None) -> ImitationStep:
        """``stop_reason``: the graph is stopped (:class:`~assist_common.graph_stop.StopLatch`):
        the command is held, velocity zero, state ``stopped``; after it the command ramps back."""
        cfg = self.cfg
        age = self.guard.age(self.input_stream, now)
        if self.state.terminal:
            return self._step(self.state, self.reason, t, *self._held(), input_age_s=age)
        if stop_reason is not None:
            self.placement.reset()
            if self.state is TaskState.RUNNING:
                self.direct = DirectImitation(self.offset)
            self.ramp.engage()
            return self._step(TaskState.STOPPED, stop_reason, t, *self._held(), input_age_s=age)
        if t is None or t < 0:
            return self._step(TaskState.WAITING, 'waiting for the task start', t, input_age_s=age)
        if t > cfg.time_limit_s:
            return self._step(TaskState.FAILED, f'time limit {cfg.time_limit_s:g} s reached before the box '
                              'was placed', t, *self._held(), input_age_s=age)
        reason = self.guard.hold_reason(now)
        hand = None
        if reason is None:
            hand = self._hand(now)
            if hand is None:
                reason = 'no hand sample yet'
            elif not (np.all(np.isfinite(hand[0])) and np.all(np.isfinite(hand[1]))):
                reason = 'hand state not finite'
        if reason is not None:
            self.placement.reset()
            if self.state is TaskState.RUNNING:              # a hold begins: the samples
                self.direct = DirectImitation(self.offset)      # before it are forgotten
            if self.command is None:
                return self._step(TaskState.WAITING, reason, t, input_age_s=age)
            if self.blind is not None:
                self.blind.stop()
            self._velocity = np.zeros(3)
            self.ramp.engage()
            self.holding_ticks += 1
            return self._step(TaskState.HOLDING, reason, t, *self._held(), input_age_s=age)
        p_hand, v_hand = hand
        unseen = math.inf if self._seen is None else now - self._seen
        if self.blind is not None and self.command is not None and unseen > cfg.blind_after_s:
            return self._blind_step(t, p_hand, v_hand, unseen, age)
        if self.blind is not None and self.blind.active:
            self.blind.stop()
            self.ramp.engage()                      # the hand is back: ramp to it
        position, velocity = self.ramp.step(self.command, p_hand + self.offset, v_hand)
        self.command = position.copy()
        self._velocity = np.asarray(velocity, float).copy()
        ramping = self.ramp.active
        placed = self.placement.add(t, p_hand, position)
        if placed and not ramping:
            self.done_at = t
            return self._step(TaskState.DONE, f'box placed: the hand moved {self.placement.travel:.2f} m and '
                              f'was still for {self.placement.still_for(t):.2f} s, the target settled',
                              t, position, np.zeros(3), input_age_s=age)
        reason = f'resuming: ramping to the hand at {cfg.resume_speed_mps:g} m/s' if ramping else ''
        return self._step(TaskState.RUNNING, reason, t, position, velocity, ramping=ramping, input_age_s=age)

    def _blind_step(self, t: float, p_hand, v_hand, unseen: float, age: float) -> ImitationStep:
        """Item 6 of the module doc: the hand unseen for ``unseen`` s."""
        b = self.blind
        if not b.active:
            b.start(self._velocity)
        self.blind_ticks += 1
        self.placement.reset()
        position, velocity = b.step(self.command, p_hand + self.offset, v_hand)
        self.command = position.copy()
        self._velocity = velocity.copy()
        if b.phase == FOLLOWING:
            return self._step(TaskState.RUNNING, f'hand unseen for {unseen:.2f} s: following the prediction '
                              f'({b.travel:.3f} of {b.budget:g} m)', t, position, velocity, input_age_s=age)
        self.holding_ticks += 1
        return self._step(TaskState.HOLDING, f'hand unseen for {unseen:.2f} s: box {b.phase} after '
                          f'{b.travel:.3f} m blind, until the hand is measured again', t, position, velocity,
                          input_age_s=age)

    # -- status ------------------------------------------------------------------
    def values(self) -> dict:
        pl = self.placement
        return {'mode': self.cfg.mode, 'holds': self.holding_ticks, 'ramping': self.ramp.active,
                'blind': self.blind.phase if self.blind is not None and self.blind.active else '',
                'hand_moved': pl.moved, 'hand_travel_m': round(pl.travel, 4),
                'done_at_s': self.done_at}

    def task_status(self, step: ImitationStep) -> TaskStatus:
        values = dict(step.values)
        if math.isfinite(step.input_age_s):
            values['input_age_s'] = round(step.input_age_s, 4)
        return TaskStatus(step.state, step.reason, step.t, self.guard.rejected, values)
