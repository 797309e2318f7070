"""IKTracker: tracking, holds, input guards (joint states, target, twist, person) and the
output guard, without ROS."""
import math

import numpy as np
import pytest

from assist_robot.diff_ik import IKSettings
from assist_robot.kinematics import RobotModel
from assist_robot.task_geometry import PersonPart
from assist_robot.tracking import IKTracker, TrackerConfig

Q0 = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
DT = 0.002
HAND = PersonPart('right_hand', 'pose', 0.075)


def _robot():
    return RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))


def _tracker(parts=(), **cfg):
    robot = _robot()
    return robot, IKTracker(robot, IKSettings(position_only=True), TrackerConfig(**cfg), parts)


def _seed(tr, q=Q0, t=0.0, n=3):
    """n consistent joint states ending at t (the arm standing at q)."""
    for k in range(n):
        ts = t - (n - 1 - k) * DT
        assert tr.set_joints(q, ts, ts)


def _run(tr, goal, q, t0, n, person=None):
    """n ticks with a perfect arm (measured = commanded), a fresh target and person."""
    res, t = None, t0
    for k in range(n):
        t = t0 + k * DT
        tr.set_joints(q, t, t)
        tr.set_target(goal, None, t, t)
        if person is not None:
            tr.set_person('right_hand', person, t, t)
        res = tr.tick(t, DT)
        if res.q_cmd is not None:
            q = res.q_cmd
    return res, q, t


def _max_step_ok(robot, a, b):
    return np.all(np.abs(np.asarray(b) - np.asarray(a)) <= np.asarray(robot.limits.velocity) * DT + 1e-12)


def test_converges_and_holds_on_stale_target():
    robot, tr = _tracker()
    goal = robot.tcp_position(Q0) + [0.05, -0.03, 0.04]
    assert tr.tick(0.0, DT).state == 'waiting'                 # no joint state yet: nothing sent
    _seed(tr)
    assert tr.tick(0.0, DT).state == 'holding'                 # no target yet
    res, q, t = _run(tr, goal, Q0.copy(), 0.0, 1000)
    assert res.state == 'running' and np.linalg.norm(robot.tcp_position(q) - goal) < 1e-4
    tr.set_joints(q, t + 1.0, t + 1.0)
    res = tr.tick(t + 1.0, DT)                                 # 1 s after the last target
    assert res.state == 'holding' and 'old' in res.reason
    np.testing.assert_array_equal(res.q_cmd, q)


def test_rejects_out_of_workspace_and_waits_for_person():
    robot, tr = _tracker((HAND,))
    assert not tr.set_target(robot.shoulder_world + [5.0, 0, 0], None, 0.0, 0.0)
    assert 'workspace' in tr.last_reject and tr.rejected == 1
    _seed(tr)
    assert 'workspace' in tr.tick(0.0, DT).reason               # the refusal holds the next tick
    for k in range(3):                                         # until 3 good targets came in
        tr.set_target(robot.tcp_position(Q0) + 0.01, None, k * DT, k * DT)
    tr.set_joints(Q0, 2 * DT, 2 * DT)
    res = tr.tick(2 * DT, DT)
    assert res.state == 'holding' and 'right_hand' in res.reason


def test_clearance_stop_with_a_hand_on_the_forearm():
    """Without SSM (with it the arm backs away: test_separation)."""
    robot = _robot()
    pts = robot.capsule_points(Q0)
    hand = 0.5 * (pts[3] + pts[4])
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(ssm=None), (HAND,))
    assert tr.set_person('right_hand', hand, 0.0, 0.0)
    goal = robot.tcp_position(Q0)      # a target that does not move the arm away: the clearance stays < 0
    q, prev, held = Q0.copy(), tr.clearance(Q0).distance, 0
    assert prev < 0
    _seed(tr)
    for k in range(200):   # below the limit it only moves when that increases the clearance
        t = k * DT
        tr.set_joints(q, t, t)
        tr.set_target(goal, None, t, t)
        tr.set_person('right_hand', hand, t, t)
        res = tr.tick(t, DT)
        if res.state == 'holding':
            held += 1
            assert 'clearance' in res.reason
            np.testing.assert_array_equal(res.q_cmd, q)
        else:
            assert res.clearance.distance >= prev - 1e-12
        prev, q = tr.clearance(res.q_cmd).distance, res.q_cmd
    assert held > 0


