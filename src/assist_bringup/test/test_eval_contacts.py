"""Contacts and who caused them; failure causes and solvable scenes (the rules of
assist_bringup.eval.contacts and .causes, one test per rule)."""
import numpy as np
import pytest

from assist_bringup.eval import causes, contacts
from assist_bringup.eval.contacts import Contact
from assist_common.params.registry import load_scenario
from assist_planner.arm_axis import ArmAxis
from assist_robot.clearance_trace import clearance_trace
from human_sim.measurement import MeasurementModel

DT = 0.01


def _arm_along_x(n, x0, vx):
    """A straight 'arm' of 9 chain points along z at x = x0 + vx t (tool the last segment)."""
    t = np.arange(n) * DT
    pts = np.zeros((n, 9, 3))
    pts[:, :, 2] = np.linspace(0.0, 0.8, 9)[None, :]
    pts[:, :, 0] = (x0 + vx * t)[:, None]
    return t, pts


def _ball(n, x0, vx, z=0.45):
    t = np.arange(n) * DT
    c = np.zeros((n, 1, 3))
    c[:, 0, 0] = x0 + vx * t
    c[:, 0, 2] = z
    return c


def _contacts(t, pts, ball, r=0.05, link=0.03):
    tr = clearance_trace(pts, link, 0.01, ball, ball, [r], [True])
    return contacts.capsule_contacts(t, pts, ball, ball, tr, ['right_hand'])


def test_an_arm_moving_into_a_resting_hand_is_robot_caused():
    t, pts = _arm_along_x(200, 0.0, 0.1)                  # 0.1 m/s toward the hand at x = 0.15
    found = _contacts(t, pts, _ball(200, 0.15, 0.0))
    assert found and found[0].kind == 'robot'
    assert found[0].robot_speed == pytest.approx(0.1, rel=1e-6) and found[0].person_speed == pytest.approx(0.0)
    assert found[0].t == pytest.approx(0.7, abs=DT + 1e-9)   # gap 0.15 - 0.08 closed at 0.1 m/s


def test_a_hand_moving_into_a_resting_arm_is_person_caused():
    t, pts = _arm_along_x(200, 0.0, 0.0)
    found = _contacts(t, pts, _ball(200, 0.15, -0.1))
    assert found and found[0].kind == 'person'
    assert found[0].person_speed == pytest.approx(0.1, rel=1e-6) and found[0].robot_speed == pytest.approx(0.0)


def test_an_arm_retreating_slower_than_the_hand_is_still_person_caused():
    t, pts = _arm_along_x(200, 0.0, -0.05)                 # backing away at 5 cm/s
    found = _contacts(t, pts, _ball(200, 0.15, -0.2))
    assert found and found[0].kind == 'person' and found[0].robot_speed == pytest.approx(-0.05, rel=1e-6)


def test_below_one_centimetre_per_second_toward_the_person_is_not_the_robots_doing():
    t, pts = _arm_along_x(400, 0.0, 0.009)
    found = _contacts(t, pts, _ball(400, 0.1, -0.1))
    assert found and found[0].kind == 'person'
    t, pts = _arm_along_x(400, 0.0, 0.011)
    found = _contacts(t, pts, _ball(400, 0.1, -0.1))
    assert found and found[0].kind == 'robot'             # whatever the person did at the same time


def test_each_touching_episode_is_one_contact_judged_at_its_onset():
    t, pts = _arm_along_x(300, 0.0, 0.0)
    x = 0.15 - 0.1 * np.sin(np.arange(300) * DT * 2 * np.pi / 1.5)    # the hand swings in and out twice
    ball = np.zeros((300, 1, 3))
    ball[:, 0, 0], ball[:, 0, 2] = x, 0.45
    found = _contacts(t, pts, ball)
    assert len(found) == 2 and all(c.kind == 'person' for c in found)
    assert all(c.depth < 0 for c in found) and found[1].t > found[0].t + 1.0


def test_no_contact_no_kind():
    t, pts = _arm_along_x(50, 0.0, 0.0)
    assert _contacts(t, pts, _ball(50, 0.5, 0.0)) == []
    assert contacts.kind_of([]) == '' and contacts.decisive([]) is None


def _axis(n, shift):
    pts = np.array([[0.0, 0.0, 0.0], [0.27, 0.0, 0.0], [0.32, 0.0, 0.02], [0.5, 0.0, 0.25]])
    return np.array([pts + [0.0, 0.0, shift(k * DT)] for k in range(n)])


