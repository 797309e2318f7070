"""Glass metrics on hand-made arrays."""
import numpy as np
import pytest

from assist_mpc.metrics import glass_metrics


def test_step_metrics_on_a_ramp():
    t = np.linspace(0, 4, 401)
    x = np.clip(0.5 * t, 0, 1.0) + np.where(t > 2.5, 0.01 * np.exp(-(t - 2.5)), 0)
    th = 0.1 * np.sin(3 * t)
    m = glass_metrics(t, x, th, np.ones_like(t), x_final=1.0, theta_max=0.5, step=True)
    assert m['ei_max_m'] == pytest.approx(1.0)
    assert m['rise_time_s'] == pytest.approx(1.8, abs=1e-6)
    assert m['overshoot_m'] == pytest.approx(0.01, abs=1e-3)
    assert m['theta_max_rad'] == pytest.approx(0.1, abs=1e-3)
    assert m['max_speed_mps'] == pytest.approx(0.5, abs=0.02)
    assert not m['spilled'] and m['success']
    assert m['e_cum_m2'] == pytest.approx(np.sum((1 - x) ** 2))
    assert m['e_cum_int_m2s'] == pytest.approx(m['e_cum_m2'] * 0.01, rel=0.02)
    assert m['completion_time_s'] == pytest.approx(1.96, abs=0.02)


def test_spill_no_rise_time_for_smooth_and_bad_input():
    t = np.linspace(0, 1, 11)
    m = glass_metrics(t, t, np.full(11, 0.6), t, x_final=1.0, theta_max=0.5, step=False,
                      solve_times_s=[1e-4] * 11)
    assert m['spilled'] and not m['success'] and m['rise_time_s'] is None
    assert m['solve_time_p99_ms'] == pytest.approx(0.1)
    with pytest.raises(ValueError):
        glass_metrics(t, t, t, t[:-1], x_final=1, theta_max=0.5, step=False)
    with pytest.raises(ValueError):
        glass_metrics(t, np.full(11, np.nan), t, t, x_final=1, theta_max=0.5, step=False)
