import numpy as np
import pytest

from assist_robot.clearance import Person
from assist_robot.diff_ik import IKSettings
from assist_robot.kinematics import RobotModel
from assist_robot.tracking import IKTracker, TargetError, TrackerConfig

Q0 = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])


def _tracker(person=None, parts=()):
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    return robot, IKTracker(robot, IKSettings(position_only=True), TrackerConfig(), person or Person(), parts)


def test_converges_and_holds_on_stale_target():
    robot, tr = _tracker()
    goal = robot.tcp_position(Q0) + [0.05, -0.03, 0.04]
    assert tr.tick(Q0, 0.0, 0.002).state == 'holding'          # no target yet
    q = Q0.copy()
    for k in range(1000):
        t = k * 0.002
        tr.set_target(goal, None, t)
        res = tr.tick(q, t, 0.002)
        q = res.q_cmd
    assert res.state == 'running' and np.linalg.norm(robot.tcp_position(q) - goal) < 1e-4
    res = tr.tick(q, 2.0 + 1.0, 0.002)                          # 1 s after the last target
    assert res.state == 'holding' and 'old' in res.reason
    np.testing.assert_array_equal(res.q_cmd, q)


def test_rejects_out_of_workspace_and_waits_for_person():
    robot, tr = _tracker(Person(), ('right_hand',))
    with pytest.raises(TargetError, match='workspace'):
        tr.set_target(robot.shoulder_world + [5.0, 0, 0], None, 0.0)
    tr.set_target(robot.tcp_position(Q0) + 0.01, None, 0.0)
    res = tr.tick(Q0, 0.0, 0.002)
    assert res.state == 'holding' and 'right_hand' in res.reason


def test_clearance_stop_with_a_hand_on_the_forearm():
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    pts = robot.capsule_points(Q0)
    person = Person()
    person.set('right_hand', 0.5 * (pts[3] + pts[4]), radius=0.075)
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(), person, ('right_hand',))
    tr.person_seen('right_hand', 0.0)
    tcp = robot.tcp_position(Q0)
    goal = tcp.copy()      # a target that does not move the arm away: the clearance stays < 0
    tr.set_target(goal, None, 0.0)
    q, prev, held = Q0.copy(), tr.clearance(Q0).distance, 0
    assert prev < 0
    for k in range(200):   # below the limit it only moves when that increases the clearance
        res = tr.tick(q, k * 0.002, 0.002)
        tr.set_target(goal, None, k * 0.002)
        tr.person_seen('right_hand', k * 0.002)
        if res.state == 'holding':
            held += 1
            assert 'clearance' in res.reason
            np.testing.assert_array_equal(res.q_cmd, q)
        else:
            assert res.clearance.distance >= prev - 1e-12
        prev, q = tr.clearance(res.q_cmd).distance, res.q_cmd
    assert held > 0
