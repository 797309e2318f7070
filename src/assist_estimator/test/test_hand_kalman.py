"""HandKalman: convergence, prediction across gaps, bad input, degenerate tunings."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from assist_estimator.hand_kalman import HandKalman

P0 = np.array([0.1, -0.2, 0.3])
V0 = np.array([0.1, 0.05, -0.02])


def cv_samples(n, dt, sigma, seed=0, jitter=0.0):
    """Constant-velocity path sampled at jittery times, white noise sigma on p and v."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(np.r_[0.0, dt + jitter * rng.uniform(-1, 1, n - 1)])
    p = P0 + np.outer(t, V0)
    return t, p, p + sigma * rng.standard_normal(p.shape), V0 + sigma * rng.standard_normal(p.shape)


def spd(P):
    return np.allclose(P, P.T) and np.linalg.eigvalsh(P).min() > 0


@pytest.mark.parametrize('measure', ['position_velocity', 'position'])
def test_recovers_constant_velocity_path_within_R_bound(measure):
    sigma, dt = 0.01, 1 / 30
    t, p, zp, zv = cv_samples(300, dt, sigma, jitter=0.3 * dt)
    kf = HandKalman(q=1e-8, r=sigma ** 2, p0=1.0, measure=measure, q_ref_dt_s=0.1)
    err = []
    for k in range(len(t)):
        assert kf.update(t[k], zp[k], zv[k]).accepted
        x, P = kf.state
        err.append(np.abs(x[:3] - p[k]))
        assert spd(P)
    err = np.array(err[100:])
    # the posterior variance of a position is at most R = sigma² (it fuses at least the
    # latest sample), so 4 sigma bounds every axis error with overwhelming probability
    assert err.max() < 4 * sigma
    # averaging many samples must beat a single sample clearly
    assert np.sqrt(np.mean(err ** 2)) < 0.5 * sigma
    x, _ = kf.state
    assert np.linalg.norm(x[3:] - V0) < 0.01


def test_prediction_across_a_10_sample_gap_stays_within_its_own_bound():
    sigma, dt = 0.01, 0.1
    t, p, zp, zv = cv_samples(60, dt, sigma, seed=3)
    kf = HandKalman(q=1e-6, r=sigma ** 2, measure='position_velocity')
    for k in range(50):
        kf.update(t[k], zp[k], zv[k])
    x_last, P_last = kf.state
    tq = t[49] + 10 * dt
    est = kf.predict_to(tq)
    truth = P0 + tq * V0
    # error = e_p + tau e_v: its std is sqrt(P_pp + 2 tau P_pv + tau² P_vv + Q tau), which is
    # what the predicted covariance holds; 4 of those bound it per axis
    bound = 4 * np.sqrt(np.diag(est.covariance)[:3])
    assert np.all(np.abs(est.position - truth) < bound)
    # and the bound itself is the derived one (not arbitrary): a few mm, growing with the gap
    tau = 10 * dt
    derived = np.sqrt(np.diag(P_last)[:3] + 2 * tau * np.diag(P_last[:3, 3:]) + tau ** 2 * np.diag(P_last)[3:]
                      + 1e-6 * tau / 0.1)
    assert np.allclose(np.sqrt(np.diag(est.covariance)[:3]), derived, rtol=1e-6)
    assert np.all(np.diag(est.covariance) > np.diag(P_last))
    assert est.status == 'predicting'
    # the query does not touch the state
    x2, P2 = kf.state
    assert np.array_equal(x_last, x2) and np.array_equal(P_last, P2)


def test_noise_free_prediction_is_exact():
    kf = HandKalman(q=0.0, r=0.0)
    for k in range(5):
        tk = 0.1 * k
        kf.update(tk, P0 + tk * V0, V0)
    est = kf.predict_to(1.4)
    assert np.allclose(est.position, P0 + 1.4 * V0, atol=1e-9)


def test_q_r_zero_does_not_crash_and_follows_measurements_exactly():
    kf = HandKalman(q=0.0, r=0.0, p0=0.0)
    for k in range(50):
        tk = 0.1 * k
        v = np.array([0, 0, 0.1]) if tk < 2 else np.array([0.1, 0, 0])   # a corner
        p = np.array([0, 0, 0.1 * min(tk, 2)]) + np.array([0.1 * max(tk - 2, 0), 0, 0])
        assert kf.update(tk, p, v).accepted
        x, P = kf.state
        assert np.allclose(x, np.r_[p, v], atol=1e-9)
        assert np.all(np.isfinite(P)) and spd(P)
    assert kf.counters.repaired > 0


@pytest.mark.parametrize('bad', [
    dict(t=0.5, p=[np.nan, 0, 0]), dict(t=0.5, p=[0, np.inf, 0]), dict(t=float('nan'), p=[0, 0, 0]),
    dict(t=0.25, p=[0, 0, 0]), dict(t=0.3, p=[0, 0, 0]), dict(t=5.0, p=[0, 0, 0], now=0.5),
    dict(t=0.5, p=[0, 0, 0], v=[np.nan, 0, 0]), dict(t=0.5, p=[0, 0])])