# -- /joint_states -------------------------------------------------------------------
@pytest.mark.parametrize('glitch, words', [
    (Q0 + [0.5, 0, 0, 0, 0, 0], 'jumps'),                       # one bad message, far away
    (Q0 + [0, 0, 0, math.nan, 0, 0], 'not finite'),
    (np.array([0.0, -1.2, 3.5, -1.0, -1.5, 0.0]), 'box'),        # elbow beyond +pi
])
def test_a_joint_state_glitch_holds_the_command_instead_of_reseeding_it(glitch, words):
    robot, tr = _tracker()
    goal = robot.tcp_position(Q0) + [0.1, -0.05, 0.05]
    _seed(tr)
    res, q, t = _run(tr, goal, Q0.copy(), 0.0, 50)
    assert res.state == 'running'
    q_before = res.q_cmd.copy()
    t += DT
    assert not tr.set_joints(glitch, t, t)
    assert words in tr.last_reject
    res = tr.tick(t, DT)
    assert res.state == 'holding' and 'joint_states' in res.reason
    np.testing.assert_array_equal(res.q_cmd, q_before)          # not re-seeded from the glitch
    cmds = [q_before]
    for k in range(1, 6):                                      # good samples again: resumes after 3
        tk = t + k * DT
        tr.set_joints(cmds[-1], tk, tk)
        tr.set_target(goal, None, tk, tk)
        res = tr.tick(tk, DT)
        cmds.append(res.q_cmd)
    assert res.state == 'running'
    assert all(_max_step_ok(robot, a, b) for a, b in zip(cmds, cmds[1:]))


def test_wrong_joint_state_names_or_length_hold():
    robot, tr = _tracker()
    _seed(tr)
    tr.set_target(robot.tcp_position(Q0) + 0.01, None, 0.0, 0.0)
    assert tr.tick(0.0, DT).state == 'running'
    assert not tr.set_joints(Q0[:5], DT, DT)
    assert 'expected 6' in tr.last_reject
    tr.refuse('joint_states', 'lacks wrist_3_joint')         # the node's name check
    res = tr.tick(DT, DT)
    assert res.state == 'holding' and 'wrist_3_joint' in res.reason


def test_stale_joint_states_hold():
    robot, tr = _tracker(joint_states_timeout_s=0.2)
    goal = robot.tcp_position(Q0) + [0.05, 0.0, 0.0]
    _seed(tr)
    res, q, t = _run(tr, goal, Q0.copy(), 0.0, 20)
    assert res.state == 'running'
    t2 = t + 0.25                                              # no joint state for 0.25 s
    tr.set_target(goal, None, t2, t2)
    res = tr.tick(t2, DT)
    assert res.state == 'holding' and 'joint_states is stale' in res.reason
    np.testing.assert_array_equal(res.q_cmd, q)


def test_first_joint_states_seed_only_when_consistent():
    robot, tr = _tracker()
    tr.set_target(robot.tcp_position(Q0) + 0.01, None, 0.0, 0.0)
    assert tr.set_joints(Q0, 0.0, 0.0)
    res = tr.tick(0.0, DT)
    assert res.state == 'waiting' and res.q_cmd is None       # one sample is not enough
    assert not tr.set_joints(Q0 + 0.5, DT, DT)                 # inconsistent: refused, count restarts
    assert tr.set_joints(Q0, 2 * DT, 2 * DT) and tr.set_joints(Q0, 3 * DT, 3 * DT)
    assert tr.tick(3 * DT, DT).q_cmd is None
    assert tr.set_joints(Q0, 4 * DT, 4 * DT)
    res = tr.tick(4 * DT, DT)
    assert res.q_cmd is not None and np.max(np.abs(res.q_cmd - Q0)) < 0.01


