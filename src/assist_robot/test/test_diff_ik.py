import math

import numpy as np
import pytest

from assist_robot.diff_ik import DiffIK, IKSettings, pose_error
from assist_robot.kinematics import RobotModel
from assist_robot.urdf import MODELS


@pytest.mark.parametrize('name', MODELS)
def test_round_trip_random_reachable_poses(name):
    rng = np.random.default_rng(7)
    robot = RobotModel.build(name, tcp_xyz=(0.0, 0.0, 0.1))
    ik = DiffIK(robot)
    done = 0
    while done < 25:
        q = rng.uniform(-2.5, 2.5, 6)
        if np.linalg.svd(robot.jacobian(q), compute_uv=False)[-1] < 0.05:
            continue                                   # near a singularity: not a fair target
        p, r = robot.tcp_pose(q)
        qs, ok, _ = ik.solve(q + rng.normal(0.0, 0.15, 6), p, r)
        assert ok
        ps, rs = robot.tcp_pose(qs)
        ep, er = pose_error(p, r, ps, rs)
        assert np.linalg.norm(ep) < 1e-4 and np.linalg.norm(er) < math.radians(0.1)
        assert np.all(qs >= robot.limits.lower) and np.all(qs <= robot.limits.upper)
        done += 1


def test_step_respects_joint_speed_and_limits():
    robot = RobotModel.build('ur10', tcp_xyz=(0.0, 0.0, 0.1))
    ik = DiffIK(robot, IKSettings(gain=1000.0, max_lin_speed=100.0))
    q = np.array([0.2, -1.2, 1.3, -1.5, -1.5, 0.0])
    p, r = robot.tcp_pose(q)
    st = ik.step(q, p + [0.5, 0.3, -0.2], r, dt=0.002)
    assert st.limited
    assert np.all(np.abs(st.qd) <= np.array(robot.limits.velocity) + 1e-9)
    # Elbow at its limit: a step asking to go beyond keeps it inside.
    q_lim = q.copy()
    q_lim[2] = robot.limits.upper[2] - 1e-4
    p2, _ = robot.tcp_pose(q_lim)
    for _ in range(50):
        st = ik.step(q_lim, p2 + [0.0, 0.0, -1.0], None, dt=0.01)
        q_lim = st.q
        assert q_lim[2] <= robot.limits.upper[2]


def test_damping_grows_at_a_singularity_and_stays_finite():
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    ik = DiffIK(robot)
    q_far = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
    q_sing = np.array([0.0, -1.2, 0.0, -1.0, -1.5, 0.0])      # elbow stretched
    p, r = robot.tcp_pose(q_sing)
    far = ik.step(q_far, robot.tcp_pose(q_far)[0] + [0.01, 0, 0], robot.tcp_pose(q_far)[1], 0.002)
    near = ik.step(q_sing, p + [0.05, 0.0, 0.0], r, 0.002)
    assert far.damping == 0.0
    assert near.damping > 0.03 and near.sigma_min < 1e-6
    assert np.all(np.isfinite(near.qd)) and np.all(np.abs(near.qd) <= np.array(robot.limits.velocity) + 1e-9)


def test_feed_forward_twist_tracks_a_moving_point_with_small_lag():
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    ik = DiffIK(robot, IKSettings(position_only=True))
    q = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
    p0 = robot.tcp_position(q)
    v = np.array([0.1, 0.0, 0.05])
    dt = 0.002
    errs = {}
    for use_ff in (False, True):
        qq = q.copy()
        for k in range(500):
            st = ik.step(qq, p0 + v * k * dt, None, dt, v_ff=v if use_ff else None)
            qq = st.q
        errs[use_ff] = st.pos_error
    assert errs[True] < 0.2 * errs[False]


def test_the_lapack_calls_are_numpys_svd_and_solve():
    """The step's singular values and SPD solve (LAPACK direct) against numpy's reference."""
    from assist_robot.diff_ik import _singular_values, _solve_spd
    rng = np.random.default_rng(5)
    for rows in (3, 6):
        for _ in range(50):
            j = rng.normal(size=(rows, 6))
            np.testing.assert_allclose(_singular_values(j), np.linalg.svd(j, compute_uv=False), rtol=1e-10)
            a = j @ j.T + 1e-6 * np.eye(rows)
            b = rng.normal(size=rows)
            np.testing.assert_allclose(_solve_spd(a, b), np.linalg.solve(a, b), rtol=1e-8, atol=1e-10)
    a = np.array([[1.0, 2.0], [2.0, 1.0]])            # indefinite: the LU fallback
    np.testing.assert_allclose(_solve_spd(a, np.array([1.0, 0.0])), np.linalg.solve(a, [1.0, 0.0]))
