"""Placement check: is every target of a scenario reachable, with margin, from its start?

For a scenario, the start configuration is the IK solution of the task's start
pose seeded with ``robot.initial_joints`` (:func:`initial_configuration`); the
given targets (the scenario's: :func:`assist_robot.scene_sim.targets`) are then solved
in order, each seeded with the previous solution (as the arm would track them). Per
target we keep

- the residual position / rotation error of the IK [m, rad],
- sigma_min of the Jacobian rows in use (position rows in ``position`` mode)
  [m/rad]: distance from a singularity (stretched elbow, wrist, shoulder),
- the smallest distance to a joint position limit [rad],
- the clearance of the links (tool excluded: keeping the tcp off the person is the
  planner's job) to the given person (the scenario's at t = 0:
  :func:`assist_robot.scene_sim.reachability`) [m].

``reachable with margin`` means: every IK converged (< 0.1 mm, < 0.1 deg),
sigma_min >= ``min_sigma`` and joint-limit margin >= ``min_limit_margin``.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, asdict
from typing import Sequence

import numpy as np

from . import task_geometry
from .clearance import Person, arm_clearance
from .diff_ik import DiffIK, IKSettings, pose_error
from .kinematics import RobotModel

POS_TOL = 1e-4                 # m
ROT_TOL = math.radians(0.1)    # rad


def make_ik(robot: RobotModel, params) -> DiffIK:
    return DiffIK(robot, IKSettings(position_only=params.robot.ik_mode == 'position'))


def initial_configuration(task: str, params, robot: RobotModel | None = None
                          ) -> tuple[np.ndarray, bool]:
    """(q, converged): joints that put ``tcp`` at the task's start pose."""
    robot = robot or RobotModel.for_task(task, params)
    p, r = task_geometry.start_pose(task, params)
    ik = make_ik(robot, params)
    q, ok, _ = ik.solve(params.robot.initial_joints, p, None if ik.s.position_only else r,
                        tol_p=1e-6, tol_r=1e-5)
    return q, ok


@dataclass
class Reachability:
    task: str
    model: str
    n_targets: int
    all_converged: bool
    max_pos_error_m: float
    max_rot_error_rad: float
    min_sigma: float
    min_limit_margin_rad: float
    min_clearance_m: float
    max_joint_step_rad: float   # largest joint change between consecutive targets

    def ok(self, min_sigma: float = 0.05, min_limit_margin: float = 0.1) -> bool:
        return (self.all_converged and self.min_sigma >= min_sigma
                and self.min_limit_margin_rad >= min_limit_margin)

    def as_dict(self) -> dict:
        return asdict(self)


def check(task: str, params, targets: Sequence[tuple[np.ndarray, np.ndarray]], person: Person,
          robot: RobotModel | None = None) -> Reachability:
    """Reachability of ``targets`` (tcp poses in order) from the task's start, with the
    link clearance to ``person`` (not modified)."""
    robot = robot or RobotModel.for_task(task, params)
    ik = make_ik(robot, params)
    pos_only = ik.s.position_only
    q, ok0 = initial_configuration(task, params, robot)
    tg = list(targets)
    lower, upper = np.array(robot.limits.lower), np.array(robot.limits.upper)
    conv, e_p, e_r, sig, lim, clr, jstep = ok0, 0.0, 0.0, np.inf, np.inf, np.inf, 0.0
    person = copy.deepcopy(person)
    person.tool[:] = False   # the tcp's own distance is the planner's job; here: the links
    for k, (p, r) in enumerate(tg):
        q_prev = q
        q, ok, _ = ik.solve(q, p, None if pos_only else r, tol_p=1e-6, tol_r=1e-5)
        jac = robot.jacobian(q)
        j = jac[:3] if pos_only else jac
        pp, rr = robot.tcp_pose(q)
        ep, er = pose_error(p, r, pp, rr)
        e_p = max(e_p, float(np.linalg.norm(ep)))
        if not pos_only:
            e_r = max(e_r, float(np.linalg.norm(er)))
        conv = conv and ok
        sig = min(sig, float(np.linalg.svd(j, compute_uv=False)[-1]))
        lim = min(lim, float(np.min(np.minimum(q - lower, upper - q))))
        jstep = max(jstep, float(np.max(np.abs(q - q_prev))))
        c = arm_clearance(robot.capsule_points(q), robot.link_radius,
                          params.robot.tool_radius_m, person)
        clr = min(clr, c.distance)
    return Reachability(task, robot.name, len(tg), bool(conv), e_p, e_r, sig, lim, clr, jstep)
