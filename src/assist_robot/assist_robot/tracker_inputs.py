"""What ik_node's IK loop (:class:`~assist_robot.tracking.IKTracker`) accepts of its inputs
(no ROS): each sample through one :class:`~assist_common.input_guard.InputGuard` stream; a
refused sample makes the next ticks hold until the stream delivers ``resume_after`` good
samples:

- ``joint_states`` (required, ``joint_states_timeout_s``): finite, inside the joint
  limits (+1 mrad), no jump beyond ``joint_speed_margin`` · |v_max| · Δt + ``joint_jump_tol_rad``
  (Δt between stamps); wrong names or lengths are refused by the node (:meth:`refuse`);
- ``target`` (required, ``target_timeout_s``): finite pose inside the workspace
  (closer to the shoulder than the arm's reach bound, farther than 0.05 m);
- ``twist`` (optional feed-forward): finite, |v| <= ``max_twist_linear`` [m/s],
  |w| <= ``max_twist_angular`` [rad/s], not older than ``target_timeout_s`` on arrival;
  used only while at most ``twist_timeout_s`` old; refused: hold;
- one stream per measured person part (:class:`~assist_robot.task_geometry.PersonPart`),
  required with ``person_monitoring='required'`` (``person_timeout_s``), plausible
  speed ``person_max_speed`` [m/s] + ``person_jump_tol_m``; with ``'off'`` (a bench
  test, nobody in the cell) there are no person streams and no clearance check;
- with ``predict_person``, one optional twist stream per 'pose' part (``<part>_twist``,
  every component within ±``person_max_speed``; refused: hold, like any input).
"""
from __future__ import annotations

import math

import numpy as np

JOINTS, TARGET, TWIST = 'joint_states', 'target', 'twist'


def person_twist(part: str) -> str:
    """The guard stream of a person part's measured twist."""
    return f'{part}_twist'


class TrackerInputs:
    """The input side of :class:`~assist_robot.tracking.IKTracker` (which sets ``guard``,
    ``cfg``, ``robot``, ``reach``, ``lower``, ``parts``, ``motion`` and the counters)."""

    @property
    def rejected(self) -> int:
        return self.guard.rejected

    @property
    def last_reject(self) -> str:
        return self.guard.last_reject or ''

    # -- inputs (each returns whether the sample was accepted; never raises) ----------
    def refuse(self, name: str, reason: str) -> None:
        """A message of stream ``name`` refused before its values (frame, names, quaternion)."""
        if name == JOINTS:
            self._joint_run = 0
        if name in self.guard.streams:
            self.guard.reject(name, reason)

    def set_joints(self, q, stamp: float, now: float) -> bool:
        """Measured joint positions [rad, UR order] stamped ``stamp`` [s]."""
        q = np.asarray(q, float).ravel()
        if q.size != self.lower.size:
            self.refuse(JOINTS, f'{q.size} joint positions, expected {self.lower.size}')
            return False
        ok = self.guard.accept(JOINTS, stamp, q, now)
        self._joint_run = self._joint_run + 1 if ok else 0
        return ok

    def set_target(self, p, r, stamp: float, now: float) -> bool:
        """tcp target: position [m] and rotation matrix (or None) in world."""
        p = np.asarray(p, float).ravel()
        r = None if r is None else np.asarray(r, float)
        nums = p if r is None else np.concatenate([p, r.ravel()])
        if p.size != 3 or not np.all(np.isfinite(nums)):
            self.refuse(TARGET, f'target is not a finite position/rotation: {np.round(nums, 4).tolist()}')
            return False
        d = float(np.linalg.norm(p - self.robot.shoulder_world))
        if d > self.reach or d < 0.05:
            self.refuse(TARGET, f'target {np.round(p, 3).tolist()} out of the workspace: '
                                f'{d:.3f} m from the shoulder (reach {self.reach:.3f} m)')
            return False
        prev = self.guard.value(TARGET)
        if not self.guard.accept(TARGET, stamp, (p, r), now, numbers=nums):
            return False
        if prev is None or np.linalg.norm(p - prev[0]) > 1e-4:
            self._best_err, self._best_t = math.inf, stamp
        return True

    def set_twist(self, v, w, stamp: float, now: float) -> bool:
        """Feed-forward twist of the tcp: v [m/s], w [rad/s], world axes."""
        v, w = np.asarray(v, float).ravel(), np.asarray(w, float).ravel()
        nums = np.concatenate([v, w])
        if v.size != 3 or w.size != 3 or not np.all(np.isfinite(nums)):
            self.refuse(TWIST, f'twist is not finite: {nums.tolist()}')
            return False
        nv, nw = float(np.linalg.norm(v)), float(np.linalg.norm(w))
        if nv > self.cfg.max_twist_linear or nw > self.cfg.max_twist_angular:
            self.refuse(TWIST, f'twist |v| = {nv:.3f} m/s, |w| = {nw:.3f} rad/s beyond the plausible '
                               f'{self.cfg.max_twist_linear} m/s, {self.cfg.max_twist_angular} rad/s')
            return False
        return self.guard.accept(TWIST, stamp, (v, w), now, numbers=nums)

    def set_person(self, name: str, value, stamp: float, now: float, rotation=None) -> bool:
        """A measured part: 'pose' parts a position [m] (and rotation matrix), 'path' parts
        the polyline points (n >= 2, 3). Parts not watched (or monitoring off) are ignored."""
        part = self.parts.get(name)
        if part is None:
            return False
        pts = np.asarray(value, float)
        if part.kind == 'path':
            if pts.ndim != 2 or pts.shape[0] < 2 or pts.shape[1] != 3:
                self.refuse(name, f'path of shape {pts.shape}, expected (n >= 2, 3)')
                return False
        elif pts.shape != (3,):
            self.refuse(name, f'position of shape {pts.shape}, expected (3,)')
            return False
        if not self.guard.accept(name, stamp, pts, now):
            return False
        if part.kind == 'path':
            self.motion.set_polyline(name, pts, part.radius, part.tool, stamp)
        else:
            a, b = part.capsule(pts, rotation)
            self.motion.set(name, a, b, part.radius, part.tool, stamp)
        self._c_cmd = None
        self._person_new = True          # the next tick refreshes the person
        return True

    def set_person_twist(self, name: str, v, stamp: float, now: float) -> bool:
        """A measured part's linear velocity [m/s] (used with ``predict_person`` only; other
        parts, or prediction off: ignored)."""
        stream = person_twist(name)
        if stream not in self.guard.streams:
            return False
        v = np.asarray(v, float).ravel()
        if v.size != 3:
            self.refuse(stream, f'twist of {v.size} numbers, expected 3')
            return False
        if not self.guard.accept(stream, stamp, v, now):
            return False
        self._person_new = True
        return True

    def input_ages(self, now: float) -> dict[str, float]:
        """Age [s] of the newest accepted target and joint state (inf before any)."""
        return {TARGET: self.guard.age(TARGET, now), JOINTS: self.guard.age(JOINTS, now)}
