import numpy as np
import pytest

from assist_robot.joint_motion import CommandError, JointTracker, check_command


def test_tracks_within_speed_and_acceleration_and_settles():
    vmax, amax = np.full(6, 3.0), np.full(6, 15.0)
    tr = JointTracker(np.zeros(6), vmax, amax)
    tr.command([1.0, -0.5, 0.2, 0.0, 0.0, 2.0])
    dt, v_prev = 0.002, np.zeros(6)
    for _ in range(2000):
        tr.step(dt)
        assert np.all(np.abs(tr.v) <= vmax + 1e-9)
        assert np.all(np.abs(tr.v - v_prev) <= amax * dt + 1e-9)
        v_prev = tr.v.copy()
    np.testing.assert_allclose(tr.q, [1.0, -0.5, 0.2, 0.0, 0.0, 2.0], atol=1e-6)


@pytest.mark.parametrize('bad', [[0.0] * 5, [0.0] * 7, [0.0, 0.0, float('nan'), 0.0, 0.0, 0.0],
                                 [float('inf')] + [0.0] * 5])
def test_refuses_wrong_length_and_nan(bad):
    tr = JointTracker(np.zeros(6), np.ones(6), np.ones(6))
    with pytest.raises(CommandError):
        tr.command(bad)
    np.testing.assert_array_equal(tr.target, np.zeros(6))


def test_refuses_out_of_limits():
    tr = JointTracker(np.zeros(6), np.ones(6), np.ones(6), -np.ones(6), np.ones(6))
    with pytest.raises(CommandError, match='limits'):
        tr.command([2.0, 0, 0, 0, 0, 0])
    assert check_command([1, 2, 3, 4, 5, 6]).shape == (6,)
