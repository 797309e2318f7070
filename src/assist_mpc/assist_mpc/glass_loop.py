"""The glass loop of slosh_mpc, without ROS: from the latest reference, hand velocity and
glass state to the next force on the glass - or a braking hold, with the reason.

Inputs (each a stream of :class:`~assist_common.input_guard.InputGuard`, stamps and ``now``
in seconds of the node clock):

- ``reference``: the hand's x relative to ``glass.start`` [m] (:meth:`GlassLoop.reference`),
  plausible when |z| ≤ ``x_abs_m`` and the whole hand position lies in the workspace,
  |p_i| ≤ ``workspace_half_m`` in world (a hand 5 m below the seat is refused even where
  its x is fine); timeout ``mpc.input_timeout_s``;
- ``twist``: the hand's velocity along x [m/s] (:meth:`GlassLoop.reference_twist`),
  plausible when |v| ≤ ``hand_speed_abs_mps`` (3 m/s); same timeout; required in
  ``predicted`` mode;
- ``glass`` and ``slosh``: the glass state s = [x, ẋ, θ, θ̇] from the joint state
  ``glass_x``, ``slosh_theta`` (:meth:`GlassLoop.glass_joint_state`). Refused when a name is
  missing, the lengths differ, a number is not finite, the stamp is stale / ahead / goes
  back, |x| > ``x_abs_m``, |ẋ| > ``speed_abs_mps``, |θ| > ``theta_abs_rad``,
  |θ̇| > ``theta_rate_abs``, or x (θ) moved since the last accepted sample by more than
  ``speed_abs_mps`` (``theta_rate_abs``) × Δt + tolerance. Timeout ``state_timeout_s``.

Each tick (:meth:`GlassLoop.tick`, at task time t):

1. before the start: ``waiting``, no output;
2. the state the force will act on, ŝ(now): the newest accepted glass sample propagated
   from its stamp to now with the nonlinear model (eqs. 2.44–2.45) and the force sent
   since (the sim's zero-order hold); without a new sample, ŝ is dead-reckoned from the
   previous tick with the force sent since;
3. spill is judged on the *measured* state (the newest accepted sample, never the
   prediction): |θ| > θ_max → ``failed`` (sticky); past ``time_limit_s`` → ``failed``;
4. ``failed``: brake (:class:`~assist_mpc.glass_brake.SloshBrake` on ŝ) until the glass
   is at rest; an input the guard holds on (missing, stale, refused and not yet recovered
   by ``resume_after`` good samples): brake, ``holding`` with the guard's reason;
   else one MPC step on ŝ and the reference horizon, and :class:`GlassSettle` says
   ``running`` or ``done`` (``done`` is sticky); the first MPC steps after a hold track a
   reference that starts at the glass and joins the live one at ≤ v_max/2
   (:class:`~assist_mpc.resume_reference.ResumeReference`); with ``spill``
   (:class:`~assist_mpc.spill_limits.SpillLimits`, ``mpc.limits: fill_level``) the reference
   is slowed to what the glass may follow (:class:`~assist_mpc.reference_governor.ReferenceGovernor`,
   restarted at the glass after a hold), and a move that cannot fit the time limit within
   those limits is ``infeasible`` from the first tick, with the reason, while the glass
   goes on at its limits;
5. the force is clamped to ±``force_abs_n`` (a non-finite one becomes 0);
6. the end-effector target to publish: the glass position x̂ kept continuous at
   ≤ ``target_speed_mps`` (:class:`~assist_mpc.continuous_target.ContinuousTarget`: the
   estimate snaps back to a measurement after a gap, the glass does not).

Braking prescribes the glass a deceleration (at most 2 a_safe, a_safe = ¼ g tan θ_max) and
computes the force for it from the model, so the glass never speeds up while it holds (the water
cannot drag it) and the slosh is not pumped (see :mod:`assist_mpc.glass_brake`); the brake's
hold time is the time since the previous tick, so a late loop does not make it overshoot.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from assist_common.clamp import elapsed
from assist_common.input_guard import InputGuard, StreamSpec
from assist_common.task_status import TaskState, TaskStatus

from .cart_pendulum import CartPendulum
from .continuous_target import ContinuousTarget
from .glass_brake import SloshBrake
from .glass_settle import GlassSettle
from .reference_governor import ReferenceGovernor
from .resume_reference import ResumeReference
from .slosh_mpc import MpcStep, SloshMpc, reference_horizon
from .spill_limits import SpillLimits

JOINTS = ('glass_x', 'slosh_theta')
PROPAGATION_STEP_S = 0.002     # RK4 step of the delay compensation (the plant's step)


def default_force_limit(model: CartPendulum) -> float:
    """F_max = (M + m) g tan θ_max [N] (4.20 N for the thesis glass): the force whose
    sustained acceleration g tan θ_max alone tilts the water's surface to the spill angle,
    so no sustained push beyond it can be part of a motion that keeps the water in. It is 1.5× the
    largest force the MPC asks for in the contract scenarios (2.75 N on the 1 m step) and
    4× the hold's braking force (M + m) a_safe, so it binds only on a fault."""
    return (model.M + model.m) * model.g * math.tan(model.theta_max)