def test_an_arm_that_does_not_follow_holds_without_reseeding():
    robot, tr = _tracker()
    goal = robot.tcp_position(Q0) + [0.3, -0.2, 0.2]
    _seed(tr)
    held = None
    for k in range(2000):                                      # the arm stays at Q0
        t = k * DT
        tr.set_joints(Q0, t, t)
        tr.set_target(goal, None, t, t)
        res = tr.tick(t, DT)
        assert np.max(np.abs(res.q_cmd - Q0)) <= 0.3 + np.max(robot.limits.velocity) * DT
        if res.state == 'holding':
            held = res
    assert held is not None and 'from the command' in held.reason


# -- output guard ---------------------------------------------------------------------
def test_no_command_steps_beyond_the_speed_limit_or_leaves_the_limits():
    robot = _robot()
    tr = IKTracker(robot, IKSettings(position_only=True, gain=200.0, max_lin_speed=50.0),
                   TrackerConfig(period_s=DT, max_lag_rad=10.0), ())
    goal = robot.tcp_position(Q0) + [-0.4, 0.3, -0.3]
    _seed(tr)
    q, limited = Q0.copy(), 0
    lower, upper = np.array(robot.limits.lower), np.array(robot.limits.upper)
    for k in range(300):
        t = k * DT
        tr.set_joints(q, t, t)
        tr.set_target(goal, None, t, t)
        tr.set_twist([0.9, 0.0, 0.0], [0.0, 0.0, 0.0], t, t)
        res = tr.tick(t, 0.02)                                 # a late tick: 10 periods of dt
        assert _max_step_ok(robot, q, res.q_cmd)
        assert np.all(res.q_cmd >= lower) and np.all(res.q_cmd <= upper)
        limited += res.step_limited
        q = res.q_cmd
    assert limited > 0 and tr.limiter.limited == limited


