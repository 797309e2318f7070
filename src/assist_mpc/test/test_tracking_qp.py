"""The condensed tracking QP SloshMpc solves: its M = 1 warm start is the QP's solution
(OSQP accepts it at its first check) without deciding the answer, and its prediction
matrices solve the model forward. That it gives the input of the sparse form (the benchmark
baseline): tests/test_qp_forms.py."""
import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.slosh_mpc import MpcSettings, SloshMpc
from assist_mpc.tracking_qp import CondensedQp, prediction

P = load_scenario('glass', 'step').params
MODEL = CartPendulum.from_params(P)
AD, BD, _, _ = MODEL.discrete(P.dt)
# |Δu| [N] allowed: ADMM (M > 1, or from a wrong start) stops at eps_abs = 1e-4 on the
# gradient per scaled input, ≈ 1e-4 · u_scale / h ≈ 1e-3 N at N = 6
ATOL = {1: 1e-4, 2: 3e-3}


def cfg(N, M, **kw):
    return MpcSettings.from_params(P, MODEL, horizon=N, control_horizon=M, **kw)



def test_m1_warm_start_is_the_solution_and_osqp_accepts_it_at_once():
    mpc = SloshMpc(MODEL, cfg(5, 1))
    s = np.zeros(4)
    for _ in range(300):                     # the 1 m step: the speed and tilt limits bind
        out = mpc.step(s, np.full(5, 1.0))
        assert out.solved and out.iterations == 1
        s = MODEL.rk4(s, out.u, P.dt, 2)
    assert s[0] > 0.5


def test_a_wrong_warm_start_does_not_decide_the_answer(monkeypatch):
    """The warm start is a starting point: OSQP checks the full QP, so a wrong guess costs
    iterations, not the solution."""
    s0, ref = np.array([0.1, 0.45, -0.2, 1.0]), np.full(5, 1.0)
    right = SloshMpc(MODEL, cfg(5, 1)).step(s0, ref)
    mpc = SloshMpc(MODEL, cfg(5, 1))
    qp = mpc.qp
    good = CondensedQp.exact_start

    def wrong(self, q, lo, hi, free):
        x, y = good(self, q, lo, hi, free)
        x, y = x.copy(), y.copy()
        x[0] += 0.3                          # 0.3 m further at x_N, multipliers zero
        y[:] = 0.0
        return x, y

    monkeypatch.setattr(CondensedQp, 'exact_start', wrong)
    out = mpc.step(s0, ref)
    assert qp is mpc.qp and out.solved and out.iterations > 1
    assert out.u == pytest.approx(right.u, abs=ATOL[2])


def test_prediction_matrices_solve_the_model_forward():
    Phi, Gam = prediction(AD, BD, 4, 2)
    s0, u = np.array([0.1, -0.2, 0.05, 0.3]), np.array([0.7, -0.4])
    s = s0
    for i in range(4):
        s = AD @ s + BD[:, 0] * u[min(i, 1)]
        assert Phi[i] @ s0 + Gam[i] @ u == pytest.approx(s, abs=1e-12)
