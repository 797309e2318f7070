"""The spoon's rigid body as the feeding planner sees it: nearest point, the shifted sphere,
the keep-out spheres in X's space, and the planner acting on the holder."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from assist_common.params.registry import load_scenario
from assist_planner import detour, vec3
from assist_planner.feeding_controller import FeedingConfig, FeedingController, Obstacle
from assist_planner.feeding_sim import simulate
from assist_planner.tool_body import ToolBody

P = load_scenario('feeding', 'no_obstacles').params
BODY = ToolBody.from_params(P.planner.model_copy(update={'tool_body': True}))
HEAD = Obstacle((0.0, 0.0, 0.6), 0.1)
coord = st.floats(-0.5, 0.5, allow_nan=False)
point = st.tuples(coord, coord, coord)


def _surface(x, c, r_obstacle):
    """The body's true smallest surface distance to a sphere, by dense sampling of its axis."""
    best = math.inf
    for i, r in enumerate(BODY.radii):
        a, b = np.add(x, BODY.offsets[i]), np.add(x, BODY.offsets[i + 1])
        for w in np.linspace(0.0, 1.0, 401):
            best = min(best, float(np.linalg.norm(a + w * (b - a) - c)) - r - r_obstacle)
    return best


def test_task_body_is_the_holder_then_the_flange():
    assert BODY.offsets[0] == (0.0, 0.0, 0.0) and len(BODY.radii) == len(BODY.offsets) - 1
    assert ToolBody.from_params(P.planner) is None           # off by default: the thesis's point


@settings(max_examples=60, deadline=None)
@given(point, point)
def test_the_shifted_sphere_gives_x_the_bodys_distance(x, c):
    cs, rs = BODY.as_seen_by_x(x, c, 0.075)
    seen = vec3.norm(vec3.sub(x, cs)) - rs
    sampled = _surface(x, np.array(c), 0.075)    # an upper bound, within half a sample step (0.25 mm)
    assert sampled - 3e-4 <= seen <= sampled + 1e-9


@settings(max_examples=60, deadline=None)
@given(point, st.floats(0.05, 0.2))
def test_keep_out_spheres_contain_every_x_where_the_body_meets_the_sphere(x, rho):
    c = (0.0, 0.4, 0.4)
    spheres = BODY.keep_out_spheres(c, rho)
    meets = _surface(x, np.array(c), rho) < -1e-6
    inside = any(vec3.norm(vec3.sub(x, s)) < r for s, r in spheres)
    assert inside or not meets
    if inside:   # and the union is at most 3 % larger than the capsules
        assert _surface(x, np.array(c), 1.031 * rho + 0.002) < 0.0


def test_bad_bodies_are_refused():
    with pytest.raises(ValueError, match='first point'):
        ToolBody(((0.1, 0.0, 0.0), (0.2, 0.0, 0.0)), (0.01,))
    with pytest.raises(ValueError, match='radii'):
        ToolBody(((0.0, 0.0, 0.0), (0.2, 0.0, 0.0)), (0.01, 0.02))
    with pytest.raises(Exception, match='tool_body_radii_m'):
        load_scenario('feeding', 'no_obstacles', {'planner.tool_body_radii_m': [0.01]})


def test_a_hand_at_the_holder_repels_the_spoon_only_with_the_body():
    """A hand 1 cm below the holder, 16 cm from the spoon along it: the thesis's point field
    barely feels it (β < 0.02 m/s), the body's does, pushing X up."""
    x = (0.0, 0.5, 0.4)
    hand = Obstacle((0.16, 0.5, 0.4 - 0.01 - 0.075 - 0.01), 0.075)
    point_ctrl = FeedingController(FeedingConfig.from_params(P))
    body_ctrl = FeedingController(FeedingConfig.from_params(
        load_scenario('feeding', 'no_obstacles', {'planner.tool_body': True}).params))
    _, info0 = point_ctrl.fields(x, [hand], HEAD)
    u_p, _ = point_ctrl.velocity(x, [hand], HEAD, 0.01)
    u_b, _ = body_ctrl.velocity(x, [hand], HEAD, 0.01)
    assert info0.betas[0] < 0.02
    assert u_b[2] - u_p[2] > 0.1


def test_the_detour_takes_the_holder_around_a_hand():
    """A hand beside the straight path at the holder's side: the spoon point's path is
    clear, the holder's is not; the body's keep-outs make the detour plan around it."""
    p = load_scenario('feeding', 'no_obstacles', {'planner.tool_body': True, 'planner.detour': True}).params
    ctrl = FeedingController(FeedingConfig.from_params(p))
    hand = Obstacle((0.15, 0.45, 0.45), 0.075)
    a, b = tuple(p.path.start), tuple(p.path.goal)
    assert detour.segment_clear(a, b, [detour.KeepOut(hand.center, hand.radius + p.planner.keepout_margin_m)])
    keep = ctrl.keep_outs([hand], HEAD)
    path = detour.plan(a, b, keep)
    assert path is not None and len(path) > 2
    for p0, p1 in zip(path, path[1:]):
        for w in np.linspace(0.0, 1.0, 50):
            xw = tuple(np.add(p0, w * np.subtract(p1, p0)))
            assert _surface(xw, np.array(hand.center), hand.radius) > 0.0


def test_with_a_hand_at_the_holder_the_body_keeps_its_clearance_in_the_sim():
    """hand_on_AB's hand moved 12 cm along +x: off the spoon's line, on the holder's. The
    thesis's point planner runs the holder into it; the body-aware one keeps it clear."""
    ov = {'human.right_hand.center': [0.12, 0.45, 0.45], 'planner.detour': True, 'planner.approach_limit': True}
    for body, ok in ((False, False), (True, True)):
        p = load_scenario('feeding', 'no_obstacles', {**ov, 'planner.tool_body': body}).params
        res = simulate(p)
        ee, hand = np.asarray(res.trace['ee']), np.asarray(res.trace['right_hand'])
        clear = min(_surface(tuple(e), h, p.human.right_hand.radius) for e, h in zip(ee[::10], hand[::10]))
        assert (clear > 0.0) is ok, clear
        if body:
            assert res.metrics['success']


def test_a_hand_beside_b_on_the_holders_side_blocks_the_goal_only_with_the_body():
    """A hand resting 10 cm from B along the holder (tcp -> tool0, +x): B itself is outside its
    keep-out (r + 2 cm = 9.5 cm), but the spoon at B would run its holder through the hand.
    The point planner gets the spoon point there through it (a success by the spoon point,
    the holder inside the hand); with the body the goal counts as blocked, the spoon holds
    with its holder clear of the hand, and the sim reports the block by that hand."""
    b = P.path.goal
    ov = {'human.right_hand.center': [b[0] + 0.1, b[1], b[2]], 'time_limit_s': 10.0,
          'planner.detour': True, 'planner.approach_limit': True}
    for body in (False, True):
        p = load_scenario('feeding', 'no_obstacles', {**ov, 'planner.tool_body': body}).params
        res = simulate(p)
        m = res.metrics
        ee, hand = np.asarray(res.trace['ee']), np.asarray(res.trace['right_hand'])
        clear = min(_surface(tuple(e), h, p.human.right_hand.radius) for e, h in zip(ee[::10], hand[::10]))
        assert m['success'] is not body
        if body:
            assert m['blocked_at_end'] and 'right_hand' in m['blocked_reason']
            assert m['blocked_s'] > 5.0 and clear > p.robot.min_clearance_m
        else:
            assert not m['blocked_at_end'] and clear < 0.0
