"""Feeding controller (eqs. 1.21–1.22): directions, design limits, safety properties."""

import pytest
from hypothesis import given, settings, strategies as st

from assist_common.params.registry import load_scenario
from assist_planner import vec3
from assist_planner.feeding_controller import FeedingConfig, FeedingController, Obstacle

P = load_scenario('feeding', 'no_obstacles').params
HEAD = Obstacle((0.0, 0.0, 0.6), 0.1)
FAR = [Obstacle((0.35, 0.0, 0.2), 0.075), Obstacle((-0.35, 0.0, 0.2), 0.075)]


def test_free_motion_is_gamma_along_v():
    ctrl = FeedingController(FeedingConfig.from_params(P))
    x = (0.0, 0.7, 0.3)
    u, info = ctrl.fields(x, FAR, HEAD)
    v = vec3.unit(vec3.sub((0.0, 0.18, 0.6), x))
    assert info.s == 0.0 and info.gamma == pytest.approx(0.02)
    assert vec3.dot(vec3.unit(u), v) > 0.999
    assert vec3.norm(u) == pytest.approx(0.02, abs=1e-3)


def test_hand_repels_along_w():
    ctrl = FeedingController(FeedingConfig.from_params(P))
    x = (0.0, 0.5, 0.4)
    hand = Obstacle((0.0, 0.5, 0.4 - 0.075 - 0.01), 0.075)   # 1 cm below X
    u0, _ = ctrl.fields(x, [FAR[1]], HEAD)
    u1, info = ctrl.fields(x, [hand, FAR[1]], HEAD)
    du = vec3.sub(u1, u0)
    assert du[2] > 0 and abs(du[0]) < 1e-12 and abs(du[1]) < 1e-9
    assert vec3.norm(du) == pytest.approx(info.betas[0])


def test_head_field_wins_at_the_surface():
    ctrl = FeedingController(FeedingConfig.from_params(P))
    x = (0.0, 0.1005, 0.6)
    u, info = ctrl.fields(x, FAR, HEAD)
    assert info.eps == P.planner.eps_cap and u[1] > 0


def test_step_never_jumps_into_head():
    ctrl = FeedingController(FeedingConfig.from_params(P))
    x = (0.0, 0.13, 0.6)
    hand = Obstacle((0.0, 0.13 + 0.076, 0.6), 0.075)           # pushes X towards the head
    for _ in range(50):
        x, u, info = ctrl.step(x, [hand, hand], HEAD, 1.0)      # absurdly large dt
        assert vec3.norm(vec3.sub(x, HEAD.center)) > HEAD.radius


#: Two hands' centres (x, y, z) [m] anywhere around A-B.
TWO_HANDS = (st.floats(-0.25, 0.25), st.floats(0.15, 0.75), st.floats(0.25, 0.8)) * 2


def _run_among_static_hands(ctrl, x, hands, dt):
    """Steps from ``x`` among fixed ``hands`` until the goal or 20 s: |u| within the speed
    bound and X outside the head at every step; the points X passed."""
    bound = ctrl.cfg.speed_bound(2)
    passed = []
    for _ in range(int(20 / dt)):
        if ctrl.reached(x):
            break
        x, u, _ = ctrl.step(x, hands, HEAD, dt)
        assert vec3.norm(u) <= bound + 1e-12
        assert vec3.norm(vec3.sub(x, HEAD.center)) - HEAD.radius > 0.0
        passed.append(x)
    return passed


@settings(max_examples=40, deadline=None)
@given(*TWO_HANDS, st.sampled_from([0.1, 0.02]))
def test_random_static_hands_never_into_head_and_speed_bounded(rx, ry, rz, lx, ly, lz, dt):
    ctrl = FeedingController(FeedingConfig.from_params(P))
    hands = [Obstacle((rx, ry, rz), 0.075), Obstacle((lx, ly, lz), 0.075)]
    _run_among_static_hands(ctrl, (0.0, 0.7, 0.3), hands, dt)


@settings(max_examples=15, deadline=None)
@given(*TWO_HANDS)
def test_ours_never_into_a_hand_or_the_head_and_speed_bounded(rx, ry, rz, lx, ly, lz):
    """Static hands anywhere around A-B (A itself kept outside them): ours (the detour and the
    approach limit) never enters a hand or the head, and |u| stays within the bound."""
    a = (0.0, 0.7, 0.3)
    hands = [Obstacle((rx, ry, rz), 0.075), Obstacle((lx, ly, lz), 0.075)]
    if any(vec3.norm(vec3.sub(a, h.center)) < h.radius + 0.03 for h in hands):
        return
    p = load_scenario('feeding', 'no_obstacles', {'planner.detour': True, 'planner.approach_limit': True}).params
    for x in _run_among_static_hands(FeedingController(FeedingConfig.from_params(p)), a, hands, 0.02):
        assert min(vec3.norm(vec3.sub(x, h.center)) - h.radius for h in hands) > 0.0