@pytest.mark.parametrize('v, w, words', [
    ([math.nan, 0.0, 0.0], [0.0, 0.0, 0.0], 'not finite'),
    ([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 'plausible'),            # 5 m/s: implausible
    ([0.0, 0.0, 0.0], [0.0, 3.0, 0.0], 'plausible'),            # 3 rad/s
])
def test_a_refused_twist_holds(v, w, words):
    robot, tr = _tracker()
    goal = robot.tcp_position(Q0) + [0.05, 0.0, 0.0]
    _seed(tr)
    res, q, t = _run(tr, goal, Q0.copy(), 0.0, 10)
    assert res.state == 'running'
    t += DT
    assert not tr.set_twist(v, w, t, t)
    tr.set_joints(q, t, t)
    tr.set_target(goal, None, t, t)
    res = tr.tick(t, DT)
    assert res.state == 'holding' and words in res.reason and 'twist' in res.reason
    np.testing.assert_array_equal(res.q_cmd, q)


def test_feed_forward_twist_is_used_when_fresh():
    robot, tr = _tracker()
    tcp = robot.tcp_position(Q0)
    _seed(tr)
    tr.set_target(tcp, None, 0.0, 0.0)
    tr.set_twist([0.1, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0, 0.0)
    res = tr.tick(0.0, DT)                                     # on target: only the twist moves it
    moved = robot.tcp_position(res.q_cmd) - tcp
    assert res.state == 'running' and moved[0] == pytest.approx(0.1 * DT, rel=0.05)


# -- person streams ---------------------------------------------------------------------
def test_person_stale_and_future_stamps():
    robot, tr = _tracker((HAND,), person_timeout_s=0.4)
    goal = robot.tcp_position(Q0) + [0.05, 0.0, 0.0]
    hand = np.array([0.6, 0.6, 0.6])
    _seed(tr)
    res, q, t = _run(tr, goal, Q0.copy(), 0.0, 10, person=hand)
    assert res.state == 'running'

    def tick(tk, person_stamp=None):
        tr.set_joints(q, tk, tk)
        tr.set_target(goal, None, tk, tk)
        if person_stamp is not None:
            tr.set_person('right_hand', hand, person_stamp, tk)
        return tr.tick(tk, DT)

    # A sample stamped 10 s ahead is refused: it neither refreshes the part nor hides staleness,
    # and the next tick holds.
    t += DT
    assert not tr.set_person('right_hand', hand, t + 10.0, t)
    assert 'future' in tr.last_reject and tr.guard.stamp('right_hand') < t
    assert tick(t).state == 'holding'
    for k in range(1, 3):                                      # 2 good samples: still holding
        assert tick(t + k * DT, t + k * DT).state == 'holding'
    assert tick(t + 3 * DT, t + 3 * DT).state == 'running'    # the 3rd: resumes
    t_last = t + 3 * DT
    assert tick(t_last + 0.35).state == 'running'             # 0.35 s without the hand: fresh enough
    res = tick(t_last + 0.45)                                 # 0.45 s > person_timeout_s
    assert res.state == 'holding' and 'right_hand' in res.reason and 'stale' in res.reason


def test_person_jump_is_refused_and_the_old_position_kept():
    robot, tr = _tracker((HAND,))
    assert tr.set_person('right_hand', [0.6, 0.6, 0.6], 0.0, 0.0)
    assert not tr.set_person('right_hand', [0.6, 0.6, 2.6], 0.03, 0.03)   # 2 m in 30 ms
    np.testing.assert_array_equal(tr.person.a[0], [0.6, 0.6, 0.6])
    assert 'jumps' in tr.last_reject


def test_person_path_parts_and_oriented_capsules():
    robot = _robot()
    arm = PersonPart('arm_axis', 'path', 0.05, tool=False)
    torso = PersonPart('torso', 'pose', 0.1, length=0.5)
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(), (arm, torso))
    pts = np.array([[0.0, 0.5, 0.3], [0.2, 0.5, 0.3], [0.3, 0.5, 0.4], [0.3, 0.5, 0.6]])
    assert tr.set_person('arm_axis', pts, 0.0, 0.0)
    assert not tr.set_person('arm_axis', pts[:1], 0.01, 0.01)
    assert tr.set_person('torso', [0.0, 0.0, 0.25], 0.0, 0.0, rotation=np.eye(3))
    i = tr.person.names.index('torso')
    np.testing.assert_allclose(tr.person.a[i], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(tr.person.b[i], [0.0, 0.0, 0.5])
    assert sorted(tr.person.names) == ['arm_axis/0', 'arm_axis/1', 'arm_axis/2', 'torso']
    assert not tr.person.tool[tr.person.names.index('arm_axis/0')]


def test_person_monitoring_off_needs_no_person_and_checks_no_clearance():
    robot = _robot()
    pts = robot.capsule_points(Q0)
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(person_monitoring='off'), (HAND,))
    assert not tr.set_person('right_hand', 0.5 * (pts[3] + pts[4]), 0.0, 0.0)   # ignored
    _seed(tr)
    tr.set_target(robot.tcp_position(Q0) + [0.02, 0.0, 0.0], None, 0.0, 0.0)
    res = tr.tick(0.0, DT)
    assert res.state == 'running' and res.clearance is None and tr.clearance(Q0) is None
    with pytest.raises(ValueError, match='person_monitoring'):
        TrackerConfig(person_monitoring='sometimes')


def test_person_monitoring_required_holds_without_every_part():
    robot = _robot()
    parts = (HAND, PersonPart('left_hand', 'pose', 0.075))
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(), parts)
    _seed(tr)
    tr.set_target(robot.tcp_position(Q0) + 0.01, None, 0.0, 0.0)
    tr.set_person('right_hand', [0.6, 0.6, 0.6], 0.0, 0.0)
    res = tr.tick(0.0, DT)
    assert res.state == 'holding' and 'left_hand' in res.reason
    tr.set_person('left_hand', [-0.6, 0.6, 0.6], 0.0, 0.0)
    assert tr.tick(0.0, DT).state == 'running'


