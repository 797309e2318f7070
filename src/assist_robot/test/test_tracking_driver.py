"""IKTracker with the UR driver's state and the graph stop, without ROS: speed scaling bounds
the step, a pause and a stop hold, a stopped program sends nothing and a restart re-seeds at
the arm and waits for a target from there."""
import numpy as np

from assist_robot.diff_ik import IKSettings
from assist_robot.kinematics import RobotModel
from assist_robot.separation import SSMParams, scaled
from assist_robot.tracking import IKTracker, TrackerConfig

Q0 = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
DT = 0.002


def _tracker(**cfg):
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    return robot, IKTracker(robot, IKSettings(position_only=True), TrackerConfig(period_s=DT, **cfg))


def _tick(tr, q, goal, t, scaling=None):
    tr.set_joints(q, t, t)
    if goal is not None:
        tr.set_target(goal, None, t, t)
    if scaling is not None:
        tr.driver.set_speed_scaling(scaling, t)
    return tr.tick(t, DT)


def _started(tr, robot, t=0.0):
    for k in range(3):
        tr.set_joints(Q0, t + k * DT, t + k * DT)
    return t + 3 * DT


def test_speed_scaling_bounds_every_step_by_s_vmax_dt():
    robot, tr = _tracker()
    vmax = np.asarray(robot.limits.velocity)
    goal = robot.tcp_position(Q0) + [0.2, -0.1, 0.1]
    t, q, prev = _started(tr, robot), Q0.copy(), Q0.copy()
    steps = {1.0: 0.0, 0.3: 0.0}
    for k in range(300):
        s = 0.3 if 100 <= k < 200 else 1.0
        res = _tick(tr, q, goal, t, s)
        assert res.state == 'running', res.reason
        assert res.speed_scaling == s
        ratio = float((np.abs(res.q_cmd - prev) / (vmax * DT)).max())
        assert ratio <= s + 1e-9
        steps[s] = max(steps[s], ratio)
        prev = q = res.q_cmd
        t += DT
    assert steps[0.3] > 0.29                                  # the goal is far: the bound binds


def test_a_pause_holds_the_command_and_no_burst_follows():
    robot, tr = _tracker()
    goal = robot.tcp_position(Q0) + [0.2, 0.0, 0.0]
    t, q = _started(tr, robot), Q0.copy()
    for _ in range(20):
        q = _tick(tr, q, goal, t, 1.0).q_cmd
        t += DT
    held = q.copy()
    for _ in range(500):                                      # 1 s paused
        res = _tick(tr, q, goal, t, 0.0)
        assert res.state == 'holding' and res.reason == 'robot paused'
        np.testing.assert_array_equal(res.q_cmd, held)
        t += DT
    res = _tick(tr, q, goal, t, 1.0)                          # the first step after: one step
    assert res.state == 'running'
    assert np.all(np.abs(res.q_cmd - held) <= np.asarray(robot.limits.velocity) * DT + 1e-12)


def test_program_stopped_sends_nothing_and_the_restart_reseeds_where_the_arm_was_moved():
    robot, tr = _tracker(replan_tol_m=0.02)
    goal = robot.tcp_position(Q0) + [0.1, 0.0, 0.0]
    tr.driver.set_program_running(True)
    t, q = _started(tr, robot), Q0.copy()
    for _ in range(20):
        q = _tick(tr, q, goal, t).q_cmd
        t += DT
    tr.driver.set_program_running(False)
    moved = q + np.array([0.1, 0, 0, 0, 0, 0])                 # pushed by hand meanwhile
    for k in range(50):
        res = _tick(tr, q + (moved - q) * k / 49, goal, t)
        assert res.q_cmd is None and res.reason == 'program not running'
        t += DT
    tr.driver.set_program_running(True)
    res = _tick(tr, moved, goal, t)                           # the restart tick: re-seed pending
    assert res.q_cmd is None and res.state == 'waiting'
    for _ in range(2):                                        # 3 consistent samples after it
        t += DT
        assert _tick(tr, moved, goal, t).q_cmd is None
    t += DT
    res = _tick(tr, moved, goal, t)                           # the third: seeded at the arm
    np.testing.assert_allclose(res.q_cmd, moved)
    np.testing.assert_allclose(res.replan_from, robot.tcp_position(moved))
    assert res.state == 'holding' and 're-planned' in res.reason   # the old target is far
    t += DT
    replanned = robot.tcp_position(moved) + [0.005, 0.0, 0.0]     # the controller plans on
    res = _tick(tr, moved, replanned, t)
    assert res.state == 'running' and res.replan_from is None
    assert np.all(np.abs(res.q_cmd - moved) <= np.asarray(robot.limits.velocity) * DT + 1e-12)


def test_a_graph_stop_holds_with_state_stopped():
    robot, tr = _tracker()
    goal = robot.tcp_position(Q0) + [0.1, 0.0, 0.0]
    t, q = _started(tr, robot), Q0.copy()
    q = _tick(tr, q, goal, t).q_cmd
    tr.set_joints(q, t + DT, t + DT)
    res = tr.tick(t + DT, DT, 'stopped by /assist/stop')
    assert res.state == 'stopped' and np.array_equal(res.q_cmd, q)


def test_scaled_ssm_brakes_at_s_squared():
    p = SSMParams()
    assert scaled(p, 1.0) is p and scaled(None, 0.5) is None
    assert scaled(p, 0.5).stop_decel_mps2 == p.stop_decel_mps2 * 0.25