@dataclass(frozen=True)
class GlassLimits:
    """What the loop believes of its inputs and allows itself (SI).

    ``x_abs_m``: |x| of the glass and |z| of the reference (relative to glass.start); the
    params allow |x_final| ≤ 5 m, +1 m. ``speed_abs_mps``: |ẋ|, 4 v_max. ``theta_abs_rad``:
    |θ| ≤ π/2 (the surface cannot tilt past vertical; a spill is judged far below, at
    θ_max). ``theta_rate_abs``: |θ̇| ≤ ω_n π/2 [rad/s], the slosh mode swinging at that
    amplitude. ``hand_speed_abs_mps``: a hand reference faster than 3 m/s is a bad sample
    (the contract scenarios' fastest reference peaks at 1.5 m/s, the smooth 0 → 2 m in
    2.5 s of ``fast``; a person's hand carrying a glass moves at ≤ 0.5 m/s: 2× margin on the
    fastest). ``workspace_half_m``: every coordinate of the hand reference within ± this of
    the seat (world origin) [m], as the planners' ``input_box_m``.
    ``jump_tol_m`` / ``jump_tol_rad``: tolerance on top of speed × Δt between samples.
    ``force_abs_n``: the command bound (:func:`default_force_limit`).
    ``target_speed_mps``: the published target's speed bound, 2 v_max."""

    force_abs_n: float
    speed_abs_mps: float
    theta_rate_abs: float
    target_speed_mps: float = 1.0
    x_abs_m: float = 6.0
    theta_abs_rad: float = math.pi / 2
    hand_speed_abs_mps: float = 3.0
    workspace_half_m: float = 3.0
    jump_tol_m: float = 0.01
    jump_tol_rad: float = 0.02

    @classmethod
    def from_model(cls, model: CartPendulum, v_max: float, **over) -> 'GlassLimits':
        kw = dict(force_abs_n=default_force_limit(model), speed_abs_mps=4.0 * v_max,
                  theta_rate_abs=model.natural_frequency * math.pi / 2, target_speed_mps=2.0 * v_max)
        kw.update(over)
        return cls(**kw)


@dataclass(frozen=True)
class LoopConfig:
    """Times [s] and the reference mode of the loop (from GlassParams and node parameters)."""

    dt: float
    horizon: int
    reference_mode: str
    input_timeout_s: float
    state_timeout_s: float
    time_limit_s: float
    resume_after: int = 3

    @classmethod
    def from_params(cls, p, state_timeout_s: float, **over) -> 'LoopConfig':
        kw = dict(dt=p.dt, horizon=p.mpc.horizon, reference_mode=p.mpc.reference_mode,
                  input_timeout_s=p.mpc.input_timeout_s, state_timeout_s=state_timeout_s,
                  time_limit_s=p.time_limit_s)
        kw.update(over)
        return cls(**kw)


@dataclass
class LoopOutput:
    """One tick: ``force`` [N] to send (None: send nothing yet), ``estimate`` ŝ(now)
    (None: no glass state yet), the state and its reason, the MPC step if one ran, and
    ``target`` (x, ẋ) [m, m/s] relative to glass.start to publish (continuous; None with
    no estimate)."""

    force: float | None
    estimate: np.ndarray | None
    state: TaskState
    reason: str
    step: MpcStep | None = None
    target: tuple[float, float] | None = None


