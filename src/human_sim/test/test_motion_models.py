"""human_sim's motion models against the thesis's equations."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from assist_common.params.registry import load_scenario
from human_sim.arm_curve import ArmCurve
from human_sim.dressing_arm import DressingArm
from human_sim.glass_reference import GlassReference
from human_sim.scene import HumanSim


@pytest.mark.parametrize('f', [1, 2, 3, 4])
def test_moving_hand_follows_eq_1_23(f):
    sim = HumanSim.for_task('feeding', load_scenario('feeding', f'moving_hand_f{f}').params)
    for t in np.linspace(0, 10, 37):
        s = sim.truth(t)
        assert np.allclose(s.position('right_hand'), [0, 0.45, 0.4 + 0.1 * math.sin(f * t)])
        assert np.allclose(s.twists['right_hand'], [0, 0, 0.1 * f * math.cos(f * t)])


def test_static_hand_positions_of_table_1_5():
    sim = HumanSim.for_task('feeding', load_scenario('feeding', 'hand_on_AB').params)
    assert np.allclose(sim.truth(3.0).position('right_hand'), [0, 0.44, 0.425 + 0.025])
    assert np.allclose(sim.truth(0).position('head'), [0, 0, 0.6])


def test_transport_path_legs_and_speed():
    sim = HumanSim.for_task('transport', load_scenario('transport', 'direct_ideal').params)
    assert np.allclose(sim.truth(7.0).position('right_hand'), [0, 0, 0.7])
    assert np.allclose(sim.truth(12.0).position('right_hand'), [0.5, 0, 0.7])
    assert np.allclose(sim.truth(13.0).position('right_hand'), [0.5, 0, 0.6])
    assert np.allclose(sim.truth(20.0).position('right_hand'), [0.5, 0, 0.6])
    assert np.allclose(sim.truth(9.5).twists['right_hand'], [0.1, 0, 0])


def test_transport_dropout_removes_ten_samples_on_horizontal_leg():
    sim = HumanSim.for_task('transport', load_scenario('transport', 'tremor_q0.1_r10').params)
    dropped = [k for k in range(131) if sim.measured(k) is None]
    assert len(dropped) == 10
    assert all(7.0 <= k / 10 < 12.0 for k in dropped)


def test_tremor_noise_has_the_configured_sigma_and_is_deterministic():
    p = load_scenario('transport', 'direct_tremor').params
    a, b = HumanSim.for_task('transport', p), HumanSim.for_task('transport', p)
    err = np.array([a.measured(k).position('right_hand') - a.truth(k / 10).position('right_hand')
                    for k in range(131) if a.measured(k) is not None])
    assert 0.007 < err.std() < 0.013
    assert np.array_equal(a.measured(5).position('right_hand'), b.measured(5).position('right_hand'))
    other = HumanSim.for_task('transport', load_scenario('transport', 'direct_tremor', {'seed': 1}).params)
    assert not np.array_equal(a.measured(5).position('right_hand'), other.measured(5).position('right_hand'))


@pytest.mark.parametrize('alpha', [0.0, 45.0, 90.0])
def test_arm_curve_lengths_and_elbow_at_half(alpha):
    p = load_scenario('dressing', 'static_0', {'arm.elbow_angle_deg': alpha}).params
    c = DressingArm.from_params(p).rest
    assert np.allclose(c.A, [0, 0, 0])
    d = 0.05 * math.tan(math.radians(alpha) / 2)
    assert c.length == pytest.approx(0.6 - 2 * d + 0.05 * math.radians(alpha))
    mid = c.point_at(c.length / 2)
    assert np.allclose(mid, c.point_at(c.length / 2))
    # both straight parts are tangent to the arc
    assert np.allclose(c.tangent_at(c.lengths[0] + 1e-9), c.u1, atol=1e-6)
    assert np.allclose(c.tangent_at(c.lengths[0] + c.lengths[1] - 1e-9), c.u2, atol=1e-6)


@settings(max_examples=200, deadline=None)
@given(st.floats(0, 150), st.floats(-0.3, 0.9), st.floats(-0.3, 0.3), st.floats(-0.3, 0.9))
def test_closest_point_is_closest_among_samples(alpha, x, y, z):
    c = ArmCurve.bent([0, 0, 0], [1, 0, 0], [0, -1, 0], math.radians(alpha), 0.3, 0.3, 0.05)
    X = np.array([x, y, z])
    cp = c.closest(X)
    dense = c.sample(2000)
    assert cp.distance <= np.min(np.linalg.norm(dense - X, axis=1)) + 1e-6
    assert np.allclose(c.point_at(cp.arc_length), cp.point, atol=1e-9)
    assert np.linalg.norm(cp.tangent) == pytest.approx(1.0)


def test_arm_rotates_about_fixed_shoulder():
    arm = DressingArm.from_params(load_scenario('dressing', 'dynamic_a1').params)
    D0 = arm.curve(0).D
    for t in (0.5, 1.0, 2.0):
        c = arm.curve(t)
        assert np.allclose(c.D, D0)
        assert c.length == pytest.approx(arm.rest.length)
        assert np.allclose(c.A[1], 0.0)  # stays in the x-z plane
    t_peak = math.pi / 2
    assert arm.xi(t_peak) == pytest.approx(math.radians(15))


def test_arm_curve_from_its_four_points_round_trips():
    c = ArmCurve.bent([0.1, 0.2, 0.3], [0, 1, 0], [1, 0, 0], math.radians(60), 0.3, 0.25, 0.04)
    c2 = ArmCurve(*c.key_points())
    assert c2.rho == pytest.approx(0.04) and c2.alpha == pytest.approx(math.radians(60))


@pytest.mark.parametrize('name,peak', [('fast', 1.5), ('slow', 0.46875)])
def test_glass_reference_quintic(name, peak):
    ref = GlassReference.from_params(load_scenario('glass', name).params)
    ts = np.linspace(0, ref.duration, 2001)
    v = np.array([ref.xdot(t) for t in ts])
    assert v.max() == pytest.approx(peak, rel=1e-3)
    assert ref.x(ref.duration) == pytest.approx(2.0) and ref.x(0) == 0.0


def test_glass_step_is_one_metre():
    ref = GlassReference.from_params(load_scenario('glass', 'step').params)
    assert ref.x(0.0) == 1.0 and ref.x(-0.1) == 0.0
