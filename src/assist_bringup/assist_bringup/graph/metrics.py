"""Contract metrics of a graph run, computed from the graph's own topics.

The end-effector is where the robot really is: forward kinematics of the tcp
frame from ``/joint_states`` (the mock UR's or a real driver's), not the
planner's belief. The person comes from human_sim's truth topics. Task time
is a stamp minus the ``/assist/start`` stamp. Each task's metric function
lives in its own package's core and is the same one ``assist sim`` uses.

Statuses on ``/diagnostics`` are read as typed task statuses
(:func:`assist_common.diagnostics.task_status_of`), never from the words of a message;
each node's loop timing (its ``<node>/loop`` status, :meth:`LoopStats.summary` values) is
reported per node under ``loops``.
"""
from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped
from nav_msgs.msg import Path
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Header, String

from assist_common import topics as names
from assist_common.diagnostics import LOOP_SUFFIX, task_status_of
from assist_common.ros_msgs import to_seconds, xyz
from assist_common.task_status import TaskState, parse_value
from assist_common.ur_joints import JOINT_NAMES

LATCHED_TOPICS = (names.START, names.ROBOT_DESCRIPTION)

_COMMON = {names.START: Header, names.ROBOT_DESCRIPTION: String, names.DIAGNOSTICS: DiagnosticArray,
           names.JOINT_STATES: JointState, names.EE_TARGET: PoseStamped, names.ROBOT_CLEARANCE: Float64}
_TASK = {
    'feeding': {names.truth('right_hand'): PoseStamped, names.truth('left_hand'): PoseStamped,
                names.truth('head'): PoseStamped, names.truth('torso'): PoseStamped},
    'dressing': {names.truth('arm_axis', 'path'): Path},
    'transport': {names.truth('right_hand'): PoseStamped},
    'glass': {names.truth('right_hand'): PoseStamped, names.GLASS_JOINT_STATES: JointState,
              names.GLASS_FORCE: WrenchStamped},
}


def topics(task: str) -> dict[str, type]:
    return {**_COMMON, **_TASK[task]}


def task_start(listener) -> float:
    return to_seconds(listener.snapshot(names.START)[0][1].stamp)


def pose_series(listener, topic: str, t0: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, xyz) of a PoseStamped topic, task time, sorted, t >= 0."""
    rows = sorted((to_seconds(m.header.stamp) - t0, *xyz(m.pose.position)) for _, m in listener.snapshot(topic))
    a = np.array([r for r in rows if r[0] >= -1e-9]).reshape(-1, 4)
    return a[:, 0], a[:, 1:]


def joint_series(listener, t0: float, joints=JOINT_NAMES, topic: str = names.JOINT_STATES):
    """(t, q) with q's columns in ``joints`` order."""
    ts, qs = [], []
    for _, m in listener.snapshot(topic):
        try:
            idx = [list(m.name).index(n) for n in joints]
        except ValueError:
            continue
        ts.append(to_seconds(m.header.stamp) - t0)
        qs.append([m.position[i] for i in idx])
    order = np.argsort(ts)
    return np.asarray(ts)[order], np.asarray(qs).reshape(-1, len(joints))[order]


#: The arm follows the planner's target to within this (IK convergence, m). The planner
#: stops its point X as soon as it is within b of B (thesis), so the arm's tcp, which
#: converges to X asymptotically, is counted as arrived within b + this.
ARM_TRACKING_TOL_M = 1e-3
GRID_HZ = 100.0  # /joint_states (500 Hz, jittery stamps) resampled to a uniform grid
JOINT_MATCH_S = 0.005   # the truth clearance uses a joint state at most this far from its time


