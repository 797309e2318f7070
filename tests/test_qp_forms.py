"""The two forms of the glass MPC's tracking QP agree: the condensed QP SloshMpc solves gives
the input of the sparse QP (states as variables, the benchmark baseline in
tests/bench/sparse_qp.py), keeps the limits over the horizon, and beyond the limits both
accept the same violation."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.slosh_mpc import MpcSettings, SloshMpc

_SPEC = importlib.util.spec_from_file_location('sparse_qp', Path(__file__).parent / 'bench' / 'sparse_qp.py')
sparse_qp = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(sparse_qp)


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
    sparse = sparse_qp.sparse_mpc(MODEL, cfg(N, M, **extra), dict(TIGHT))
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


@pytest.mark.parametrize('case', CASES, ids=[f'N{n}-M{m}' + ''.join(f'-{k}' for k in e) for n, m, e in CASES])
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
