"""The arm replay (ik_node's tracker on a mock UR over a planned tcp trace) and the
whole-arm clearance trace."""
import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_common.task_status import TaskState
from assist_robot.arm_replay import PersonTrack, replay_task
from assist_robot.clearance import Person, arm_clearance, segment_distances
from assist_robot.clearance_trace import clearance_trace, closest_points
from assist_robot.kinematics import RobotModel
from assist_robot.placement import initial_configuration


def _feeding():
    return load_scenario('feeding', 'no_obstacles').params


def _line(p, seconds=4.0, dt=0.01, speed=0.08):
    """The planner's setpoints: A toward B at ``speed`` [m/s], then resting at the end."""
    a, b = np.array(p.path.start), np.array(p.path.goal)
    u = (b - a) / np.linalg.norm(b - a)
    t = np.arange(0.0, seconds, dt)
    s = np.minimum(speed * t, np.linalg.norm(b - a))
    x = a + s[:, None] * u
    v = np.where((s < np.linalg.norm(b - a))[:, None], speed * u, 0.0)
    return t, x, v


def _resting_person(p, n, **moved):
    h = p.human
    vals = {'head': np.tile(h.head.center, (n, 1)),
            'torso': np.tile(np.add(h.torso.base_center, [0, 0, 0.5 * h.torso.length]), (n, 1)),
            'right_hand': np.tile(h.right_hand.center, (n, 1)),
            'left_hand': np.tile(h.left_hand.center, (n, 1))}
    vals.update(moved)
    return PersonTrack(vals, {k: np.zeros((n, 3)) for k in ('right_hand', 'left_hand')})


@pytest.mark.parametrize('rate', [100.0, 50.0])
def test_the_arm_follows_a_free_path_to_a_millimetre(rate):
    p = _feeding()
    t, x, v = _line(p)
    rot = np.broadcast_to(np.eye(3), (len(t), 3, 3))
    arm = replay_task('feeding', p, t, x, rot, v, _resting_person(p, len(t)), rate_hz=rate)
    assert arm.start_ok and arm.held_ticks == 0
    assert all(s is TaskState.RUNNING for s in arm.state)
    err = np.linalg.norm(arm.tcp - x, axis=1)
    assert err[0] < 1e-5                         # starts where the task starts
    assert err.max() < 2e-3                      # feed-forward: no lag beyond one step's round-off
    lim = RobotModel.for_task('feeding', p).limits
    assert np.all(arm.q >= np.array(lim.lower) - 1e-9) and np.all(arm.q <= np.array(lim.upper) + 1e-9)


def test_a_hand_in_the_way_holds_the_arm_where_it_is_not_where_the_planner_is():
    p = _feeding()
    t, x, v = _line(p)
    n = len(t)
    rot = np.broadcast_to(np.eye(3), (n, 3, 3))
    block = x[150] + [0.0, -0.02, 0.0]          # a hand sitting on the path ahead of 1.5 s
    arm = replay_task('feeding', p, t, x, rot, v, _resting_person(p, n, right_hand=np.tile(block, (n, 1))))
    assert arm.held_ticks > 0 and any('clearance' in r for r in arm.reasons)
    held = np.flatnonzero([s is TaskState.HOLDING for s in arm.state])
    assert np.ptp(arm.q[held[0] + 1:held[-1]], axis=0).max() < 1e-9      # holding: the arm does not move
    assert np.linalg.norm(arm.tcp[-1] - x[-1]) > 0.05                      # and is not where the planner went
    # the arm kept clear by itself: nothing of it entered the hand
    tr = clearance_trace(arm.points, 0.0, p.robot.tool_radius_m, np.tile(block, (n, 1, 1)),
                         np.tile(block, (n, 1, 1)), [p.human.right_hand.radius], [True])
    assert tr.distance[:, -1, 0].min() > 0.0


def test_closest_points_agree_with_segment_distances():
    rng = np.random.default_rng(5)
    p0, p1 = rng.uniform(-1, 1, (40, 3)), rng.uniform(-1, 1, (40, 3))
    q0, q1 = rng.uniform(-1, 1, (40, 3)), rng.uniform(-1, 1, (40, 3))
    q1[0] = q0[0]                                # a sphere
    p1[1] = p0[1] + 1e-3 * (q1[1] - q0[1])       # nearly parallel
    d, s, u = closest_points(p0, p1, q0, q1)
    ref = np.diag(segment_distances(p0, p1, q0, q1))
    np.testing.assert_allclose(d, ref, atol=1e-9)
    pts = p0 + s[:, None] * (p1 - p0) - (q0 + u[:, None] * (q1 - q0))
    np.testing.assert_allclose(np.linalg.norm(pts, axis=1), d, atol=1e-9)   # the points realise it
    assert np.all((s >= 0) & (s <= 1) & (u >= 0) & (u <= 1))


def test_the_clearance_trace_is_ik_nodes_arm_clearance_at_every_tick():
    p = _feeding()
    robot = RobotModel.for_task('feeding', p)
    q0, _ = initial_configuration('feeding', p, robot)
    rng = np.random.default_rng(2)
    qs = q0 + rng.normal(0, 0.3, (6, 6))
    person = Person()
    person.set('head', [0, 0, 0.6], None, 0.1)
    person.set('torso', [0, 0, 0.0], [0, 0, 0.5], 0.1)
    person.set('right_hand', [0.2, 0.4, 0.35], None, 0.075)
    person.set('ring', [0.3, 0.5, 0.4], [0.3, 0.6, 0.4], 0.05, tool=False)
    pts = np.array([robot.capsule_points(q) for q in qs])
    n = len(qs)
    tr = clearance_trace(pts, robot.link_radius, 0.02, np.tile(person.a, (n, 1, 1)), np.tile(person.b, (n, 1, 1)),
                         person.radius, person.tool)
    for k, q in enumerate(qs):
        ref = arm_clearance(pts[k], robot.link_radius, 0.02, person)
        assert tr.minimum[k] == pytest.approx(ref.distance, abs=1e-9)
    assert np.all(np.isinf(tr.distance[:, -1, 3]))      # the tool is not checked against a tool=False part
