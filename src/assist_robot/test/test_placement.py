"""Every target of every scenario is reachable with margin from the task's placement."""
import numpy as np
import pytest

from assist_common.params.registry import SCENARIOS, load_scenario
from assist_robot import scene_sim, task_geometry
from assist_robot.kinematics import RobotModel
from assist_robot.placement import initial_configuration

CASES = [(t, n) for t, ns in SCENARIOS.items() for n in ns]


@pytest.mark.parametrize('task,name', CASES)
def test_reachable_with_margin(task, name):
    p = load_scenario(task, name).params
    r = scene_sim.reachability(task, p)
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


@pytest.mark.parametrize('name', SCENARIOS['dressing'])
def test_dressing_start_pose_is_the_arm_tip_of_the_scripted_arm(name):
    """task_geometry (no human_sim) gives the pose the scripted arm starts at."""
    from human_sim.dressing_arm import DressingArm
    p = load_scenario('dressing', name).params
    curve = DressingArm.from_params(p).curve(0.0)
    pos, rot = task_geometry.start_pose('dressing', p)
    np.testing.assert_allclose(pos, curve.A + np.array(p.ring.start_offset), atol=1e-12)
    np.testing.assert_allclose(rot, task_geometry.rotation_x_to(curve.tangent_at(0.0)), atol=1e-12)


@pytest.mark.parametrize('task', list(SCENARIOS))
def test_person_parts_are_the_scripted_person_s_capsules(task):
    """The parts ik_node watches (sizes from the parameters) match the scripted person at t = 0
    built from them, and a measured torso centre gives the scripted torso axis."""
    p = load_scenario(task, SCENARIOS[task][0]).params
    parts = task_geometry.person_parts(task, p)
    person = scene_sim.person_at_start(task, p)
    names = {n.split('/')[0] for n in person.names}
    assert names == {q.name for q in parts}
    for q in parts:
        for i, n in enumerate(person.names):
            if n.split('/')[0] == q.name:
                assert person.radius[i] == q.radius and bool(person.tool[i]) == q.tool
    if task == 'feeding':
        t = p.human.torso
        a, b = parts[1].capsule(np.array(t.base_center) + [0.0, 0.0, 0.5 * t.length], np.eye(3))
        np.testing.assert_allclose(a, t.base_center)
        np.testing.assert_allclose(b, np.array(t.base_center) + [0.0, 0.0, t.length])


@pytest.mark.parametrize('name', SCENARIOS['feeding'])
def test_feeding_planners_tool_body_is_the_arms(name):
    """planner.tool_body_points_m / radii_m (what the feeding planner keeps off the hands)
    are the arm's own: tcp -> tool0 -> wrist-3 joint at the planner's identity orientation,
    the holder's and the flange link's radii."""
    from assist_robot.urdf import LINK_RADIUS
    p = load_scenario(name=name, task='feeding').params
    robot = RobotModel.for_task('feeding', p)
    q, ok = initial_configuration('feeding', p, robot)
    pts = robot.capsule_points(q)
    arm = [np.zeros(3), pts[7] - pts[8], pts[6] - pts[8]]
    np.testing.assert_allclose(np.asarray(p.planner.tool_body_points_m), arm, atol=1e-3)
    assert p.planner.tool_body_radii_m == [p.robot.tool_radius_m, LINK_RADIUS[p.robot.model]]