class GlassLoop:
    def __init__(self, model: CartPendulum, mpc: SloshMpc, cfg: LoopConfig, limits: GlassLimits,
                 settle: GlassSettle | None = None, spill: SpillLimits | None = None):
        self.model, self.mpc, self.cfg, self.lim = model, mpc, cfg, limits
        self.spill = spill
        self.governor = (ReferenceGovernor(spill.speed_mps, spill.accel_mps2, cfg.dt, spill.smooth_s)
                         if spill is not None else None)
        self.settle = settle or GlassSettle()
        self.brake = SloshBrake(model, cfg.dt, limits.force_abs_n)
        self.target = ContinuousTarget(limits.target_speed_mps)
        self._t_tick: float | None = None     # now of the previous tick: the last force's hold
        self.resume = ResumeReference(0.5 * mpc.cfg.v_max, cfg.dt)
        self._ran = False                     # the MPC has run (a later hold ends in a resume)
        self._held_after_running = False
        ref_to = cfg.input_timeout_s
        self.guard = InputGuard({
            'reference': StreamSpec(ref_to, box=([-limits.x_abs_m], [limits.x_abs_m])),
            'twist': StreamSpec(ref_to, required=cfg.reference_mode == 'predicted',
                                box=([-limits.hand_speed_abs_mps], [limits.hand_speed_abs_mps])),
            'glass': StreamSpec(cfg.state_timeout_s, max_speed=limits.speed_abs_mps,
                                jump_tol=limits.jump_tol_m, box=([-limits.x_abs_m], [limits.x_abs_m])),
            'slosh': StreamSpec(cfg.state_timeout_s, max_speed=limits.theta_rate_abs,
                                jump_tol=limits.jump_tol_rad,
                                box=([-limits.theta_abs_rad], [limits.theta_abs_rad])),
        }, resume_after=cfg.resume_after)
        self.measured: tuple[np.ndarray, float] | None = None    # newest accepted (s, stamp)
        self._based_on: float | None = None                      # stamp ŝ was last based on
        self.estimate: np.ndarray | None = None
        self._t_est: float | None = None
        self.f_sent = 0.0
        self.state = TaskState.WAITING
        self.reason = 'waiting for task start'
        self.t: float | None = None
        self.last_step: MpcStep | None = None
        self.solve_times: deque[float] = deque(maxlen=1000)
        self.clamped = 0
        self.holding_ticks = 0

    # -- inputs ------------------------------------------------------------------
    def reference(self, stamp: float, z: float, now: float, position=None) -> bool:
        """The hand's x relative to glass.start [m], measured at ``stamp``; ``position``: the
        hand's whole position in world [m] (checked against the workspace box)."""
        if position is not None:
            p = np.asarray(position, float).ravel()
            b = self.lim.workspace_half_m
            if p.shape != (3,) or not np.all(np.abs(p) <= b):       # NaN fails too
                self.reject('reference', f'hand position {np.round(p, 3).tolist()} outside the '
                                         f'workspace (|p_i| <= {b:g} m)')
                return False
        return self.guard.accept('reference', stamp, np.array([z], float), now)

    def reference_twist(self, stamp: float, v: float, now: float) -> bool:
        """The hand's velocity along x [m/s]."""
        return self.guard.accept('twist', stamp, np.array([v], float), now)

    def reject(self, stream: str, reason: str) -> None:
        """A message refused before it got here (wrong frame, bad quaternion, NaN twist)."""
        self.guard.reject(stream, reason)

    def glass_joint_state(self, stamp: float, names, position, velocity, now: float) -> bool:
        """A ``/glass/joint_states`` sample (see the module doc for what is refused)."""
        names = list(names)
        missing = [j for j in JOINTS if j not in names]
        if missing:
            self.reject('glass', f'joint state lacks {", ".join(missing)} (has {names})')
            return False
        if len(position) != len(names) or len(velocity) != len(names):
            self.reject('glass', f'joint state has {len(names)} names, {len(position)} positions, '
                                 f'{len(velocity)} velocities')
            return False
        ix, it = names.index('glass_x'), names.index('slosh_theta')
        try:
            s = np.array([position[ix], velocity[ix], position[it], velocity[it]], float)
        except (TypeError, ValueError) as exc:
            self.reject('glass', f'joint state not numeric: {exc}')
            return False
        return self.glass_state(stamp, s, now)

    def glass_state(self, stamp: float, s, now: float) -> bool:
        """The glass state s = [x, ẋ, θ, θ̇] (m, m/s, rad, rad/s) measured at ``stamp``."""
        s = np.asarray(s, float).ravel()
        lim = self.lim
        if s.shape != (4,):
            self.reject('glass', f'state has {s.size} numbers, expected 4')
            return False
        if not np.all(np.isfinite(s[:2])):
            self.reject('glass', f'x, xdot not finite: {s[:2].tolist()}')
            return False
        if not np.all(np.isfinite(s[2:])):
            self.reject('slosh', f'theta, thetadot not finite: {s[2:].tolist()}')
            return False
        if abs(s[1]) > lim.speed_abs_mps:
            self.reject('glass', f'xdot {s[1]:.3f} m/s beyond the plausible {lim.speed_abs_mps:.3f} m/s')
            return False
        if abs(s[3]) > lim.theta_rate_abs:
            self.reject('slosh', f'thetadot {s[3]:.3f} rad/s beyond the plausible '
                                 f'{lim.theta_rate_abs:.3f} rad/s')
            return False
        if not (self.guard.accept('glass', stamp, s[0:1].copy(), now)
                and self.guard.accept('slosh', stamp, s[2:3].copy(), now)):
            return False
        self.measured = (s.copy(), float(stamp))
        return True

    # -- loop --------------------------------------------------------------------
    def ages(self, now: float) -> dict[str, float]:
        """Age at ``now`` of the newest accepted sample of each stream [s] (inf: none)."""
        return {name: self.guard.age(name, now) for name in ('reference', 'twist', 'glass')}

    def _propagate(self, s: np.ndarray, span: float) -> np.ndarray:
        if span <= 0.0:
            return s.copy()
        return self.model.rk4(s, self.f_sent, span, max(1, int(span / PROPAGATION_STEP_S) + 1))

    def _update_estimate(self, now: float) -> None:
        m = self.measured
        if m is not None and m[1] != self._based_on and now - m[1] <= self.cfg.state_timeout_s:
            self.estimate = self._propagate(m[0], elapsed(now, m[1], self.cfg.state_timeout_s))
            self._based_on = m[1]
        elif self.estimate is not None:
            self.estimate = self._propagate(self.estimate, elapsed(now, self._t_est, 1.0))
        if self.estimate is not None and not np.all(np.isfinite(self.estimate)):
            self.estimate = None
        self._t_est = now

    def _brake(self, hold_s: float) -> float:
        return 0.0 if self.estimate is None else self.brake.force(self.estimate, hold_s)

    def _clamp(self, F: float) -> float:
        if not math.isfinite(F):
            self.clamped += 1
            return 0.0
        if abs(F) > self.lim.force_abs_n:
            self.clamped += 1
            return math.copysign(self.lim.force_abs_n, F)
        return float(F)

    def _fail(self, reason: str) -> None:
        if self.state is not TaskState.FAILED:
            self.state, self.reason = TaskState.FAILED, reason

    def tick(self, now: float, t: float | None, stop_reason: str | None = None) -> LoopOutput:
        """One control step at ``now`` [s], task time ``t`` [s] (None before the start);
        ``stop_reason``: the graph is stopped (:class:`~assist_common.graph_stop.StopLatch`):
        the glass brakes as in a hold (stopping it dead would spill), state ``stopped``."""
        self.t = t
        if t is None or t < 0.0:
            self.state, self.reason = ((TaskState.STOPPED, stop_reason) if stop_reason is not None
                                       else (TaskState.WAITING, 'waiting for task start'))
            return LoopOutput(None, None, self.state, self.reason)
        hold_s = self.cfg.dt if self._t_tick is None else now - self._t_tick
        self._t_tick = now
        self._update_estimate(now)
        if self.measured is not None and abs(self.measured[0][2]) > self.model.theta_max:
            self._fail(f'spilled: |theta| = {abs(self.measured[0][2]):.3f} rad > '
                       f'{self.model.theta_max:.3f} rad')
        if not self.state.terminal and t > self.cfg.time_limit_s:
            self._fail(f'time limit {self.cfg.time_limit_s} s reached')
        step = None
        if self.state is TaskState.FAILED:
            F = self._brake(hold_s)
        else:
            hold = stop_reason or self.guard.hold_reason(now)
            if self.estimate is None and hold is None:
                hold = 'no glass state yet'
            if hold is not None:
                F = self._brake(hold_s)
                self.holding_ticks += 1
                self._held_after_running = self._ran
                if self.state is not TaskState.DONE:
                    self.state = TaskState.HOLDING if stop_reason is None else TaskState.STOPPED
                self.reason = hold
            else:
                z = float(self.guard.value('reference')[0])
                v = self.guard.fresh_value('twist', now)
                v = float(v[0]) if v is not None and self.cfg.reference_mode == 'predicted' else 0.0
                ref = reference_horizon(self.cfg.reference_mode, z, v,
                                        now - self.guard.stamp('reference'), self.cfg.dt, self.cfg.horizon)
                if self._held_after_running:           # a resume: start from the glass
                    self.resume.engage(float(self.estimate[0]))
                    self._held_after_running = False
                    if self.governor is not None:
                        self.governor.reset(float(self.estimate[0]), float(self.estimate[1]))
                ref = self.resume.horizon(ref)
                if self.governor is not None:
                    if not self._ran:
                        self.governor.reset(float(self.estimate[0]), float(self.estimate[1]))
                    ref = self.governor.horizon(float(ref[0]), self.cfg.horizon)
                self._ran = True
                step = self.mpc.step(self.estimate, ref)
                self.last_step = step
                if step.solve_time_s > 0:
                    self.solve_times.append(step.solve_time_s)
                F = step.u
                s = self.estimate
                if self.settle.update(t, z, s[0], s[1], s[2]) or self.state is TaskState.DONE:
                    self.state = TaskState.DONE
                    self.reason = ''
                elif self.spill is not None and not self.spill.feasible:
                    self.state, self.reason = TaskState.INFEASIBLE, self.spill.reason
                else:
                    self.state, self.reason = TaskState.RUNNING, ''
        F = self._clamp(F)
        self.f_sent = F
        self.mpc.u_prev = F
        est = None if self.estimate is None else self.estimate.copy()
        target = None if est is None else self.target.update(now, float(est[0]), float(est[1]))
        return LoopOutput(F, est, self.state, self.reason, step, target)

    # -- status ------------------------------------------------------------------
    def status(self) -> TaskStatus:
        """The task status with the solver's and the glass's figures (the keys
        ``assist run`` reads: ``solve_time_p99_ms``)."""
        ls = self.last_step
        times = np.asarray(self.solve_times) if self.solve_times else np.zeros(1)
        values = {
            'solve_time_ms': round((ls.solve_time_s if ls else 0.0) * 1e3, 4),
            'solve_time_p99_ms': round(float(np.percentile(times, 99)) * 1e3, 4),
            'iterations': ls.iterations if ls else 0,
            'solver_status': ls.status if ls else '',
            'fallbacks': self.mpc.fallbacks, 'mpc_steps': self.mpc.steps,
            'reference_mode': self.cfg.reference_mode,
            'force_n': round(self.f_sent, 5), 'force_limit_n': round(self.lim.force_abs_n, 4),
            'clamped_forces': self.clamped, 'holding_ticks': self.holding_ticks,
            'target_limited': self.target.limited,
        }
        if self.spill is not None:
            values.update(accel_limit_mps2=round(self.spill.accel_mps2, 5),
                          speed_limit_mps=round(self.spill.speed_mps, 5),
                          reference_limited=self.governor.limited)
        if self.measured is not None:
            values.update(x=round(float(self.measured[0][0]), 4), theta=round(float(self.measured[0][2]), 4))
        return TaskStatus(self.state, self.reason, self.t, self.guard.rejected, values)
