"""The IK loop of ik_node, without ROS: from the latest target, twist, joint state and
measured person to the next joint command - or a hold, with the reason.

Inputs: :mod:`assist_robot.tracker_inputs` (what each stream accepts, and the
driver's state: :mod:`assist_robot.driver_state`).

Each tick (dt [s]):

0. the driver's state (:mod:`assist_robot.driver_state`): program not running: nothing is
   commanded and the command is dropped; when it runs again the command is re-seeded as in
   1. and the tick holds until a target comes from near the arm (``replan_from`` of the
   result: the tcp to re-plan from); paused (speed scaling 0), or a graph stop
   (``stop_reason``, state ``stopped``): hold; speed scaling s < 1: step limits and the
   SSM's braking scaled (s·v_max, s²·a);
1. no command yet: the first ``seed_after`` consecutive accepted joint states seed
   q_cmd (the newest of them); until then nothing is commanded (``waiting``). The
   command is re-seeded only after the driver's program ran again (0.): a bad joint state
   cannot move it;
2. hold (q_cmd unchanged) when the guard says so (a required input missing or stale,
   a refused sample not yet recovered), when the measured arm is farther than
   ``max_lag_rad`` from the command (it does not follow: wait for it), or when the target
   stalled (error above ``stall_error_m`` and not shrinking for ``stall_s``);
3. otherwise one :class:`DiffIK` step (with the fresh feed-forward twist), toward the target
   carried forward to the tick time with that twist, p(now) = p + v·a and
   R(now) = exp(ω·a)·R with a = now − stamp clamped to [0, ``target_lead_max_s``] (the
   planner's 100 Hz target is up to a period and a delivery old when a 500 Hz tick uses it;
   without the lead the arm trails its own setpoint by v·a and steps every 10 ms), through the
   output guard :class:`~assist_robot.joint_motion.CommandLimiter` (no joint steps more
   than v_max · ``period_s``, none leaves its limits; a non-finite step holds);
4. speed and separation monitoring (``ssm``, :mod:`assist_robot.separation`; None: off):
   the step is scaled by λ in [0, 1] so that no link's closest point moves toward any
   person part faster than the SSM bound v_allow(d, v_h) (state ``running``, ``ssm``
   'limited' when λ < 1). Where a part is closer than the arm can stop for (v_allow < 0) and
   the step does not leave it fast enough, the target is released and the arm **backs
   away** (:class:`~assist_robot.separation.RetreatQP`: each such pair's closest point
   moves away at −v_allow, within the joint speed and position limits, through the
   :class:`CommandLimiter`, scaled by the other pairs' bounds): state ``holding``, reason
   ``backing away from <part>``, ``ssm`` 'backing_away'. It backs away also while the
   tick would hold for the target (stale, stalled), as long as the joint states and every
   person part are fresh and accepted; it stops when no part calls for it any more (the
   person stopped approaching), and tracking resumes. v_h is the part's measured velocity
   (its fresh twist; path parts: from successive samples) toward the link;
5. whole-arm clearance at the new q: below ``min_clearance_m`` and not growing
   -> hold ("clearance"). With ``predict_person`` the clearance is to the person predicted
   from the samples' stamps to the tick time (:mod:`assist_robot.person_motion`: pose
   parts with their fresh twist, path parts with the velocity of successive samples, at
   most ``person_timeout_s`` ahead); without, to the person as last measured.

With SSM on, the twists of the 'pose' parts are read (optional streams, as with
``predict_person``) whether or not the person is predicted.

**Refresh.** Every tick takes the joint states, steps the IK and the limiter and checks the
guard (a refused or stale input holds that tick). The person - its prediction to the tick
time, its capsule ends' velocities - is refreshed only at the rate its measurements come in:
at the first tick after a person sample (pose, path or twist) was accepted, and otherwise
when the refresh is ``refresh_period_s`` (10 ms) old. Between refreshes the tick uses the
refreshed person, and every distance to it is taken less by

    δ = (v_p + m_h) · (t − t_ref)    [m]   (predicted person; 0 without prediction)

with v_p the fastest capsule end at the refresh and m_h the SSM's person margin: the
predicted person moves by v̂ · (t − t_ref) ≤ v_p · (t − t_ref) between two refreshes, so the
clearance to it at t is at least the one to the refreshed person less δ (both the
clearance hold and the SSM bounds v_allow(d − δ) use it). The whole-arm clearance at the
new command is bounded without the pairs where that suffices: with d_a the exact
clearance at the chain points P_a of the last exact evaluation (q_cmd at the refresh,
or a later step), d ≥ d_a − max |P − P_a| − δ; when that bound is above
``min_clearance_m`` and keeps every SSM bound at once (:meth:`IKTracker._clear_of_everyone`),
the tick is free and reports the bound as its clearance; otherwise the exact clearance and
pairs are computed, as near the person.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin

from assist_common.clamp import clamp, elapsed
from assist_common.input_guard import InputGuard, StreamSpec
from assist_common.task_status import TaskState

from .clearance import ClearanceResult, Person, arm_clearance
from .diff_ik import DiffIK, IKSettings
from .driver_state import DriverState
from .joint_motion import CommandError, CommandLimiter
from .kinematics import RobotModel
from .person_motion import PersonMotion
from .separation import Pairs, RetreatQP, SeparationMonitor, SSMState, allowed_speed_scalar, scaled
from .task_geometry import PersonPart
from .tracker_config import PERSON_MONITORING, TrackerConfig, task_config  # noqa: F401 (the loop's API)
from .tracker_inputs import JOINTS, TARGET, TWIST, TrackerInputs, person_twist

class PersonState(Protocol):
    """What the loop reads of the person's motion: the capsules at a time and the velocity
    [m/s] of each capsule end (:class:`~assist_robot.person_motion.PersonMotion`, the capsule
    view over the shared person state, fed by :meth:`IKTracker.set_person` /
    :meth:`IKTracker.set_person_twist`)."""

    def at(self, now: float) -> Person: ...

    def velocities(self) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass
class TickResult:
    q_cmd: np.ndarray | None
    state: TaskState            # waiting | running | holding | stopped
    reason: str
    clearance: ClearanceResult | None = None
    pos_error: float = math.nan
    rot_error: float = math.nan
    manipulability: float = math.nan
    damping: float = 0.0
    step_limited: bool = False
    ssm: SSMState = SSMState.OFF
    ssm_scale: float = 1.0      # λ applied to the step (1: not limited)
    ssm_part: str = ''          # the part that limited the step or is backed away from
    speed_scaling: float = 1.0  # the driver's s the step limits used
    replan_from: np.ndarray | None = None   # tcp [m] the command was re-seeded at (restart)


class IKTracker(TrackerInputs):
    def __init__(self, robot: RobotModel, settings: IKSettings, config: TrackerConfig,
                 parts: tuple[PersonPart, ...] = ()):
        self.robot, self.cfg = robot, config
        self.ik = DiffIK(robot, settings)
        lim = robot.limits
        self.lower, self.upper = np.asarray(lim.lower, float), np.asarray(lim.upper, float)
        self.limiter = CommandLimiter(lim.lower, lim.upper, lim.velocity, config.period_s)
        self.monitoring = config.person_monitoring != 'off'
        self.parts = {p.name: p for p in parts} if self.monitoring else {}
        v_norm = float(np.linalg.norm(lim.velocity))
        streams = {
            JOINTS: StreamSpec(config.joint_states_timeout_s, True, config.joint_speed_margin * v_norm,
                               config.joint_jump_tol_rad, (self.lower - 1e-3, self.upper + 1e-3)),
            TARGET: StreamSpec(config.target_timeout_s, True),
            # Refused only when older than a target may be; used only while twist_timeout_s fresh.
            TWIST: StreamSpec(max(config.target_timeout_s, config.twist_timeout_s), False),
        }
        self.predict = self.monitoring and config.predict_person
        self.ssm = (SeparationMonitor(config.ssm, robot.link_radius, config.tool_radius_m)
                    if self.monitoring and config.ssm is not None else None)
        self._retreat = RetreatQP(robot) if self.ssm is not None else None
        velocities = self.predict or self.ssm is not None
        v = config.person_max_speed
        for name, part in self.parts.items():
            streams[name] = StreamSpec(config.person_timeout_s, True, config.person_max_speed,
                                       config.person_jump_tol_m)
            if velocities and part.kind == 'pose':
                streams[person_twist(name)] = StreamSpec(config.person_timeout_s, False, box=((-v,) * 3, (v,) * 3))
        self.twist_parts = tuple(n for n, part in self.parts.items() if velocities and part.kind == 'pose')
        self._sensing = tuple(n for n in streams if n not in (TARGET, TWIST))
        self.guard = InputGuard(streams, resume_after=config.resume_after)
        self.motion = PersonMotion(config.person_timeout_s, config.person_max_speed, config.person_noise_std_m,
                                   config.person_accel_psd, config.person_filter, config.person_rigid_limb)
        self.person_state: PersonState = self.motion
        self.person: Person = self.motion.person     # as measured
        self.reach = robot.reach                 # m, workspace bound (FK: computed once)
        self.q_cmd: np.ndarray | None = None
        self._c_cmd: ClearanceResult | None = None   # clearance at q_cmd for the person _c_person
        self._c_person: Person | None = None
        self._pts_cmd: np.ndarray | None = None      # capsule points at q_cmd
        self._joint_run = 0
        self._best_err = math.inf
        self._best_t = 0.0
        self.driver = DriverState(config.speed_scaling_timeout_s, config.resume_after, config.replan_tol_m)
        self._ssm_params, self._scale = config.ssm, 1.0
        self._reseed = False                         # the next seed follows a program restart
        # The person of the ticks since the last refresh (module doc, "Refresh"):
        self._person_new = True                      # a person sample came since the refresh
        self._ref_t: float | None = None             # tick time of the refresh [s]
        self._ref_person: Person = self.person
        self._va = self._vb = np.zeros((0, 3))       # capsule end velocities at the refresh [m/s]
        self._v_person = 0.0                         # the fastest of them [m/s]
        self._drift = 0.0                            # [m/s]: delta grows by this per second
        self._delta = 0.0                            # [m] every distance to the person is taken less by
        self._anchor: tuple[np.ndarray, ClearanceResult] | None = None   # exact clearance at chain points

    def person_at(self, now: float) -> Person:
        """The person the clearance is checked against at ``now``: predicted from the
        samples' stamps with ``predict_person`` (fresh twists of the pose parts), else as
        measured. Sets the parts' velocities (:meth:`person_velocities`) either way."""
        g = self.guard
        for name in self.twist_parts:
            self.motion.set_velocity(name, g.fresh_value(person_twist(name), now), g.stamp(person_twist(name)))
        if not self.predict:
            return self.person
        return self.person_state.at(now)

    def person_velocities(self) -> tuple[np.ndarray, np.ndarray]:
        """(va, vb) [m/s] of every capsule end of :attr:`person`, as of the last
        :meth:`person_at`."""
        return self.person_state.velocities()

    def clearance(self, q, person: Person | None = None) -> ClearanceResult | None:
        """Whole-arm clearance to ``person`` (default: as measured); None with monitoring off."""
        if not self.monitoring:
            return None
        return arm_clearance(self.robot.capsule_points(q), self.robot.link_radius,
                             self.cfg.tool_radius_m, self.person if person is None else person)

    def _clearance_at_command(self, person: Person | None = None) -> ClearanceResult | None:
        """Clearance at q_cmd, computed once per command and person (update or prediction)."""
        person = self.person if person is None else person
        if self._c_cmd is None or self._c_person is not person:
            self._c_cmd, self._c_person = self.clearance(self.q_cmd, person), person
        return self._c_cmd

    def _points_cmd(self) -> np.ndarray:
        if self._pts_cmd is None:
            self._pts_cmd = self.robot.capsule_points(self.q_cmd)
        return self._pts_cmd

    def _sensing_ok(self, now: float) -> bool:
        """Joint states and every person part accepted and fresh: the arm may move on them."""
        g = self.guard
        for name in self._sensing:
            if g.streams[name].fault is not None or (g.streams[name].spec.required and not g.fresh(name, now)):
                return False
        return True

    def _clear_of_everyone(self, d_next: float, pts_next: np.ndarray) -> bool:
        """The step from q_cmd to the chain points ``pts_next`` keeps every SSM bound, by a
        bound over all pairs at once (most ticks, far from the person, end here): no arm
        point moves faster than u_max = max |ΔP| / P (a link's points move with convex
        combinations of its ends), every clearance at q_cmd is at least d_next − max |ΔP|
        (``d_next``: a lower bound of the clearance at ``pts_next``), no part comes faster
        than v_max (its fastest capsule end, plus the margin), and allowed_speed grows with d
        and shrinks with v_h: u_max <= allowed_speed(d_next − max |ΔP|, v_max) bounds every
        pair (and leaves none owing a retreat)."""
        d = pts_next - self._points_cmd()
        step = math.sqrt(float(np.einsum('ij,ij->i', d, d).max()))
        v_max = self._v_person + self.ssm.p.person_margin_mps
        return step / self.cfg.period_s <= allowed_speed_scalar(d_next - step, v_max, self.ssm.p)

    def _pairs(self, person: Person) -> Pairs | None:
        """The SSM pairs at q_cmd, their bounds taken at d − delta; their smallest d is the
        clearance at q_cmd (cached)."""
        pairs = self.ssm.pairs(self._points_cmd(), person, self._va, self._vb, self._delta)
        if pairs is not None:
            i, k = divmod(int(pairs.d.argmin()), pairs.d.shape[1])
            self._c_cmd, self._c_person = ClearanceResult(float(pairs.d[i, k]), i, pairs.names[k]), person
        return pairs

    def _person_view(self, now: float) -> Person:
        """The person of the tick at ``now`` (module doc, "Refresh"): predicted anew, with
        the capsule ends' velocities, when a person sample was accepted since the last refresh,
        the refresh is ``refresh_period_s`` old or the clock went back; else the last
        refresh's person, every distance to it taken less by delta = drift · (now − t_ref)."""
        ref = self._ref_t
        if ref is None or self._person_new or not (0.0 <= now - ref < self.cfg.refresh_period_s - 1e-6):
            self._ref_person = self.person_at(now)
            self._person_new, self._ref_t = False, now
            self._va, self._vb = va, vb = self.person_velocities()
            self._v_person = math.sqrt(max(float(np.einsum('ij,ij->i', va, va).max(initial=0.0)),
                                           float(np.einsum('ij,ij->i', vb, vb).max(initial=0.0))))
            margin = self.ssm.p.person_margin_mps if self.ssm is not None else 0.0
            self._drift = self._v_person + margin if self.predict else 0.0
            self._delta, self._anchor = 0.0, None
        else:
            self._delta = self._drift * (now - ref)
        return self._ref_person

    def _less(self, c: ClearanceResult | None) -> ClearanceResult | None:
        """A clearance to the refreshed person as a bound on the clearance to the person of
        the tick: less by delta."""
        if c is None or self._delta == 0.0:
            return c
        return ClearanceResult(c.distance - self._delta, c.link, c.part)

    def _clearance_bound(self, pts_next: np.ndarray, person: Person) -> float:
        """A lower bound [m] of the clearance at the chain points ``pts_next`` to the person of
        the tick, from the exact clearance d_a at the anchor points P_a (q_cmd at the refresh,
        or the last exact clearance since): d_a − max |P_next − P_a| − delta (every point of a
        link moves by a convex combination of its ends' motion; the distance between two sets
        changes by at most the largest motion of either)."""
        if self._anchor is None:
            self._anchor = (self._points_cmd(), self._clearance_at_command(person))
        pts_a, c_a = self._anchor
        d = pts_next - pts_a
        return c_a.distance - math.sqrt(float(np.einsum('ij,ij->i', d, d).max())) - self._delta

    def _commit(self, q_next: np.ndarray, pts_next: np.ndarray, person: Person,
                c: ClearanceResult | None = None) -> ClearanceResult:
        """q_next is the command; ``c``: its exact clearance to ``person`` if known."""
        if c is None:
            c = arm_clearance(pts_next, self.robot.link_radius, self.cfg.tool_radius_m, person)
        self.q_cmd, self._pts_cmd = q_next, pts_next
        self._c_cmd, self._c_person = c, person
        self._anchor = (pts_next, c)
        return c

    def _back_away(self, pairs: Pairs, rows: np.ndarray, person: Person, now: float, **info) -> TickResult:
        """One step away from the parts of ``rows`` (module doc, 4.); the target released."""
        cfg = self.cfg
        dq = self._retreat.step(self.q_cmd, pairs, rows, cfg.period_s, self.lower, self.upper)
        try:
            q_next, limited = self.limiter(self.q_cmd, self.q_cmd + dq)
        except CommandError as exc:
            return self._hold(f'IK step refused: {exc}', person, **info)
        pts_next = self.robot.capsule_points(q_next)
        others = pairs.v_allow >= 0.0      # do not run into another part while backing away
        toward = pairs.toward(self._points_cmd(), pts_next, cfg.period_s)
        lam, _ = self.ssm.scale(pairs, np.where(others, toward, -np.inf))
        if lam < 1.0:
            q_next = self.q_cmd + lam * (q_next - self.q_cmd)
            pts_next = self.robot.capsule_points(q_next)
        worst = np.where(rows, pairs.v_allow, np.inf)
        part = pairs.names[int(worst.argmin()) % worst.shape[1]].split('/')[0]
        c = self._commit(q_next, pts_next, person)
        self._best_err, self._best_t = math.inf, now        # the target was released
        return TickResult(q_next.copy(), TaskState.HOLDING, f'backing away from {part}', self._less(c), step_limited=limited,
                          ssm=SSMState.BACKING_AWAY, ssm_scale=lam, ssm_part=part, **info)

    def _hold_or_back_away(self, reason: str, person: Person, now: float, **info) -> TickResult:
        """A hold for the target (stale, stalled, refused step): unless a part calls for
        backing away, with the sensing fresh."""
        if self.ssm is not None and self._sensing_ok(now):
            pairs = self._pairs(person)
            if pairs is not None:
                rows = pairs.v_allow < 0.0           # the arm at rest: u = 0 > v_allow
                if rows.any():
                    return self._back_away(pairs, rows, person, now, **info)
        return self._hold(reason, person, **info)

    # -- loop --------------------------------------------------------------
    def _hold(self, reason: str, person: Person | None = None, state: TaskState = TaskState.HOLDING,
              **kw) -> TickResult:
        kw.setdefault('ssm', SSMState.OFF if self.ssm is None else SSMState.FREE)
        return TickResult(self.q_cmd.copy(), state, reason, self._less(self._clearance_at_command(person)),
                          speed_scaling=self._scale, **kw)

    def _set_scale(self, s: float) -> None:
        """The driver's speed scaling s: step limits s·v_max·period, SSM braking s²·a."""
        if s != self._scale:
            self._scale = s
            self.limiter.scale = s
            if self.ssm is not None:
                self.ssm.p = scaled(self._ssm_params, s)

    def tick(self, now: float, dt: float, stop_reason: str | None = None) -> TickResult:
        """``stop_reason``: the graph is stopped (/assist/stop): hold, state ``stopped``."""
        cfg = self.cfg
        g = self.guard
        drv = self.driver.tick(now)
        if drv.drop_command or drv.restarted:        # re-seed from joint states after the restart
            self.q_cmd, self._joint_run, self._reseed = None, 0, True
            self._c_cmd = self._pts_cmd = None
        if drv.drop_command:
            return TickResult(None, TaskState.HOLDING, drv.reason, speed_scaling=0.0)
        replan = None
        if self.q_cmd is None:
            q = g.fresh_value(JOINTS, now)
            if q is None or self._joint_run < cfg.seed_after:
                why = g.hold_reason(now) if q is None else None
                return TickResult(None, TaskState.WAITING, why or f'waiting for {cfg.seed_after} consistent '
                                                          f'/joint_states to start from')
            self.q_cmd = np.clip(np.asarray(q, float), self.lower, self.upper)   # box allows 1 mrad out
            self._c_cmd = self._pts_cmd = None
            if self._reseed:
                self._reseed = False
                replan = np.asarray(self.robot.tcp_position(self.q_cmd), float)
                self.driver.reseeded(replan)
        res = self._track(now, dt, stop_reason, drv.reason, drv.scale)
        res.replan_from = replan
        return res

    def _track(self, now: float, dt: float, stop_reason: str | None, driver_hold: str | None,
               scale: float) -> TickResult:
        cfg = self.cfg
        g = self.guard
        person = self._person_view(now) if self.monitoring else self.person
        if stop_reason is not None:
            return self._hold(stop_reason, person, state=TaskState.STOPPED)
        if driver_hold is not None:
            return self._hold(driver_hold, person)
        self._set_scale(scale)
        reason = g.hold_reason(now)
        if reason is not None:
            return self._hold_or_back_away(reason, person, now)
        lag = float(np.abs(self.q_cmd - g.value(JOINTS)).max())
        if lag > cfg.max_lag_rad:
            return self._hold(f'the arm is {lag:.3f} rad from the command (> {cfg.max_lag_rad} rad): '
                              f'waiting for it', person)
        p, r = g.value(TARGET)
        replan_wait = self.driver.replan_hold(p)
        if replan_wait is not None:
            return self._hold(replan_wait, person)
        v_ff = w_ff = None
        twist = g.fresh_value(TWIST, now)
        if twist is not None and g.age(TWIST, now) <= cfg.twist_timeout_s:
            v_ff, w_ff = twist
            if self.ik.s.position_only or r is None:
                w_ff = None
        if v_ff is not None:
            lead = elapsed(now, g.stamp(TARGET), cfg.target_lead_max_s)
            p = p + v_ff * lead
            if w_ff is not None and r is not None:
                r = pin.exp3(w_ff * lead) @ r
        dt = clamp(float(dt), 0.0, cfg.max_dt_s) if math.isfinite(dt) else 0.0
        step = self.ik.step(self.q_cmd, p, r, dt, v_ff, w_ff)
        err = step.pos_error
        info = dict(pos_error=err, rot_error=step.rot_error, manipulability=step.manipulability)
        if err < self._best_err - 1e-4:
            self._best_err, self._best_t = err, now
        if err > cfg.stall_error_m and now - self._best_t > cfg.stall_s:
            return self._hold_or_back_away(f'cannot reach the target: error {err:.3f} m not shrinking',
                                           person, now, **info)
        try:
            q_next, limited = self.limiter(self.q_cmd, step.q)
        except CommandError as exc:
            return self._hold_or_back_away(f'IK step refused: {exc}', person, now, **info)
        if not self.monitoring:
            self.q_cmd, self._pts_cmd = q_next, None
            return TickResult(q_next.copy(), TaskState.RUNNING, '', None, err, step.rot_error,
                              step.manipulability, step.damping, limited, speed_scaling=self._scale)
        pts_next = self.robot.capsule_points(q_next)
        ssm, lam, part = SSMState.OFF if self.ssm is None else SSMState.FREE, 1.0, ''
        d_low = self._clearance_bound(pts_next, person)
        if d_low >= cfg.min_clearance_m and (self.ssm is None or self._clear_of_everyone(d_low, pts_next)):
            # far enough: no clearance hold, every SSM bound kept (the exact d only larger)
            link, name = self._anchor[1].link, self._anchor[1].part
            self.q_cmd, self._pts_cmd, self._c_cmd = q_next, pts_next, None
            return TickResult(q_next.copy(), TaskState.RUNNING, '', ClearanceResult(d_low, link, name), err,
                              step.rot_error, step.manipulability, step.damping, limited, ssm, lam, part,
                              self._scale)
        c_next = arm_clearance(pts_next, self.robot.link_radius, cfg.tool_radius_m, person)
        if self.ssm is not None:
            pairs = None if self._clear_of_everyone(c_next.distance - self._delta, pts_next) else self._pairs(person)
            if pairs is not None:
                toward = pairs.toward(self._points_cmd(), pts_next, cfg.period_s)
                lam, k = self.ssm.scale(pairs, toward)
                rows = self.ssm.must_retreat(pairs, lam * toward)
                if rows.any():
                    return self._back_away(pairs, rows, person, now, **info)
                if lam < 1.0:
                    ssm, part = SSMState.LIMITED, pairs.names[k % len(pairs.names)].split('/')[0]
                    q_next = self.q_cmd + lam * (q_next - self.q_cmd)
                    pts_next = self.robot.capsule_points(q_next)
                    c_next = arm_clearance(pts_next, self.robot.link_radius, cfg.tool_radius_m, person)
        if (c_next.distance - self._delta < cfg.min_clearance_m
                and c_next.distance <= self._clearance_at_command(person).distance):
            return self._hold(f'clearance {c_next.distance - self._delta:.3f} m to {c_next.part} below '
                              f'{cfg.min_clearance_m} m', person, ssm=ssm, ssm_scale=lam, ssm_part=part, **info)
        self._commit(q_next, pts_next, person, c_next)
        return TickResult(q_next.copy(), TaskState.RUNNING, '', self._less(c_next), err, step.rot_error,
                          step.manipulability, step.damping, limited, ssm, lam, part, self._scale)