def test_axis_closest_is_arm_axis_closest():
    rng = np.random.default_rng(4)
    arm = _axis(50, lambda t: 0.01 * t) + rng.normal(0, 0.002, (50, 4, 3))
    x = rng.uniform([-0.1, -0.1, -0.1], [0.6, 0.1, 0.3], (50, 3))
    d, foot, arc = contacts.axis_closest(arm, x)
    for k in range(50):
        ref = ArmAxis.from_points(arm[k]).closest(tuple(x[k]))
        assert d[k] == pytest.approx(ref.distance, abs=1e-9)
        assert arc[k] == pytest.approx(ref.arc_length, abs=1e-9)
        np.testing.assert_allclose(foot[k], ref.point, atol=1e-9)


def test_a_ring_drifting_off_a_still_arm_is_robot_caused():
    n = 100
    arm = _axis(n, lambda t: 0.0)
    ring = np.zeros((n, 3))
    ring[:, 0] = 0.1
    ring[:, 1] = 0.02 + 0.05 * np.arange(n) * DT             # centre moving off the axis at 5 cm/s
    found, dist = contacts.ring_contacts(np.arange(n) * DT, ring, arm, 0.03)
    assert len(found) == 1 and found[0].kind == 'robot' and found[0].robot_speed == pytest.approx(0.05, rel=1e-6)
    assert found[0].part == 'arm_axis' and found[0].robot == 'ring' and dist.max() > 0.03


def test_an_arm_moving_inside_a_still_ring_is_person_caused():
    n = 100
    arm = _axis(n, lambda t: -0.1 * t)                       # the arm drops at 0.1 m/s
    ring = np.tile([0.1, 0.0, 0.01], (n, 1))
    found, _ = contacts.ring_contacts(np.arange(n) * DT, ring, arm, 0.03)
    assert len(found) == 1 and found[0].kind == 'person'
    assert found[0].person_speed == pytest.approx(0.1, rel=1e-3)


# -- failure causes ---------------------------------------------------------------------

def _feeding(**over):
    return load_scenario('feeding', 'no_obstacles', over).params


def _fail(p, task='feeding', found=(), reached=False, err=0.0, sense=None, blocked=False, lost=False):
    return causes.cause(task, p, success=False, contacts=list(found), sense=sense or causes.Sensing((), 0.0),
                        blocked=blocked, stale_beyond_slack=lost, planned_reached=reached, arm_final_error_m=err)


def _c(kind_speed, person_speed, t=1.0):
    return Contact(t, 'link 3', 'right_hand', kind_speed, person_speed, -0.01, 0.1)


def test_goal_blocked_is_a_hand_sitting_on_b_for_the_whole_time_limit():
    b = [0.0, 0.18, 0.6]
    assert causes.goal_blocked(_feeding(**{'human.right_hand.center': b}))
    assert causes.goal_blocked(_feeding(**{'human.right_hand.center': [0.05, 0.18, 0.6]}))   # within r + 2 cm
    assert not causes.goal_blocked(_feeding(**{'human.right_hand.center': [-0.12, 0.18, 0.6]}))
    swinging = {'human.right_hand.center': b, 'human.right_hand.motion.kind': 'sine_z',
                'human.right_hand.motion.amplitude_m': 0.3, 'human.right_hand.motion.frequency': 1.0}
    assert not causes.goal_blocked(_feeding(**swinging))     # it leaves B free now and then
    assert not causes.goal_blocked(_feeding())


def test_goal_blocked_counts_the_arm_rigid_with_the_spoon_at_b():
    """A hand 10 cm from B on the holder's side: B itself is outside its keep-out (r + 2 cm =
    9.5 cm), but the spoon at B runs its holder through the hand; 12 cm on the other side it is
    free (the spoon itself a capsule of robot.tool_radius_m)."""
    p = _feeding()
    offsets, radii = causes.spoon_body(p)
    np.testing.assert_allclose(offsets[0], 0.0)
    side = offsets[1] / np.linalg.norm(offsets[1])            # tcp -> tool0
    assert np.linalg.norm(offsets[1]) > 0.1
    np.testing.assert_allclose(radii, [p.robot.tool_radius_m, 0.06])
    b = np.array(p.path.goal)
    for d, blocked in ((0.1, True), (-0.12, False)):
        assert causes.goal_blocked(_feeding(**{'human.right_hand.center': (b + d * side).tolist()})) is blocked
    # the body's distance: the holder's axis through the hand's centre, less its radius
    assert causes.body_distance(offsets, radii, b, b + 0.1 * side)[0] == pytest.approx(-radii[0])


