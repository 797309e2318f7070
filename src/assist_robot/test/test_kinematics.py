"""Pinocchio models (from example-robot-data or generated from DH) against UR's DH FK."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from assist_robot.dh import DH_TABLES, dh_fk
from assist_robot.kinematics import RobotModel, manipulability, rotation_matrix
from assist_robot.urdf import MODELS


@pytest.mark.parametrize('name', MODELS)
def test_tool0_matches_dh_forward_kinematics(name):
    rng = np.random.default_rng(1)
    robot = RobotModel.build(name, base_xyz=(0.3, -0.2, 0.1), base_rpy=(0.1, -0.2, 0.7))
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        p, r = robot.frame_pose(q, 'tool0')
        pb, rb = robot.frame_pose(q, 'base')           # the DH base frame
        t = dh_fk(DH_TABLES[name], q)
        np.testing.assert_allclose(rb.T @ (p - pb), t[:3, 3], atol=1e-9)
        np.testing.assert_allclose(rb.T @ r, t[:3, :3], atol=1e-9)


def test_tcp_is_offset_in_tool0_and_jacobian_matches_finite_difference():
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1), tcp_rpy=(np.pi, 0.0, 0.0))
    q = np.array([0.3, -1.2, 1.4, -1.0, -1.5, 0.2])
    p0, r0 = robot.frame_pose(q, 'tool0')
    p, r = robot.tcp_pose(q)
    np.testing.assert_allclose(p, p0 + r0 @ [0, 0, 0.1], atol=1e-12)
    np.testing.assert_allclose(r[:, 2], -r0[:, 2], atol=1e-12)
    jac = robot.jacobian(q)
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        np.testing.assert_allclose((robot.tcp_position(q + dq) - p) / h, jac[:3, i], atol=1e-5)
    assert manipulability(jac) > 0
    # Stretched elbow: a singularity, manipulability ~ 0.
    assert manipulability(robot.jacobian([0.3, -1.2, 0.0, -1.0, -1.5, 0.2])) < 1e-6


def test_base_placement_moves_the_tcp_rigidly():
    q = np.array([0.1, -1.0, 1.2, -0.5, 1.0, 0.3])
    a = RobotModel.build('ur10').tcp_position(q)
    b = RobotModel.build('ur10', base_xyz=(1.0, 2.0, 3.0)).tcp_position(q)
    np.testing.assert_allclose(b - a, [1.0, 2.0, 3.0], atol=1e-12)


def test_rotation_matrix_matches_scipy_and_normalises():
    """ik_node's quaternion -> matrix (Pinocchio) equals scipy's, for a slightly non-unit
    quaternion too (check_pose lets |q| be 1 +- 1e-3 through)."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = rng.normal(size=4)
        q *= (1.0 + rng.uniform(-1e-3, 1e-3)) / np.linalg.norm(q)
        r = rotation_matrix(q)
        assert np.allclose(r, Rotation.from_quat(q).as_matrix(), atol=1e-12)
        assert np.allclose(r @ r.T, np.eye(3), atol=1e-12)
