"""The tracking QP in its two forms: the condensed QP SloshMpc solves gives the input of the
sparse QP it replaced, keeps the limits over the horizon, and its M = 1 warm start is the QP's
solution (OSQP accepts it at its first check) without deciding the answer."""
import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.slosh_mpc import MpcSettings, SloshMpc
from assist_mpc.tracking_qp import CondensedQp, prediction

P = load_scenario('glass', 'step').params
MODEL = CartPendulum.from_params(P)
AD, BD, _, _ = MODEL.discrete(P.dt)
# the sparse form solved far tighter than it runs (eps_abs 1e-4), as the reference
TIGHT = {'eps_abs': 1e-7, 'max_iter': 200000}
# (horizon, control horizon, more settings): the thesis's M = 1 at two horizons, with input
# bounds and R, S weights, with the velocity weight, and an M > 1 case (no exact warm start: OSQP iterates)
CASES = [(5, 1, {}), (20, 1, {}), (5, 1, {'u_max': 2.0, 'du_max': 0.5, 'r': 0.01, 's': 0.02}),
         (5, 1, {'q_v': 3.0}),
         (6, 2, {})]
# |Δu| [N] allowed against the reference: the M = 1 warm start OSQP accepts is the exact
# solution (its residuals are at rounding level); ADMM (M > 1) stops at eps_abs = 1e-4 on the
# gradient per scaled input, ≈ 1e-4 · u_scale / h ≈ 1e-3 N at N = 6
ATOL = {1: 1e-4, 2: 3e-3}


def cfg(N, M, **kw):
    return MpcSettings.from_params(P, MODEL, horizon=N, control_horizon=M, **kw)


def pair(N, M, extra, s0, ref, u_prev):
    """(condensed step, tight sparse step) from the same state, reference and last input."""
    cond = SloshMpc(MODEL, cfg(N, M, **extra))
    sparse = SloshMpc(MODEL, cfg(N, M, formulation='sparse', **extra), dict(TIGHT))
    cond.u_prev = sparse.u_prev = u_prev
    return cond.step(s0, ref), sparse.step(s0, ref), cond


def random_problem(rng, N, within=True):
    """A state (within the limits, or beyond both), a reference (a level plus a slope) and a
    last input."""
    if within:
        s0 = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.45, 0.45), rng.uniform(-0.3, 0.3),
                       rng.uniform(-2.0, 2.0)])
    else:
        s0 = np.array([0.0, rng.uniform(0.55, 1.0), rng.uniform(0.55, 0.7), rng.uniform(-1.0, 1.0)])
    ref = rng.uniform(-1.5, 1.5) + rng.uniform(-0.02, 0.02) * np.arange(1, N + 1)
    return s0, ref, rng.uniform(-2.0, 2.0)


@pytest.mark.parametrize('case', CASES, ids=[f'N{n}-M{m}{"-bounds" if e else ""}' for n, m, e in CASES])
def test_condensed_gives_the_sparse_input_and_keeps_the_limits(case):
    N, M, extra = case
    rng = np.random.default_rng(N * 10 + M + len(extra))
    compared = 0
    for _ in range(25):
        s0, ref, u_prev = random_problem(rng, N)
        cond, sparse, mpc = pair(N, M, extra, s0, ref, u_prev)
        if not (sparse.solved and sparse.slack_max < 1e-6):
            continue                                         # the limits cannot all be met
        compared += 1
        assert cond.solved
        assert cond.u == pytest.approx(sparse.u, abs=ATOL[M])
        assert cond.inputs == pytest.approx(sparse.inputs, abs=ATOL[M])
        tol = 1e-6 if M == 1 else 2e-4                       # eps_abs of the rows when ADMM stops
        pred = cond.predicted
        assert np.max(np.abs(pred[:, 1])) <= mpc.cfg.v_max + tol
        assert np.max(np.abs(pred[:, 2])) <= mpc.cfg.theta_max + tol
        assert cond.slack_max <= tol
        s_i = s0                                             # the prediction is the model's
        for i in range(N):
            s_i = AD @ s_i + BD[:, 0] * cond.inputs[min(i, M - 1)]
            assert pred[i] == pytest.approx(s_i, abs=1e-9)
        if extra.get('u_max'):
            assert abs(cond.u) <= extra['u_max'] + 1e-6
            assert abs(cond.u - u_prev) <= extra['du_max'] + 1e-6
    assert compared >= 15


@pytest.mark.parametrize('N', [5, 20])
def test_beyond_the_limits_both_forms_accept_the_same_violation(N):
    """No input can meet the limits (the glass is already faster and more tilted than
    allowed): the slacks take the violation, both forms agree on it, and OSQP accepts the
    exact M = 1 start at its first check."""
    rng = np.random.default_rng(7 + N)
    for _ in range(10):
        s0, ref, _ = random_problem(rng, N, within=False)
        cond, sparse, _ = pair(N, 1, {}, s0, ref, 0.0)
        assert cond.solved and sparse.solved
        assert cond.slack_max > 0
        assert cond.slack_max == pytest.approx(sparse.slack_max, abs=1e-4)
        assert cond.u == pytest.approx(sparse.u, abs=ATOL[1])
        assert cond.iterations == 1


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
