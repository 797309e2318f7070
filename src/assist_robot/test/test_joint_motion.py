import math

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


# -- output guard of ik_node ------------------------------------------------------------
def _limiter(period=0.002):
    from assist_robot.joint_motion import CommandLimiter
    return CommandLimiter(-np.ones(6), np.ones(6), np.full(6, 2.0), period)


def test_limiter_shortens_a_long_step_keeping_its_direction():
    lim = _limiter()
    q0 = np.zeros(6)
    q, limited = lim(q0, [0.1, -0.05, 0.0, 0.0, 0.0, 0.02])
    assert limited and lim.limited == 1
    assert np.max(np.abs(q - q0)) == pytest.approx(2.0 * 0.002)
    np.testing.assert_allclose(q / np.linalg.norm(q), np.array([0.1, -0.05, 0, 0, 0, 0.02]) /
                               np.linalg.norm([0.1, -0.05, 0, 0, 0, 0.02]))
    q, limited = lim(q0, [0.001, 0.0, 0.0, 0.0, 0.0, -0.002])   # within the speed limit: unchanged
    assert not limited
    np.testing.assert_array_equal(q, [0.001, 0.0, 0.0, 0.0, 0.0, -0.002])


def test_limiter_keeps_commands_inside_the_joint_limits():
    lim = _limiter(period=1.0)
    q, limited = lim(np.full(6, 0.9), np.full(6, 1.5))
    assert limited and np.all(q <= 1.0) and np.all(q >= -1.0)


@pytest.mark.parametrize('q_next', [[0.0] * 5, [math.nan] + [0.0] * 5, [0.0] * 5 + [math.inf]])
def test_limiter_refuses_non_finite_or_wrong_size(q_next):
    with pytest.raises(CommandError):
        _limiter()(np.zeros(6), q_next)


def test_limiter_refuses_a_previous_command_outside_the_limits():
    with pytest.raises(CommandError, match='limits'):
        _limiter()(np.full(6, 1.5), np.full(6, 1.5))


# -- ur_mock: steps beyond the speed limit -------------------------------------------------
def _mock(period=0.002, tol=0.5):
    return JointTracker(np.zeros(6), np.full(6, 2.0), np.full(6, 15.0), -np.full(6, 3.0), np.full(6, 3.0),
                        period_s=period, speed_tolerance=tol, max_gap_s=0.2)


def test_mock_refuses_a_step_beyond_its_speed_limit():
    tr = _mock()
    allowed = 1.5 * 2.0 * 0.002                      # (1 + tol) v_max period, from the current position
    tr.command([0.9 * allowed] + [0.0] * 5, 10.0)
    with pytest.raises(CommandError, match='speed limit'):
        tr.command([0.9 * allowed + 1.1 * allowed] + [0.0] * 5, 10.0005)   # bunched: one period allowed
    np.testing.assert_allclose(tr.target, [0.9 * allowed] + [0.0] * 5)    # the previous one stays
    tr.command([0.9 * allowed + 1.1 * allowed] + [0.0] * 5, 10.002 + 0.0015)  # later: the allowance grew
    with pytest.raises(CommandError, match='joint 3'):
        tr.command([0.0] * 3 + [2.0] + [0.0] * 2, 20.0)                  # pause: capped at max_gap_s
    tr.command([tr.target[0] + 0.5] + [0.0] * 5, 20.0)                    # 0.5 <= 1.5 * 2 * 0.2


def test_mock_first_command_is_compared_with_the_current_position():
    tr = _mock()
    with pytest.raises(CommandError, match='speed limit'):
        tr.command([0.1] + [0.0] * 5, 1.0)
    with pytest.raises(ValueError, match='receive time'):
        tr.command([0.0] * 6)
