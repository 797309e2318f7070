"""dls_kernel (compiled, through DiffIK.step) against DiffIK.step_reference (numpy)."""
import numpy as np
import pytest

from assist_robot.diff_ik import DiffIK, IKSettings
from assist_robot.kinematics import RobotModel


def _pairs(ik: DiffIK, q, p, r, **kw):
    a, b = ik.step(q, p, r, **kw), ik.step_reference(q, p, r, **kw)
    # LU here, Cholesky there: round-off apart (1e-12 rad in a 2 ms step, more with dt = 0.5 s)
    np.testing.assert_allclose(a.q, b.q, atol=1e-7)
    np.testing.assert_allclose(a.qd, b.qd, atol=1e-6)
    for f in ('pos_error', 'rot_error', 'manipulability', 'sigma_min', 'damping'):
        assert getattr(a, f) == pytest.approx(getattr(b, f), rel=1e-7, abs=1e-9), f
    assert a.limited == b.limited
    return a


@pytest.mark.parametrize('model', ['ur5', 'ur10', 'ur5e'])
@pytest.mark.parametrize('position_only', [False, True])
def test_the_kernel_steps_as_the_reference(model, position_only):
    """Random configurations and targets near and far (speed limits active or not), with
    and without feed-forward, both IK modes."""
    robot = RobotModel.build(model, tcp_xyz=(0.0, 0.0, 0.1))
    ik = DiffIK(robot, IKSettings(position_only=position_only))
    rng = np.random.default_rng(11)
    limited = 0
    for _ in range(200):
        q = rng.uniform(-3.0, 3.0, 6)
        p, r = robot.tcp_pose(q)
        p = p + rng.normal(0.0, rng.choice([0.001, 0.05, 0.5]), 3)
        r = r @ np.linalg.qr(np.eye(3) + rng.normal(0.0, 0.1, (3, 3)))[0]
        r *= np.sign(np.linalg.det(r))
        ff = dict(v_ff=rng.normal(0, 0.1, 3), w_ff=rng.normal(0, 0.3, 3)) if rng.random() < 0.5 else {}
        limited += _pairs(ik, q, p, r, dt=0.002, **ff).limited
    assert limited >= 5            # the speed limit was exercised


def test_singular_configurations_and_joint_limits():
    """The wrist singularity (damping on) and a step that runs into the joint limits
    (joints frozen, solved again) give the reference's step."""
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    ik = DiffIK(robot)
    q = np.array([0.0, -1.2, 1.4, -1.0, 0.0, 0.0])          # wrist_2 = 0: singular
    p, r = robot.tcp_pose(q)
    step = _pairs(ik, q, p + [0.0, 0.05, 0.0], r)
    assert step.damping > 0.0
    q = np.array(ik.upper) - 1e-4
    q[1:] = [-1.2, 1.4, -1.0, -1.5, 0.0]
    p, r = robot.tcp_pose(q)
    step = _pairs(ik, q, p + [0.3, 0.3, 0.0], r, dt=0.5, limit_velocity=False)
    assert step.limited
    assert (step.q <= ik.upper).all() and (step.q >= ik.lower).all()


def test_solve_converges_as_before():
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    ik = DiffIK(robot)
    q0 = np.array([0.1, -1.0, 1.2, -1.5, -1.5, 0.2])
    p, r = robot.tcp_pose(q0 + 0.2)
    q, ok, last = ik.solve(q0, p, r)
    assert ok and last.pos_error < 1e-5
