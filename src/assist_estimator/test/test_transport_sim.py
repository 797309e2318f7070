"""assist sim transport: all contract scenarios, and the thesis's qualitative findings."""
import numpy as np
import pytest

from assist_common.params.registry import SCENARIOS, load_scenario
from assist_common.results import finalize
from assist_estimator.transport_sim import simulate


def run(name, **overrides):
    scen = load_scenario('transport', name, overrides)
    return simulate(scen.params)


@pytest.mark.parametrize('name', SCENARIOS['transport'])
def test_every_scenario_runs_with_contract_keys(name):
    r = run(name)
    out = finalize('transport', name, 0.1, r.metrics)
    for k in ('rms_error_m', 'max_error_m', 'max_error_dropout_m', 'jerk_rms', 'success', 'completion_time_s', 'lag_s'):
        assert k in out
    n = len(r.trace['t'])
    assert r.trace['ee'].shape == (n, 3) and r.trace['hand_true'].shape == (n, 3)


def test_direct_imitation_lags_one_step_and_ideal_kalman_is_exact_through_the_dropout():
    d = run('direct_ideal').metrics
    assert d['lag_s'] == pytest.approx(0.1, abs=0.006)
    assert d['max_error_m'] == pytest.approx(0.1 * 0.1, rel=1e-3)     # speed * one step
    k = run('kf_ideal_dropout').metrics
    assert k['max_error_m'] < 1e-6 and k['max_error_dropout_m'] < 1e-6 and k['success']


@pytest.mark.parametrize('seed', [0, 7])
def test_good_tunings_are_smoother_than_direct_at_centimetre_error(seed):
    direct = run('direct_tremor', seed=seed).metrics
    for name in ('tremor_q0.01_r1', 'tremor_q0.1_r10', 'tremor_q1_r100'):
        m = run(name, seed=seed).metrics
        assert m['jerk_rms'] < 0.2 * direct['jerk_rms']
        assert m['rms_error_m'] < 0.03
        assert m['max_error_dropout_m'] < direct['max_error_dropout_m']


@pytest.mark.parametrize('seed', [0, 7])
def test_bad_tuning_drifts_in_the_dropout(seed):
    bad = run('tremor_q0.01_r100', seed=seed).metrics
    good = run('tremor_q0.1_r10', seed=seed).metrics
    assert bad['max_error_dropout_m'] > 3 * good['max_error_dropout_m']
    assert bad['lag_s'] > 2 * good['lag_s']


def test_position_only_measurement_also_works():
    m = run('tremor_q0.1_r10', **{'kf.measure': 'position', 'kf.r': 0.1}).metrics
    assert m['rms_error_m'] < 0.05 and np.isfinite(m['jerk_rms'])


def test_deterministic():
    a, b = run('tremor_q0.1_r10'), run('tremor_q0.1_r10')
    assert np.array_equal(a.trace['ee'], b.trace['ee'])
