"""The IK loop of ik_node, without ROS: from the latest target, twist, joint state and
person to the next joint command - or a hold, with the reason.

Each tick (dt [s]):

1. no joint state yet -> nothing to command; the first joint state seeds q_cmd
   (commands are integrated from q_cmd; if the arm lags it by more than
   ``resync_rad`` the command is re-seeded from the measured joints - a hold);
2. hold (q_cmd unchanged) when: no target yet, target older than
   ``target_timeout_s``, a person stream older than ``person_timeout_s``,
   the target stalled (error above ``stall_error_m`` and not shrinking for
   ``stall_s``: it cannot be reached);
3. otherwise one :class:`DiffIK` step (feed-forward twist if fresh);
4. whole-arm clearance at the new q: below ``min_clearance_m`` and not growing
   -> hold ("clearance").

Targets are rejected on arrival (:meth:`set_target`) when out of the workspace
(farther from the shoulder than the arm's reach bound, or closer than 0.05 m
to it): the robot keeps holding and the reason is kept.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .clearance import ClearanceResult, Person, arm_clearance
from .diff_ik import DiffIK, IKSettings
from .kinematics import RobotModel


class TargetError(ValueError):
    """A target the robot must not move to."""


@dataclass
class TickResult:
    q_cmd: np.ndarray | None
    state: str                  # waiting | running | holding
    reason: str
    clearance: ClearanceResult | None = None
    pos_error: float = math.nan
    rot_error: float = math.nan
    manipulability: float = math.nan
    damping: float = 0.0


@dataclass
class TrackerConfig:
    target_timeout_s: float = 0.5
    twist_timeout_s: float = 0.1
    person_timeout_s: float = 2.0
    min_clearance_m: float = 0.02
    tool_radius_m: float = 0.02
    resync_rad: float = 0.3
    stall_error_m: float = 0.01
    stall_s: float = 1.0


@dataclass
class _Stamped:
    value: object
    stamp: float


class IKTracker:
    def __init__(self, robot: RobotModel, settings: IKSettings, config: TrackerConfig,
                 person: Person, person_parts: tuple[str, ...] = ()):
        self.robot, self.cfg = robot, config
        self.ik = DiffIK(robot, settings)
        self.person = person
        self.person_stamps: dict[str, float | None] = {name: None for name in person_parts}
        self.target: _Stamped | None = None
        self.twist: _Stamped | None = None
        self.q_cmd: np.ndarray | None = None
        self.rejected = 0
        self.last_reject = ''
        self._best_err = math.inf
        self._best_t = 0.0

    # -- inputs ------------------------------------------------------------
    def set_target(self, p, r, stamp: float) -> None:
        p = np.asarray(p, float)
        d = float(np.linalg.norm(p - self.robot.shoulder_world))
        if d > self.robot.reach or d < 0.05:
            self.rejected += 1
            self.last_reject = (f'target {np.round(p, 3).tolist()} out of the workspace: '
                                f'{d:.3f} m from the shoulder (reach {self.robot.reach:.3f} m)')
            raise TargetError(self.last_reject)
        if self.target is None or np.linalg.norm(p - self.target.value[0]) > 1e-4:
            self._best_err, self._best_t = math.inf, stamp
        self.target = _Stamped((p, None if r is None else np.asarray(r, float)), stamp)

    def set_twist(self, v, w, stamp: float) -> None:
        self.twist = _Stamped((np.asarray(v, float), np.asarray(w, float)), stamp)

    def person_seen(self, part: str, stamp: float) -> None:
        self.person_stamps[part] = stamp

    def clearance(self, q) -> ClearanceResult:
        return arm_clearance(self.robot.capsule_points(q), self.robot.link_radius,
                             self.cfg.tool_radius_m, self.person)

    # -- loop --------------------------------------------------------------
    def _hold(self, reason: str, **kw) -> TickResult:
        return TickResult(self.q_cmd.copy(), 'holding', reason,
                          kw.pop('clearance', None) or self.clearance(self.q_cmd), **kw)

    def tick(self, q_meas, now: float, dt: float) -> TickResult:
        cfg = self.cfg
        if q_meas is None:
            return TickResult(None, 'waiting', 'no /joint_states yet')
        q_meas = np.asarray(q_meas, float)
        if self.q_cmd is None or np.max(np.abs(self.q_cmd - q_meas)) > cfg.resync_rad:
            self.q_cmd = q_meas.copy()
        if self.target is None:
            return self._hold('no target yet')
        age = now - self.target.stamp
        if age > cfg.target_timeout_s:
            return self._hold(f'target is {age:.2f} s old (timeout {cfg.target_timeout_s} s)')
        for part, st in self.person_stamps.items():
            if st is None:
                return self._hold(f'no person data for {part} yet')
            if now - st > cfg.person_timeout_s:
                return self._hold(f'person data for {part} is {now - st:.2f} s old')
        p, r = self.target.value
        v_ff = w_ff = None
        if self.twist is not None and now - self.twist.stamp <= cfg.twist_timeout_s:
            v_ff, w_ff = self.twist.value
            if self.ik.s.position_only or r is None:
                w_ff = None
        step = self.ik.step(self.q_cmd, p, r, dt, v_ff, w_ff)
        err = step.pos_error
        if err < self._best_err - 1e-4:
            self._best_err, self._best_t = err, now
        if err > cfg.stall_error_m and now - self._best_t > cfg.stall_s:
            return self._hold(f'cannot reach the target: error {err:.3f} m not shrinking',
                              pos_error=err, rot_error=step.rot_error,
                              manipulability=step.manipulability)
        c_now = self.clearance(self.q_cmd)
        c_next = self.clearance(step.q)
        if c_next.distance < cfg.min_clearance_m and c_next.distance <= c_now.distance:
            return self._hold(f'clearance {c_next.distance:.3f} m to {c_next.part} below '
                              f'{cfg.min_clearance_m} m', clearance=c_now, pos_error=err,
                              rot_error=step.rot_error, manipulability=step.manipulability)
        self.q_cmd = step.q
        return TickResult(step.q.copy(), 'running', '', c_next, err, step.rot_error,
                          step.manipulability, step.damping)
