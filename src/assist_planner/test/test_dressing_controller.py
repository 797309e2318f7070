"""Dressing controller (eq. 1.33): tangent attraction, pull towards the axis, stop at s = 1."""
import numpy as np
import pytest

from assist_common.params.dressing import THESIS_LOOP
from assist_common.params.registry import load_scenario
from assist_planner import vec3
from assist_planner.arm_axis import ArmAxis
from assist_planner.dressing_controller import DressingConfig, DressingController
from human_sim.scene import HumanSim

P = load_scenario('dressing', 'static_45', THESIS_LOOP).params      # eq. 1.33 as the thesis has it
AXIS = ArmAxis.from_points(HumanSim.for_task('dressing', P).truth(0).paths['arm_axis'])


def test_on_axis_velocity_is_gamma_along_tangent():
    ctrl = DressingController(DressingConfig.from_params(P))
    x = AXIS.point_at(0.1)
    u, info = ctrl.velocity(x, AXIS)
    assert info.closest.distance == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(u, np.array(info.closest.tangent) * info.gamma)


def test_off_axis_pull_is_beta2_towards_T():
    ctrl = DressingController(DressingConfig.from_params(P))
    x = vec3.add(AXIS.point_at(0.1), (0.0, 0.02, 0.0))
    u, info = ctrl.velocity(x, AXIS)
    pull = vec3.sub(u, vec3.scale(info.closest.tangent, info.gamma))
    assert vec3.norm(pull) == pytest.approx(222.222 * 0.02 ** 2, rel=1e-3)
    assert vec3.unit(pull) == pytest.approx((0.0, -1.0, 0.0))


def test_loop_ends_at_shoulder():
    ctrl = DressingController(DressingConfig.from_params(P))
    x, n = vec3.add(AXIS.A, (0.0, 0.029, 0.0)), 0
    while True:
        x, u, info = ctrl.step(x, AXIS, 0.1)
        n += 1
        if ctrl.done(info) or n > 1000:
            break
    assert ctrl.done(info) and np.allclose(info.closest.point, AXIS.D)
    assert vec3.norm(u) <= ctrl.cfg.speed_bound + 1e-12


def _ours(**kw):
    from dataclasses import replace
    return DressingController(replace(DressingConfig.from_params(P), **kw))


def test_feed_forward_adds_the_arm_velocity_at_T():
    """A translating axis: with feed-forward the ring moves with it; without, only γ and β."""
    v = np.full((4, 3), [0.0, 0.25, 0.0])
    x = vec3.add(AXIS.point_at(0.1), (0.0, 0.01, 0.0))
    u_thesis, info = _ours(feed_forward=False).velocity(x, AXIS, v)
    u_ours, _ = _ours(feed_forward=True).velocity(x, AXIS, v)
    np.testing.assert_allclose(np.subtract(u_ours, u_thesis), v[0], atol=1e-12)


def test_the_velocity_at_T_is_interpolated_along_its_piece():
    from assist_planner.dressing_controller import velocity_at
    v = np.array([[0.0, 0.0, 0.3], [0.0, 0.0, 0.2], [0.0, 0.0, 0.1], [0.0, 0.0, 0.0]])
    assert velocity_at(AXIS, 0.0, v)[2] == pytest.approx(0.3)
    assert velocity_at(AXIS, 0.5 * AXIS.l1, v)[2] == pytest.approx(0.25)
    assert velocity_at(AXIS, AXIS.length, v)[2] == pytest.approx(0.0)


def test_a_ring_following_a_swinging_arm_keeps_its_gap_only_with_feed_forward():
    """Closed loop on the true axis of dynamic_a1.5 (the thesis's failure): the fed-forward ring
    stays well inside the 30 mm gap."""
    p = load_scenario('dressing', 'dynamic_a1.5', {'dt': 0.01}).params
    human = HumanSim.for_task('dressing', p)

    def worst(ff: bool) -> float:
        ctrl = _ours(feed_forward=ff)
        axis = ArmAxis.from_points(human.truth(0.0).paths['arm_axis'])
        x, d = axis.A, 0.0
        for k in range(600):
            t = k * 0.01
            pts = human.truth(t).paths['arm_axis']
            vel = (human.truth(t + 1e-4).paths['arm_axis'] - pts) / 1e-4
            axis = ArmAxis.from_points(pts)
            x, _, info = ctrl.step(x, axis, 0.01, vel)
            d = max(d, info.closest.distance)
        return d
    assert worst(False) > 0.025
    assert worst(True) < 0.01