def test_bad_samples_leave_state_unchanged(bad):
    kf = HandKalman(q=0.01, r=0.01)
    for k in range(4):
        kf.update(0.1 * k, [0.01 * k, 0, 0], [0.1, 0, 0])
    x, P = kf.state
    t_state, n_acc = kf.t_state, kf.counters.accepted
    out = kf.update(bad['t'], bad['p'], bad.get('v', [0, 0, 0]), now=bad.get('now'))
    assert not out.accepted and out.reason in ('nonfinite', 'out_of_order', 'future')
    x2, P2 = kf.state
    assert np.array_equal(x, x2) and np.array_equal(P, P2)
    assert kf.t_state == t_state and kf.counters.accepted == n_acc
    assert kf.counters.rejected_total == 1


def test_outlier_is_gated_and_counted_and_a_real_jump_restarts_the_track():
    sigma = 0.005
    kf = HandKalman(q=1e-6, r=sigma ** 2, measure='position', gate_sigma=5.0, max_consecutive_rejections=3)
    for k in range(30):
        kf.update(0.1 * k, [0, 0, 0], None)
    x, _ = kf.state
    out = kf.update(3.0, [0.5, 0, 0])                  # a 0.5 m jump in 0.1 s
    assert not out.accepted and out.reason == 'gated' and out.mahalanobis > 5
    assert np.array_equal(kf.state[0], x)
    assert kf.update(3.1, [0.001, 0, 0]).accepted       # back on the path
    assert kf.counters.rejected['gated'] == 1
    # the hand really moved: three gated samples in a row restart the track there
    outs = [kf.update(3.2 + 0.1 * i, [0.5, 0, 0]) for i in range(3)]
    assert [o.accepted for o in outs] == [False, False, True] and outs[-1].reason == 'reinit'
    assert np.allclose(kf.state[0][:3], [0.5, 0, 0])


def test_status_tracking_predicting_lost_and_restart():
    kf = HandKalman(q=0.01, r=0.01, lost_after_s=1.0)
    assert kf.status(0.0) == 'init'
    with pytest.raises(RuntimeError):
        kf.predict_to(0.0)
    for k in range(10):
        kf.update(0.1 * k, [0.01 * k, 0, 0], [0.1, 0, 0])
    assert kf.status(0.92) == 'tracking'
    assert kf.status(1.2) == 'predicting'
    assert kf.predict_to(2.0).status == 'lost'
    P_lost = kf.predict_to(2.0).covariance
    assert np.trace(P_lost) > np.trace(kf.predict_to(0.9).covariance)
    out = kf.update(2.5, [1.0, 1.0, 1.0], [0, 0, 0])
    assert out.accepted and out.reason == 'reinit'
    assert np.allclose(kf.state[0], [1, 1, 1, 0, 0, 0]) and kf.status(2.5) == 'tracking'


def test_non_finite_covariance_resets_with_warning(caplog):
    kf = HandKalman(q=0.01, r=0.01, p0=2.0)
    kf.update(0.0, [0, 0, 0], [0, 0, 0])
    kf.kf.P[0, 0] = np.nan                              # corrupted from outside
    kf.update(0.1, [0, 0, 0], [0, 0, 0])
    assert kf.counters.resets == 1
    assert np.all(np.isfinite(kf.state[1])) and spd(kf.state[1])
    assert 'reset' in caplog.text


@pytest.mark.parametrize('kw', [dict(q=-1.0, r=0.0), dict(q=0.0, r=float('nan')), dict(q=0, r=0, measure='imu'),
                                dict(q=0, r=0, lost_after_s=0.0), dict(q=0, r=0, max_consecutive_rejections=0)])
def test_bad_parameters_raise(kw):
    with pytest.raises(ValueError):
        HandKalman(**kw)


special = st.sampled_from([float('nan'), float('inf'), -float('inf')])
sample = st.tuples(st.floats(-1.0, 3.0) | special,
                   st.lists(st.floats(-2.0, 2.0) | special, min_size=3, max_size=3))


@settings(max_examples=60, deadline=None)
@given(st.lists(sample, min_size=1, max_size=25), st.sampled_from([0.0, 1e-4, 1.0]),
       st.sampled_from([0.0, 1e-4, 100.0]), st.sampled_from(['position', 'position_velocity']))
def test_any_input_sequence_keeps_state_finite_and_P_spd(samples, q, r, measure):
    kf = HandKalman(q=q, r=r, measure=measure)
    for t, p in samples:
        kf.update(t, p, p)
        if kf.initialised:
            x, P = kf.state
            assert np.all(np.isfinite(x)) and spd(P)
            est = kf.predict_to(kf.t_state + 0.05)
            assert np.all(np.isfinite(est.position)) and math.isfinite(est.age_s)
