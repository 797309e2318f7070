"""The arm in a feeding or dressing trial: the sim's tcp trace replayed through ik_node's
tracker on a mock UR (:mod:`assist_robot.arm_replay`), its whole-arm clearance to the true
person at every 100 Hz setpoint (:mod:`assist_robot.clearance_trace`), the contacts and who
caused them (:mod:`.contacts`), and the failure cause (:mod:`.causes`).

The person, from the sim's trace (true positions at the setpoint times): feeding the head
and torso (fixed) and both hands (their velocities by central differences of the trace);
dressing the arm axis A, B, C, D (``arm``). The tracker is given the same truth stamped at
the tick time (a perfect sensor for ik_node; the planner saw the noisy samples).

The trial's verdict, judged where the arm is: ``collision`` is any contact of the arm or
tool (feeding: every link and the spoon capsule with head, torso and hands; dressing: every
link with the arm axis, and the ring criterion at the arm's tcp); ``success`` the sim's
success (the planned tcp reached the goal without touching) *and* no contact of the arm
*and* the arm's tcp within :data:`.causes.ARM_REACH_TOL_M` of the planned one at the end.
The planned point's own contact is kept as ``planned_collision``.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from assist_robot.arm_replay import DEFAULT_RATE_HZ, PersonTrack, replay_task
from assist_robot.clearance_trace import clearance_trace
from assist_robot.task_geometry import person_parts

from . import causes, contacts

TASKS = ('feeding', 'dressing')
#: Table columns this adds (after the task's metrics).
COLUMNS = ('planned_collision', 'arm_clearance_m', 'arm_held_s', 'arm_final_error_m', 'contact',
           'contact_with', 'contact_onset_s', 'contact_robot_speed_mps', 'contact_person_speed_mps', 'robot_contact',
           'solvable', 'goal_blocked', 'stale_s', 'cause')


def _velocity(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    if len(t) < 2:
        return np.zeros_like(x)
    return np.gradient(x, t, axis=0)


def person_track(task: str, params, trace: dict) -> tuple[PersonTrack, list[str], np.ndarray, np.ndarray,
                                                           np.ndarray, np.ndarray]:
    """The true person over the trace: the replay's input, and as capsules for the clearance
    trace (names, a (n, m, 3), b (n, m, 3), radius (m,), tool (m,))."""
    t = np.asarray(trace['t'], float)
    n = len(t)
    parts = person_parts(task, params)
    values: dict[str, np.ndarray] = {}
    vel: dict[str, np.ndarray] = {}
    names, a, b, rad, tool = [], [], [], [], []
    if task == 'feeding':
        h = params.human
        values['head'] = np.broadcast_to(np.asarray(h.head.center, float), (n, 3))
        torso = np.asarray(h.torso.base_center, float) + [0.0, 0.0, 0.5 * h.torso.length]
        values['torso'] = np.broadcast_to(torso, (n, 3))
        for hand in ('right_hand', 'left_hand'):
            values[hand] = np.asarray(trace[hand], float)
            vel[hand] = _velocity(values[hand], t)
        for part in parts:
            pos = values[part.name]
            half = np.array([0.0, 0.0, 0.5 * part.length])
            names.append(part.name)
            a.append(pos - half)
            b.append(pos + half)
            rad.append(part.radius)
            tool.append(part.tool)
    else:
        arm = np.asarray(trace['arm'], float)
        if arm.ndim == 2:
            arm = np.broadcast_to(arm, (n, *arm.shape))
        values['arm_axis'] = arm
        part = parts[0]
        for i in range(arm.shape[1] - 1):
            names.append(f'arm_axis/{i}')
            a.append(arm[:, i])
            b.append(arm[:, i + 1])
            rad.append(part.radius)
            tool.append(part.tool)
    return (PersonTrack(values, vel), names, np.stack(a, axis=1), np.stack(b, axis=1),
            np.asarray(rad, float), np.asarray(tool, bool))


def _rotations(task: str, trace: dict, n: int) -> np.ndarray:
    if task == 'dressing':
        from scipy.spatial.transform import Rotation
        return Rotation.from_quat(np.asarray(trace['quat'], float)).as_matrix()
    return np.broadcast_to(np.eye(3), (n, 3, 3))     # the feeding planner's identity target


def _plain(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def check(task: str, params, result, rate_hz: float = DEFAULT_RATE_HZ) -> dict[str, Any]:
    """The row fields of :data:`COLUMNS` plus ``collision`` and ``success`` as judged where
    the arm is (see the module doc); ``_contacts`` holds the contacts themselves."""
    tr, m = result.trace, result.metrics
    t = np.asarray(tr['t'], float)
    n = len(t)
    person, names, pa, pb, prad, ptool = person_track(task, params, tr)
    arm = replay_task(task, params, t, tr['ee'], _rotations(task, tr, n), tr['u'], person, rate_hz=rate_hz)
    robot = params.robot
    ct = clearance_trace(arm.points, _link_radius(task, params), robot.tool_radius_m, pa, pb, prad, ptool)
    found = contacts.capsule_contacts(t, arm.points, pa, pb, ct, names)
    clear = float(ct.minimum.min()) if n else math.inf
    if task == 'dressing':
        gap = params.ring.radius - params.arm.radius
        ring, _ = contacts.ring_contacts(t, arm.tcp, person.values['arm_axis'], gap)
        found = sorted(found + ring, key=lambda c: c.t)
    measurement = params.human.measurement if task == 'feeding' else params.measurement
    if measurement.in_sim:
        from human_sim.scene import HumanSim
        sense = causes.sensing(HumanSim.for_task(task, params).measurement, params.planner.input_timeout_s,
                               params.time_limit_s)
    else:
        sense = causes.Sensing((), 0.0)
    ok_scene, blocked, lost = causes.solvable(task, params, sense, found)
    err = float(np.linalg.norm(arm.tcp[-1] - np.asarray(tr['ee'][-1], float))) if n else math.inf
    planned_reached = m.get('reach_time_s') is not None
    arm_ok = err <= causes.ARM_REACH_TOL_M
    success = bool(m.get('success')) and not found and arm_ok
    first = contacts.decisive(found)
    cause = causes.cause(task, params, success=success, contacts=found, sense=sense, blocked=blocked,
                         stale_beyond_slack=lost, planned_reached=planned_reached, arm_final_error_m=err)
    period = float(np.median(np.diff(t))) if n > 1 else float(params.dt)
    return {
        'success': success,
        'collision': bool(found),
        'planned_collision': bool(m.get('collision')),
        'arm_clearance_m': _plain(clear),
        'arm_held_s': arm.held_ticks * period,
        'arm_final_error_m': _plain(err),
        'contact': contacts.kind_of(found),
        'contact_with': '' if first is None else f'{first.robot}–{first.part}',
        'contact_onset_s': None if first is None else first.t,
        'contact_robot_speed_mps': None if first is None else first.robot_speed,
        'contact_person_speed_mps': None if first is None else first.person_speed,
        'robot_contact': any(c.kind == 'robot' for c in found),
        'solvable': ok_scene,
        'goal_blocked': blocked,
        'stale_s': sense.total_s,
        'cause': cause,
        '_contacts': found,
    }


def _link_radius(task: str, params) -> float:
    from assist_robot.urdf import LINK_RADIUS
    return LINK_RADIUS[params.robot.model]
