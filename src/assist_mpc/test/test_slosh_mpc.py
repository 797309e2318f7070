"""The MPC on OSQP: QP structure, constraints on the nonlinear plant, fallback, planar."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.slosh_mpc import (MpcSettings, PlanarSloshMpc, SloshMpc, reference_horizon,
                                  stop_reference)

P = load_scenario('glass', 'step').params
MODEL = CartPendulum.from_params(P)


def cfg(**kw):
    return MpcSettings.from_params(P, MODEL, **kw)


def run_closed_loop(mpc, ref_fn, T, dt, sub=2):
    s = np.zeros(4)
    fine = [s]
    for k in range(int(round(T / dt))):
        t = k * dt
        out = mpc.step(s, reference_horizon('hold', ref_fn(t), 0.0, 0.0, dt, mpc.cfg.horizon))
        for _ in range(sub):
            s = MODEL.rk4(s, out.u, dt / sub)
            fine.append(s)
    return np.array(fine)


def test_prediction_follows_the_model_and_inputs_are_held_after_M():
    mpc = SloshMpc(MODEL, cfg(horizon=6, control_horizon=2))
    s0 = np.array([0.0, 0.1, 0.02, 0.0])
    out = mpc.step(s0, np.full(6, 0.3))
    assert out.solved
    u = out.inputs
    assert u.shape == (2,) and u[0] == pytest.approx(out.u, rel=1e-3, abs=1e-3)
    s = s0
    for i in range(6):
        s = mpc.Ad @ s + mpc.Bd[:, 0] * u[min(i, 1)]
        assert np.allclose(out.predicted[i], s, rtol=5e-3, atol=2e-3)


def test_input_and_rate_bounds_are_hard():
    mpc = SloshMpc(MODEL, cfg(u_max=0.5, du_max=0.1))
    us = [mpc.step(np.zeros(4), np.full(5, 1.0)).u for _ in range(10)]
    assert max(abs(u) for u in us) <= 0.5 + 1e-3
    assert max(abs(np.diff([0.0] + us))) <= 0.1 + 1e-3


@pytest.mark.parametrize('scenario', ['step', 'fast', 'slow'])
def test_limits_hold_on_the_nonlinear_plant(scenario):
    from assist_mpc.glass_sim import simulate
    r = simulate(load_scenario('glass', scenario).params)
    m = r.metrics
    assert not m['spilled']
    assert m['theta_max_rad'] < MODEL.theta_max
    assert m['max_speed_mps'] <= 0.5 * 1.05          # soft limit: small violations only
    assert m['success'] and m['fallbacks'] <= 0.01 * m['mpc_steps']


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(x_f=st.floats(-1.5, 1.5), T=st.floats(0.5, 6.0), a=st.floats(0.0, 0.1), f=st.floats(0.2, 2.0))
def test_random_smooth_references_never_spill(x_f, T, a, f):
    def ref(t):
        tau = min(t / T, 1.0)
        return x_f * (10 * tau**3 - 15 * tau**4 + 6 * tau**5) + a * math.sin(f * t) * (t < T)
    mpc = SloshMpc(MODEL, cfg())
    fine = run_closed_loop(mpc, ref, T + 2.0, P.dt)
    assert np.max(np.abs(fine[:, 2])) < MODEL.theta_max
    assert np.max(np.abs(fine[:, 1])) <= 0.5 * 1.05


@pytest.mark.parametrize('kw, settings, u_prev', [
    ({'control_horizon': 2}, {'max_iter': 1}, 0.0),          # no exact start: OSQP stops before it converges
    ({'u_max': 0.5, 'du_max': 0.1}, {}, 2.0)])                # |u| ≤ 0.5 and |u − 2| ≤ 0.1: infeasible
def test_fallback_decelerates_and_is_counted(kw, settings, u_prev):
    mpc = SloshMpc(MODEL, cfg(**kw), settings)
    mpc.u_prev = u_prev
    s0 = np.array([0.0, 0.4, 0.0, 0.0])
    out = mpc.step(s0, np.full(5, 1.0))
    assert not out.solved and mpc.fallbacks == 1
    assert out.u < 0                         # brakes against the motion
    nan = SloshMpc(MODEL, cfg()).step(s0, np.full(5, np.nan))
    assert not nan.solved and nan.u < 0


def test_hold_brings_the_glass_to_rest_without_reversing_or_spilling():
    mpc = SloshMpc(MODEL, cfg())
    s = np.array([0.3, 0.5, 0.0, 0.0])
    xs = []
    for _ in range(300):
        s = MODEL.rk4(s, mpc.safe_input(s), P.dt, 2)
        xs.append(s.copy())
    xs = np.array(xs)
    assert np.max(np.abs(xs[-50:, 1])) < 0.05 and np.max(np.abs(xs[:, 2])) < MODEL.theta_max
    assert np.max(xs[:, 0]) < 0.3 + 0.5**2 / (2 * mpc.a_safe) + 0.05
    assert np.all(np.diff(xs[:, 0]) > -0.005)   # no significant reversal
    assert stop_reference(np.array([0.3, 0.5, 0, 0]), mpc.a_safe) > 0.3


@pytest.mark.parametrize('control_horizon', [1, 2])
def test_soft_constraints_keep_an_infeasible_start_solvable(control_horizon):
    mpc = SloshMpc(MODEL, cfg(control_horizon=control_horizon))
    out = mpc.step(np.array([0.0, 0.8, 0.6, 0.0]), np.zeros(5))   # beyond both limits
    assert out.solved and out.slack_max > 0


def test_bad_settings_are_refused():
    for kw in ({'theta_max': 0.0}, {'horizon': 2, 'control_horizon': 3}, {'q_x': -1.0},
               {'dt': 0.3}):
        with pytest.raises(ValueError):
            SloshMpc(MODEL, cfg(**kw))


def test_planar_carrying_keeps_the_tilt_below_the_spill_angle():
    pl = PlanarSloshMpc(MODEL, cfg())
    s = np.zeros((2, 4))
    goal = np.array([1.0, 0.6])
    tilt = []
    speed = []
    for _ in range(int(8.0 / P.dt)):
        F, steps = pl.step(s, np.repeat(goal[:, None], 5, axis=1))
        s = np.array([MODEL.rk4(s[i], F[i], P.dt, 2) for i in range(2)])
        tilt.append(math.hypot(s[0, 2], s[1, 2]))
        speed.append(math.hypot(s[0, 1], s[1, 1]))
    assert max(tilt) < MODEL.theta_max
    assert max(speed) <= 0.5 * 1.05
    assert np.allclose(s[:, 0], goal, atol=0.05)


def test_reference_modes():
    assert reference_horizon('hold', 0.2, 1.0, 0.05, 0.01, 3).tolist() == [0.2, 0.2, 0.2]
    assert np.allclose(reference_horizon('predicted', 0.2, 1.0, 0.05, 0.01, 3), [0.26, 0.27, 0.28])
    with pytest.raises(ValueError):
        reference_horizon('nope', 0, 0, 0, 0.01, 3)


def test_hold_comes_to_rest_instead_of_chattering():
    """Near rest the braking law cancels ẋ with the glass's own mass M (ẍ = F/M within a
    step); with M + m it overshot and chattered at ±(M + m) a_safe forever."""
    mpc = SloshMpc(MODEL, cfg())
    s = np.array([0.0, 0.02, 0.0, 0.0])
    F = []
    for _ in range(300):
        F.append(mpc.safe_input(s))
        s = MODEL.rk4(s, F[-1], P.dt, 2)
    F = np.array(F)
    assert abs(F[0]) < (MODEL.M + MODEL.m) * mpc.a_safe          # small speed: below the cap
    assert np.max(np.abs(F[-100:])) < 0.02 and abs(s[1]) < 1e-3
    assert mpc.safe_input(np.array([0.0, math.nan, 0.0, 0.0])) == 0.0
