"""Dressing controller (eq. 1.33): tangent attraction, pull towards the axis, stop at s = 1."""
import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_planner import vec3
from assist_planner.arm_axis import ArmAxis
from assist_planner.dressing_controller import DressingConfig, DressingController
from human_sim.scene import HumanSim

P = load_scenario('dressing', 'static_45').params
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