def test_a_late_twist_is_not_used_but_does_not_hold():
    robot, tr = _tracker(twist_timeout_s=0.1, target_timeout_s=0.5)
    tcp = robot.tcp_position(Q0)
    _seed(tr)
    tr.set_target(tcp, None, 0.3, 0.3)
    assert tr.set_twist([0.1, 0.0, 0.0], [0.0, 0.0, 0.0], 0.15, 0.3)   # delivered 0.15 s late
    tr.set_joints(Q0, 0.3, 0.3)
    res = tr.tick(0.3, DT)
    assert res.state == 'running'
    np.testing.assert_allclose(robot.tcp_position(res.q_cmd), tcp, atol=1e-9)   # no feed-forward


def test_a_seed_just_beyond_a_limit_is_clipped_into_it():
    robot, tr = _tracker()
    q = Q0.copy()
    q[2] = math.pi + 5e-4                                      # measured 0.5 mrad past the elbow limit
    _seed(tr, q)
    tr.set_target(robot.tcp_position(Q0), None, 0.0, 0.0)
    res = tr.tick(0.0, DT)
    assert res.state == 'running' and res.q_cmd[2] <= math.pi


def test_a_person_pose_with_a_bad_quaternion_holds_the_next_tick():
    """ik_node checks every person pose's quaternion (check_pose), used or not (a hand's
    orientation is not), and hands the refusal to the tracker: the arm holds at the next
    tick and resumes after three good samples."""
    from assist_common.ros_msgs import InputError, check_pose, pose_stamped
    with pytest.raises(InputError, match='quaternion'):
        check_pose(pose_stamped(0.0, [0.6, 0.6, 0.6], (0.0, 0.0, 0.0, 0.5)))
    robot, tr = _tracker((HAND,))
    goal = robot.tcp_position(Q0) + [0.05, 0.0, 0.0]
    hand = np.array([0.6, 0.6, 0.6])
    _seed(tr)
    res, q, t = _run(tr, goal, Q0.copy(), 0.0, 10, person=hand)
    assert res.state == 'running'
    t += DT
    tr.refuse('right_hand', 'orientation quaternion has norm 0.5000, expected 1')
    tr.set_joints(q, t, t)
    tr.set_target(goal, None, t, t)
    res = tr.tick(t, DT)
    assert res.state == 'holding' and 'quaternion' in res.reason
    np.testing.assert_array_equal(res.q_cmd, q)                  # not a step
    states = []
    for k in range(1, 4):
        tk = t + k * DT
        tr.set_joints(q, tk, tk)
        tr.set_target(goal, None, tk, tk)
        tr.set_person('right_hand', hand, tk, tk)
        states.append(tr.tick(tk, DT).state)
    assert states == ['holding', 'holding', 'running']


def test_the_target_is_carried_forward_with_its_twist_to_the_tick_time():
    """A target stamped 8 ms before the tick, moving at 0.1 m/s: the step aims at where it is
    now (p + v·a), so the error the IK reports is to that point; the lead is capped at
    target_lead_max_s; without a twist the target is used as measured."""
    robot, tr = _tracker(target_lead_max_s=0.02)
    tcp = robot.tcp_position(Q0)
    _seed(tr, t=0.0)
    v = np.array([0.1, 0.0, 0.0])
    tr.set_joints(Q0, 0.008, 0.008)
    tr.set_target(tcp, None, 0.0, 0.0)
    tr.set_twist(v, [0.0, 0.0, 0.0], 0.0, 0.0)
    res = tr.tick(0.008, DT)
    assert res.state == 'running' and res.pos_error == pytest.approx(0.1 * 0.008, rel=1e-6)
    robot, tr = _tracker(target_lead_max_s=0.004)
    _seed(tr, t=0.0)
    tr.set_joints(Q0, 0.008, 0.008)
    tr.set_target(tcp, None, 0.0, 0.0)
    tr.set_twist(v, [0.0, 0.0, 0.0], 0.0, 0.0)
    assert tr.tick(0.008, DT).pos_error == pytest.approx(0.1 * 0.004, rel=1e-6)    # capped
    robot, tr = _tracker()
    _seed(tr, t=0.0)
    tr.set_joints(Q0, 0.008, 0.008)
    tr.set_target(tcp, None, 0.0, 0.0)
    assert tr.tick(0.008, DT).pos_error == pytest.approx(0.0, abs=1e-9)             # no twist: no lead