def ee_series(scen, listener, t0: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, tcp xyz) by forward kinematics of /joint_states, task time >= 0, resampled
    to a uniform GRID_HZ grid so that velocity and jerk are not dominated by stamp
    jitter."""
    from assist_robot.kinematics import RobotModel
    t, q = joint_series(listener, t0)
    model = RobotModel.for_task(scen.task, scen.params)
    keep = t >= -0.05
    t, q = t[keep], q[keep]
    ee = np.asarray(model.tcp_positions(q)).reshape(-1, 3)
    t, idx = np.unique(t, return_index=True)
    ee = ee[idx]
    grid = np.arange(0.0, t[-1] + 1e-9, 1.0 / GRID_HZ)
    return grid, _resample(t, ee, grid)


def _resample(t_src, x_src, t):
    return np.column_stack([np.interp(t, t_src, x_src[:, i]) for i in range(x_src.shape[1])])


def task_statuses(listener, node_name: str, t0: float | None = None) -> list[tuple[float, object, str]]:
    """(array stamp [s], TaskStatus, status message) of every task status ``node_name``
    published on /diagnostics (at or after ``t0`` if given), sorted by stamp."""
    rows = []
    for _, msg in listener.snapshot(names.DIAGNOSTICS):
        stamp = to_seconds(msg.header.stamp)
        if t0 is not None and stamp < t0:
            continue
        for st in msg.status:
            if st.name == node_name:
                status = task_status_of(st)
                if status is not None:
                    rows.append((stamp, status, st.message))
    rows.sort(key=lambda r: r[0])
    return rows


def holding_time(listener, node_name: str, t0: float, state: TaskState = TaskState.HOLDING) -> float:
    """Seconds of task time (after ``t0``) during which ``node_name`` reported ``state``
    (``holding``, or e.g. ``blocked``) on /diagnostics (time between consecutive statuses,
    attributed to the earlier one)."""
    rows = task_statuses(listener, node_name, t0)
    return float(sum(b[0] - a[0] for a, b in zip(rows, rows[1:]) if a[1].state is state))


def hold_reasons(listener, node_name: str, t0: float, state: TaskState = TaskState.HOLDING) -> list[str]:
    """Distinct reasons ``node_name`` gave while in ``state`` during the task (the status's
    ``reason``, else its message)."""
    out = []
    for _, status, message in task_statuses(listener, node_name, t0):
        if status.state is state:
            reason = status.reason or message
            if reason not in out:
                out.append(reason)
    return out[:5]


def ssm_ticks(listener) -> dict[str, int] | None:
    """ik_node's speed and separation monitoring over the run, from its last status:
    ``{'backing_away': ticks, 'limited': ticks}`` (None without a status carrying them)."""
    rows = task_statuses(listener, 'ik_node')
    for _, status, _ in reversed(rows):
        v = status.values
        if 'backing_away_ticks' in v:
            return {'backing_away': int(v.get('backing_away_ticks') or 0),
                    'limited': int(v.get('ssm_limited_ticks') or 0)}
    return None


def loop_timing(listener) -> dict[str, dict]:
    """The latest loop-timing figures of every node: ``{node: {rate_hz, period_p99_ms,
    late_ticks, ...}}`` from its ``<node>/loop`` status (the values of
    :meth:`assist_common.loop_stats.LoopStats.summary`, numbers parsed), sorted by node."""
    out: dict[str, dict] = {}
    for _, msg in listener.snapshot(names.DIAGNOSTICS):     # in arrival order: the last wins
        for st in msg.status:
            if st.name.endswith(LOOP_SUFFIX) and len(st.name) > len(LOOP_SUFFIX):
                out[st.name[:-len(LOOP_SUFFIX)].lstrip('/')] = {kv.key: parse_value(kv.value)
                                                               for kv in st.values}
    return dict(sorted(out.items()))


def compute(scen, listener, state: str | None, values: dict, controller: str = '') -> dict:
    """Contract metrics of the run (``state``/``values``: the controller's last status)."""
    t0 = task_start(listener)
    fn = {'feeding': _feeding, 'dressing': _dressing, 'transport': _transport, 'glass': _glass}[scen.task]
    m = fn(scen, listener, t0, values)
    m['min_arm_clearance_m'] = arm_clearance(listener, t0)
    m['min_arm_clearance_truth_m'] = arm_clearance_truth(scen, listener, t0)
    m['controller_holding_s'] = holding_time(listener, controller, t0) if controller else None
    m['controller_blocked_s'] = holding_time(listener, controller, t0, TaskState.BLOCKED) if controller else None
    m['controller_blocked_reasons'] = hold_reasons(listener, controller, t0, TaskState.BLOCKED) if controller else []
    m['ik_holding_s'] = holding_time(listener, 'ik_node', t0)
    m['ik_hold_reasons'] = hold_reasons(listener, 'ik_node', t0)
    m['ik_ssm_ticks'] = ssm_ticks(listener)
    m['controller_state'] = state
    # The run succeeds only when the topics say so AND the task's controller ended `done`
    # (a controller that failed — spill judged on its plant state, time limit — or never
    # finished is a failed run even if the recorded motion looks right).
    m['success_from_topics'] = bool(m.get('success'))
    m['success'] = bool(m.get('success')) and state == 'done'
    m['samples'] = {k: len(v) for k, v in listener.messages.items()}
    m['loops'] = loop_timing(listener)
    return m


def _feeding(scen, listener, t0, values):
    from assist_planner import feeding_metrics
    t, ee = ee_series(scen, listener, t0)
    tr, right = pose_series(listener, names.truth('right_hand'), t0)
    tl, left = pose_series(listener, names.truth('left_hand'), t0)
    params = scen.params.model_copy(deep=True)
    params.path.tolerance_m = params.path.tolerance_m + ARM_TRACKING_TOL_M
    return feeding_metrics.compute(t, ee, _resample(tr, right, t), _resample(tl, left, t), params,
                                   escape_activations=int(_float(values.get('escape_activations'), 0) or 0))


def _dressing(scen, listener, t0, values):
    from assist_planner import dressing_metrics
    t, ee = ee_series(scen, listener, t0)
    rows = sorted((to_seconds(m.header.stamp) - t0, [xyz(p.pose.position) for p in m.poses])
                  for _, m in listener.snapshot(names.truth('arm_axis', 'path')))
    ta = np.array([r[0] for r in rows])
    pts = np.array([r[1] for r in rows])  # (n, 4, 3)
    axis = np.stack([_resample(ta, pts[:, i, :], t) for i in range(4)], axis=1)
    # The arm's tcp converges to the planner's final target asymptotically: T counts as
    # at the shoulder within ARM_TRACKING_TOL_M (1 mm, the thesis's accuracy bound
    # dt * gamma_min of §1.4.4).
    return dressing_metrics.compute(t, ee, axis, scen.params, tol_m=ARM_TRACKING_TOL_M)


def _transport(scen, listener, t0, values):
    from assist_estimator import transport_metrics
    t, ee = ee_series(scen, listener, t0)
    th, hand = pose_series(listener, names.truth('right_hand'), t0)
    return transport_metrics.compute(t, ee, _resample(th, hand, t), scen.params)


def _glass(scen, listener, t0, values):
    from assist_mpc.cart_pendulum import CartPendulum
    from assist_mpc.metrics import glass_metrics
    t, q = joint_series(listener, t0, joints=('glass_x', 'slosh_theta'), topic=names.GLASS_JOINT_STATES)
    keep = t >= 0
    t, q = t[keep], q[keep]
    th, hand = pose_series(listener, names.truth('right_hand'), t0)
    ref = np.interp(t, th, hand[:, 0] - scen.params.glass.start[0])
    model = CartPendulum.from_params(scen.params)
    p = scen.params
    m = glass_metrics(t, q[:, 0], q[:, 1], ref, x_final=p.reference.x_final_m, theta_max=model.theta_max,
                      step=p.reference.kind == 'step')
    m['solve_time_p99_ms'] = _float(values.get('solve_time_p99_ms'), m.get('solve_time_p99_ms'))
    return m


def _float(v, default=None):
    try:
        return float(v)
    except (TypeError, ValueError):
        return default


def arm_clearance(listener, t0: float) -> float | None:
    """Smallest whole-arm clearance ik_node published during the task (m): its own view, the
    command against the person as measured (and predicted)."""
    vals = [m.data for _, m in listener.snapshot(names.ROBOT_CLEARANCE)]
    return float(min(vals)) if vals else None


def arm_clearance_truth(scen, listener, t0: float) -> float | None:
    """Smallest whole-arm clearance over the task (m, negative = contact) between the arm
    where ``/joint_states`` puts it and the person's *truth* topics: the parts, sizes and
    tool exemptions ik_node watches (:func:`assist_robot.task_geometry.person_parts`, the
    capsules of :func:`assist_robot.clearance.arm_clearance`), on a GRID_HZ grid of task
    time: the person's truth interpolated, the arm at the joint state nearest in time, grid
    points with none within JOINT_MATCH_S left out (a listener that lost /joint_states
    messages under load must not invent arm poses between them). None when the task
    watches nobody."""
    from assist_robot.clearance import Person, arm_clearance as clearance_of
    from assist_robot.kinematics import RobotModel
    from assist_robot.task_geometry import person_parts
    parts = person_parts(scen.task, scen.params)
    tq, q = joint_series(listener, t0)
    if not parts or tq.size < 2:
        return None
    grid = np.arange(max(tq[0], 0.0), tq[-1] + 1e-9, 1.0 / GRID_HZ)
    near = np.clip(np.searchsorted(tq, grid), 1, tq.size - 1)
    near = np.where(np.abs(tq[near - 1] - grid) < np.abs(tq[near] - grid), near - 1, near)
    keep = np.abs(tq[near] - grid) <= JOINT_MATCH_S
    grid, qg = grid[keep], q[near[keep]]
    tracks = {}
    for part in parts:
        if part.kind == 'pose':
            tp, pos = pose_series(listener, names.truth(part.name), t0)
            if tp.size == 0:
                return None
            tracks[part.name] = _resample(tp, pos, grid)
        else:
            rows = sorted((to_seconds(m.header.stamp) - t0, [xyz(p.pose.position) for p in m.poses])
                          for _, m in listener.snapshot(names.truth(part.name, 'path')))
            rows = [r for r in rows if r[0] >= -1e-9 and len(r[1]) == len(rows[0][1])]
            if not rows:
                return None
            tp, pts = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
            tracks[part.name] = np.stack([_resample(tp, pts[:, i, :], grid) for i in range(pts.shape[1])], 1)
    model = RobotModel.for_task(scen.task, scen.params)
    tool_r = scen.params.robot.tool_radius_m
    person, best = Person(), np.inf
    for k in range(grid.size):
        for part in parts:
            if part.kind == 'pose':
                a, b = part.capsule(tracks[part.name][k])
                person.set(part.name, a, b, part.radius, tool=part.tool)
            else:
                person.set_polyline(part.name, tracks[part.name][k], part.radius, tool=part.tool)
        best = min(best, clearance_of(model.capsule_points(qg[k]), model.link_radius, tool_r, person).distance)
    return float(best)
