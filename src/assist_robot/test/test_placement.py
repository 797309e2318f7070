"""Every target of every scenario is reachable with margin from the task's placement."""
import numpy as np
import pytest

from assist_common.params.registry import SCENARIOS, load_scenario
from assist_robot import task_geometry
from assist_robot.kinematics import RobotModel
from assist_robot.placement import check, initial_configuration

CASES = [(t, n) for t, ns in SCENARIOS.items() for n in ns]


@pytest.mark.parametrize('task,name', CASES)
def test_reachable_with_margin(task, name):
    p = load_scenario(task, name).params
    r = check(task, p)
    assert r.all_converged and r.max_pos_error_m < 1e-4 and r.max_rot_error_rad < np.radians(0.1)
    assert r.ok(min_sigma=0.05, min_limit_margin=0.1), r


@pytest.mark.parametrize('task', list(SCENARIOS))
def test_start_configuration_puts_tcp_at_the_start_pose(task):
    p = load_scenario(task, SCENARIOS[task][0]).params
    robot = RobotModel.for_task(task, p)
    q, ok = initial_configuration(task, p, robot)
    assert ok
    pos, rot = task_geometry.start_pose(task, p)
    pp, rr = robot.tcp_pose(q)
    assert np.linalg.norm(pp - pos) < 1e-5
    if p.robot.ik_mode == 'pose':
        np.testing.assert_allclose(rr, rot, atol=1e-4)


def test_ring_frame_x_is_the_tangent():
    r = task_geometry.rotation_x_to([0.0, 0.0, 1.0])
    np.testing.assert_allclose(r[:, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(task_geometry.rotation_x_to([1, 0, 0]), np.eye(3))
