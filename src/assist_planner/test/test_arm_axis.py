"""ArmAxis (plain floats) against human_sim's ArmCurve, and its own geometry."""

import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_planner.arm_axis import ArmAxis
from human_sim.scene import HumanSim


@pytest.mark.parametrize('name,t', [('static_0', 0.0), ('static_90', 0.0), ('dynamic_a1', 1.3)])
def test_matches_human_sim_curve(name, t):
    p = load_scenario('dressing', name).params
    arm = HumanSim.for_task('dressing', p).motion
    curve = arm.curve(t)
    axis = ArmAxis.from_points(curve.key_points())
    assert axis.length == pytest.approx(curve.length)
    rng = np.random.default_rng(1)
    for _ in range(200):
        x = rng.uniform([-0.1, -0.1, -0.1], [0.45, 0.1, 0.45])
        a, b = axis.closest(tuple(x)), curve.closest(x)
        assert a.distance == pytest.approx(b.distance, abs=1e-12)
        assert a.arc_length == pytest.approx(b.arc_length, abs=1e-9)
        assert np.allclose(a.tangent, b.tangent, atol=1e-9)
    for s in np.linspace(0, curve.length, 17):
        assert np.allclose(axis.point_at(s), curve.point_at(s), atol=1e-12)


def test_elbow_at_half_length_and_tangent_continuous():
    p = load_scenario('dressing', 'static_90').params
    axis = ArmAxis.from_points(HumanSim.for_task('dressing', p).truth(0).paths['arm_axis'])
    assert axis.l1 == pytest.approx(axis.l3)
    mid = axis.point_at(axis.length / 2)
    assert mid[0] == pytest.approx(mid[2] * -1 + 0.3 + 0.0, abs=0.1)     # on the elbow's bisector region
    prev = None
    for s in np.linspace(0.0, axis.length, 400):
        tan = axis.closest(axis.point_at(s)).tangent
        if prev is not None:
            assert np.dot(tan, prev) > 0.99
        prev = tan
    assert np.allclose(axis.closest(axis.D).tangent, [0, 0, 1], atol=1e-9)
