"""transport_metrics on synthetic arrays: known errors, lag, jerk, resampling."""
import numpy as np
import pytest

from assist_estimator.transport_metrics import transport_metrics

O = np.array([0.0, 0.25, 0.0])


def hand_path(t):
    """Up 0.3 m at 0.1 m/s, then stays."""
    z = 0.1 * np.clip(t, 0, 3.0)
    return np.column_stack([np.zeros_like(t), np.zeros_like(t), z])


def test_perfect_imitation_scores_zero_and_succeeds():
    t = np.arange(0, 5.0001, 0.1)
    m = transport_metrics(t, hand_path(t) + O, hand_path(t), O, (1.0, 2.0), path_end_s=3.0)
    assert m['rms_error_m'] < 1e-12 and m['max_error_m'] < 1e-12 and m['max_error_dropout_m'] < 1e-12
    assert m['success'] and m['completion_time_s'] == pytest.approx(3.0)
    assert m['lag_s'] == pytest.approx(0.0)


def test_a_pure_delay_is_measured_as_lag_and_error():
    t = np.arange(0, 5.0001, 0.1)
    tau = 0.5
    m = transport_metrics(t, hand_path(t - tau) + O, hand_path(t), O, None, path_end_s=3.0)
    assert m['lag_s'] == pytest.approx(tau, abs=0.006)
    assert m['max_error_m'] == pytest.approx(0.1 * tau, rel=1e-6)
    assert np.isnan(m['max_error_dropout_m'])
    # 5 cm behind at the path end; the trailing 0.5 s mean is within 2 cm at 3.5-3.6 s
    assert m['completion_time_s'] == pytest.approx(3.55, abs=0.06)


def test_dropout_error_is_taken_inside_the_window_only():
    t = np.arange(0, 5.0001, 0.1)
    ee = hand_path(t) + O
    ee[(t > 1.15) & (t < 1.25)] += [0.05, 0, 0]            # inside
    ee[(t > 4.15) & (t < 4.25)] += [0.0, 0.02, 0]          # outside
    m = transport_metrics(t, ee, hand_path(t), O, (1.0, 2.0))
    assert m['max_error_dropout_m'] == pytest.approx(0.05)
    assert m['max_error_outside_dropout_m'] == pytest.approx(0.02)
    assert m['max_error_m'] == pytest.approx(0.05)


def test_jerk_of_a_cubic_and_resampling_from_a_fast_recording():
    t_fast = np.arange(0, 3.0001, 0.002)                     # 500 Hz, like /joint_states
    ee = np.column_stack([(t_fast ** 3) / 6, 0 * t_fast, 0 * t_fast])   # jerk = 1 m/s³
    hand = ee - O
    m = transport_metrics(t_fast, ee, hand, O, None, grid_dt=0.1)
    assert m['jerk_rms'] == pytest.approx(1.0, rel=1e-6)
    assert m['rms_error_m'] < 1e-12


def test_too_large_an_error_fails_even_when_placed():
    t = np.arange(0, 5.0001, 0.1)
    ee = hand_path(t) + O
    ee[10] += [0.2, 0, 0]
    m = transport_metrics(t, ee, hand_path(t), O, None, tolerance_max_m=0.1)
    assert m['completion_time_s'] is not None and not m['success']


@pytest.mark.parametrize('bad', ['nan', 'short', 'order', 'length'])
def test_bad_arrays_raise(bad):
    t = np.arange(0, 1.0001, 0.1)
    ee = hand_path(t) + O
    h = hand_path(t)
    if bad == 'nan':
        ee[3, 0] = np.nan
    elif bad == 'short':
        t, ee, h = t[:3], ee[:3], h[:3]
    elif bad == 'order':
        t = t[::-1].copy()
    else:
        h = h[:-1]
    with pytest.raises(ValueError):
        transport_metrics(t, ee, h, O)


def test_compute_from_params_matches_the_sim():
    from assist_common.params.registry import load_scenario
    from assist_estimator.transport_metrics import compute
    from assist_estimator.transport_sim import simulate
    p = load_scenario('transport', 'tremor_q0.1_r10').params
    r = simulate(p)
    tr = r.trace
    # a 'recording' at 500 Hz with samples before task time 0, as the graph gives it
    tf = np.arange(-0.5, tr['t'][-1] + 1e-9, 0.002)
    ee = np.column_stack([np.interp(tf, tr['t'], tr['ee'][:, i]) for i in range(3)])
    hand = np.column_stack([np.interp(tf, tr['t'], tr['hand_true'][:, i]) for i in range(3)])
    m = compute(tf, ee, hand, p)
    for k in ('rms_error_m', 'max_error_m', 'max_error_dropout_m', 'jerk_rms'):
        assert m[k] == pytest.approx(r.metrics[k], rel=1e-6)
    assert m['success'] == r.metrics['success']
