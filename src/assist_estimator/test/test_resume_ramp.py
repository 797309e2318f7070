"""ResumeRamp: bounded steps back to a moving target, then plain imitation."""
import numpy as np
import pytest

from assist_estimator.resume_ramp import ResumeRamp


def test_inactive_ramp_passes_the_target_through():
    r = ResumeRamp(0.3, 0.01)
    p, v = r.step([0, 0, 0], [1, 2, 3], [0.1, 0, 0])
    assert np.allclose(p, [1, 2, 3]) and np.allclose(v, [0.1, 0, 0])


def test_ramp_steps_at_most_vmax_dt_and_catches_a_slower_target():
    r = ResumeRamp(0.3, 0.01)
    x = np.zeros(3)
    r.engage()
    steps, caught = [], None
    for k in range(200):
        target = np.array([0.1 + 0.1 * 0.01 * k, 0, 0])     # 10 cm ahead, moving at 0.1 m/s
        p, v = r.step(x, target, [0.1, 0, 0])
        steps.append(np.linalg.norm(p - x))
        if r.active:
            assert np.allclose(v, [0.3, 0, 0])
        elif caught is None:
            caught = k
            assert np.allclose(p, target) and np.allclose(v, [0.1, 0, 0])
        x = p
    assert max(steps) <= 0.3 * 0.01 + 1e-12
    # the gap of 0.1 m closes at (0.3 - 0.1) m/s: after ~0.5 s = 50 ticks
    assert caught == pytest.approx(50, abs=2)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError):
        ResumeRamp(0.0, 0.01)
    with pytest.raises(ValueError):
        ResumeRamp(0.3, -1.0)
