"""`assist sim glass`: the three scenarios, against the glass task's figures (tracking error,
rise time set by the speed limit, as the thesis's §2.2.5)."""
import pytest

from assist_common.params.registry import load_scenario
from assist_common.results import finalize
from assist_mpc.glass_sim import simulate


def test_slow_tracks_within_about_1_5_cm():
    m = simulate(load_scenario('glass', 'slow').params).metrics
    assert m['ei_max_m'] < 0.015 and m['success']


def test_step_rise_time_is_set_by_the_speed_limit():
    m = simulate(load_scenario('glass', 'step').params).metrics
    # 5 -> 95 % of 1 m at 0.5 m/s takes 1.8 s; thesis 1.87 s
    assert 1.75 < m['rise_time_s'] < 2.1
    out = finalize('glass', 'step', 0.01, m)
    assert out['rise_time_s'] == pytest.approx(m['rise_time_s'])


def test_deterministic_and_trace_complete():
    p = load_scenario('glass', 'fast', {'time_limit_s': 3.0}).params
    a, b = simulate(p), simulate(p)
    for k in ('t', 'x', 'xdot', 'theta', 'F', 'reference'):
        assert len(a.trace[k]) == len(a.trace['t'])
        assert (a.trace[k] == b.trace[k]).all()
    assert a.metrics['rise_time_s'] is None


def test_hold_reference_lags_a_10_hz_measurement_more_than_predicted():
    hold = simulate(load_scenario('glass', 'slow', {'mpc.reference_mode': 'hold'}).params).metrics
    pred = simulate(load_scenario('glass', 'slow', {'mpc.reference_mode': 'predicted'}).params).metrics
    assert pred['ei_max_m'] < hold['ei_max_m']