def test_the_end_waits_until_the_ring_has_passed_the_shoulder_by_the_margin():
    ctrl = _ours(end_margin_sigma=2.0)
    d_eq = ctrl.cfg.overshoot_eq_m
    assert d_eq == pytest.approx(0.03 * np.sqrt(0.01 / 0.2))
    assert ctrl.cfg.end_margin(0.001) == pytest.approx(0.002)
    assert ctrl.cfg.end_margin(1.0) == pytest.approx(0.5 * d_eq)       # capped: still reachable
    at_d = vec3.add(AXIS.D, vec3.scale(AXIS.u2, 0.001))                 # 1 mm past D: s = 1
    _, info = ctrl.velocity(at_d, AXIS)
    assert info.s == pytest.approx(1.0)
    assert not ctrl.done(info, at_d, AXIS, sigma_d=0.001)              # 2 mm needed
    assert _ours(end_margin_sigma=0.0).done(info, at_d, AXIS, 0.001)   # the thesis: s = 1 ends
    past = vec3.add(AXIS.D, vec3.scale(AXIS.u2, 0.0025))
    _, info = ctrl.velocity(past, AXIS)
    assert ctrl.done(info, past, AXIS, sigma_d=0.001)


def test_with_the_axis_pull_the_end_stays_reachable():
    """The pull acts across the tangent only: beyond D the ring still settles where γ_min
    balances β (6.7 mm), so a margin of 2 σ = 2 mm past the shoulder is reached."""
    ctrl = _ours(axis_gain=15.0, end_margin_sigma=2.0)
    x = AXIS.A
    for _ in range(4000):
        x, _, info = ctrl.step(x, AXIS, 0.01)
        if ctrl.done(info, x, AXIS, sigma_d=0.001):
            break
    assert ctrl.done(info, x, AXIS, sigma_d=0.001)
    assert vec3.dot(vec3.sub(x, AXIS.D), AXIS.u2) >= 0.002


def test_the_corrections_act_only_beyond_the_axis_uncertainty():
    """k_c = 1: an offset within one σ_T of the estimated axis is not corrected (γ alone);
    beyond it β and the pull act on the excess; with σ = 0 it is the loop without it."""
    ctrl = _ours(axis_gain=15.0, confidence_sigma=1.0)
    x = vec3.add(AXIS.point_at(0.1), (0.0, 0.02, 0.0))                  # 2 cm off the axis
    exact, info = _ours(axis_gain=15.0).velocity(x, AXIS)
    along = vec3.scale(info.closest.tangent, info.gamma)
    within, _ = ctrl.velocity(x, AXIS, uncertainty=(np.full(4, 0.025), np.zeros(4)))
    np.testing.assert_allclose(within, along, atol=1e-12)
    beyond, _ = ctrl.velocity(x, AXIS, uncertainty=(np.full(4, 0.01), np.zeros(4)))
    pull_exact = vec3.norm(vec3.sub(exact, along))
    pull = vec3.norm(vec3.sub(beyond, along))
    d_c = 0.01                                                          # 2 cm less 1 σ
    assert pull == pytest.approx(222.222 * d_c ** 2 + 15.0 * d_c, rel=1e-3)
    assert pull < pull_exact
    known, _ = ctrl.velocity(x, AXIS, uncertainty=(np.zeros(4), np.zeros(4)))
    np.testing.assert_allclose(known, exact, atol=1e-12)


def test_the_fed_forward_arm_velocity_is_shrunk_by_its_spread():
    v = np.full((4, 3), [0.0, 0.0, 0.3])
    x = AXIS.point_at(0.1)
    ctrl = _ours(feed_forward=True, confidence_sigma=1.0)
    u0, info = _ours(feed_forward=False).velocity(x, AXIS, v)
    spread = 0.1 / np.sqrt(3.0)                                         # √3 σ_V = 0.1 m/s
    u, _ = ctrl.velocity(x, AXIS, v, uncertainty=(np.zeros(4), np.full(4, spread)))
    np.testing.assert_allclose(np.subtract(u, u0), [0.0, 0.0, 0.2], atol=1e-12)
    unknown, _ = ctrl.velocity(x, AXIS, v, uncertainty=(np.zeros(4), np.full(4, 1.0)))
    np.testing.assert_allclose(unknown, u0, atol=1e-12)                 # spread above the speed: none