def test_sensing_stale_stretches_follow_latency_losses_and_timeout():
    m = MeasurementModel(10.0, latency_s=0.05)
    s = causes.sensing(m, 0.5, 10.0)
    assert s.stale == ((0.0, 0.05),) and s.total_s == pytest.approx(0.05)     # only before the first arrival
    m = MeasurementModel(10.0, dropouts=((2.0, 3.0),))
    s = causes.sensing(m, 0.5, 10.0)
    assert s.total_s == pytest.approx(2.6) and s.at(4.0) and not s.at(2.2)      # 1.9 s fresh to 2.4 s, next at 5 s
    m = MeasurementModel(10.0, dropouts=((8.0, 5.0),))
    assert causes.sensing(m, 0.5, 10.0).stale[-1] == pytest.approx((8.4, 10.0))


def test_causes_in_their_order():
    p = _feeding()
    assert _fail(p, found=[Contact(0.0, 'link 2', 'left_hand', 0.0, 0.0, -0.1, 5.0)]) == 'contact_at_start'
    assert _fail(p, found=[_c(0.05, 0.5)], blocked=True) == 'robot_contact'            # the robot's, whatever else
    assert _fail(p, found=[_c(0.0, 0.25)]) == 'person_faster_than_retreat'             # beta_max 0.2 m/s
    assert _fail(p, 'dressing', found=[_c(0.0, 0.25)]) == 'arm_faster_than_ring'
    assert _fail(p, found=[_c(0.0, 0.1)], sense=causes.Sensing(((0.5, 1.5),), 1.0)) == 'sensing_lost'
    assert _fail(p, found=[_c(0.0, 0.1)]) == 'planner'          # a slow hand touched: the robot could retreat
    assert _fail(p, lost=True) == 'sensing_lost'
    assert _fail(p, blocked=True) == 'goal_blocked'
    assert _fail(p, reached=True, err=0.3) == 'arm_held'
    assert _fail(p, reached=True, err=0.001) == 'planner'
    assert _fail(p) == 'planner'
    assert causes.cause('feeding', p, success=True, contacts=[], sense=causes.Sensing((), 0.0), blocked=False,
                        stale_beyond_slack=False, planned_reached=True, arm_final_error_m=0.0) == ''
    for task, names in causes.CAUSES.items():
        assert names[-1] == 'planner' and len(set(names)) == len(names)


def test_solvable_excludes_blocked_goal_start_contact_and_lost_sensing():
    p = _feeding(**{'human.right_hand.center': [0.0, 0.18, 0.6]})
    ok, blocked, lost = causes.solvable('feeding', p, causes.Sensing((), 0.0))
    assert (ok, blocked, lost) == (False, True, False)
    p = _feeding()
    assert causes.solvable('feeding', p, causes.Sensing((), 0.0)) == (True, False, False)
    assert not causes.solvable('feeding', p, causes.Sensing((), 0.0), [_c(0.0, 0.0, t=0.0)])[0]
    slack = p.time_limit_s - causes.t_nominal('feeding', p)
    assert causes.solvable('feeding', p, causes.Sensing(((0.0, slack + 1),), slack + 1)) == (False, False, True)


def _dressing(**over):
    return load_scenario('dressing', 'dynamic_a0', over).params


def test_an_arm_that_leaves_the_ring_before_its_second_sample_arrives_is_not_solvable():
    slow_sensor = MeasurementModel(10.0, latency_s=0.1)          # second sample at 0.1 s, arrives 0.2 s
    fast = _dressing(**{'arm.shoulder_rate': 2.0})                # the hand moves ~0.3 m/s from t = 0
    s = causes.sensing(slow_sensor, 0.5, fast.time_limit_s)
    assert s.velocity_known_s == pytest.approx(0.2)
    assert causes.moved_before_sensed(fast, s)
    assert not causes.solvable('dressing', fast, s)[0]
    assert _fail(fast, 'dressing', found=[_c(0.0, 0.3, t=0.1)], sense=s) == 'moved_before_sensed'
    assert _fail(fast, 'dressing', found=[_c(0.0, 0.3, t=0.5)], sense=s) == 'arm_faster_than_ring'  # later: not that
    quick = causes.sensing(MeasurementModel(60.0), 0.5, fast.time_limit_s)    # known after 17 ms
    assert not causes.moved_before_sensed(fast, quick)
    slow = _dressing(**{'arm.shoulder_rate': 0.5})
    assert not causes.moved_before_sensed(slow, s) and causes.solvable('dressing', slow, s)[0]
