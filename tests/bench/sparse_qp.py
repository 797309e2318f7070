"""The tracking QP of the glass MPC in its sparse form: the benchmark baseline of the condensed QP.

Variables z = [s_1..s_N, u_0..u_{M−1}, σᵛ_1..σᵛ_N, σᶿ_1..σᶿ_N]: the same cost, soft limits,
hard input bounds and input scaling as :class:`assist_mpc.tracking_qp.CondensedQp`, but the
dynamics s_{i+1} = A_d s_i + B_d u_i stay as 4N equality rows, and OSQP warm-starts from its
previous solution only. Not part of the controller: ``bench_mpc.py`` compares the two forms'
solve times and iterations, ``tests/test_qp_forms.py`` that both give the same input. A
:class:`~assist_mpc.slosh_mpc.SloshMpc` solves it when its ``qp`` is replaced by one
(:func:`sparse_mpc`).
"""
from __future__ import annotations

import math
import time

import numpy as np
import osqp
import scipy.sparse as sp

from assist_mpc.slosh_mpc import SloshMpc
from assist_mpc.tracking_qp import QpSolution, held_input_gain, osqp_setup, reference_velocity

INF = np.inf


def sparse_mpc(model, cfg, osqp_settings: dict | None = None) -> SloshMpc:
    """A SloshMpc whose QP is the sparse form (same settings, same slack penalty)."""
    mpc = SloshMpc(model, cfg, dict(osqp_settings or {}))
    settings = dict(osqp_settings or {})
    settings.pop('slack_quadratic', None)
    mpc.qp = SparseQp(mpc.Ad, mpc.Bd, cfg, settings, slack_quadratic=mpc.slack_quadratic)
    return mpc


class SparseQp:
    """The sparse tracking QP, states as variables, set up once."""

    def __init__(self, Ad: np.ndarray, Bd: np.ndarray, cfg, osqp_settings: dict | None = None,
                 slack_quadratic: float = 1.0):
        self.cfg, self.Ad, self.Bd = cfg, Ad, Bd
        self.slack_quadratic = slack_quadratic
        self.N, self.M = cfg.horizon, cfg.control_horizon
        self._build(dict(osqp_settings or {}))

    # ---- layout --------------------------------------------------------------------------
    @property
    def n_var(self) -> int:
        N, M = self.N, self.M
        return 4 * N + M + 2 * N

    def _ix(self, i: int, j: int) -> int:      # state j of predicted s_{i+1}
        return 4 * i + j

    def _iu(self, j: int) -> int:
        return 4 * self.N + j

    def _isv(self, i: int) -> int:
        return 4 * self.N + self.M + i

    def _ist(self, i: int) -> int:
        return 5 * self.N + self.M + i

    def _build(self, osqp_settings: dict) -> None:
        c = self.cfg
        N, M = self.N, self.M
        nz = self.n_var
        w = c.slack_weight
        # -- cost ---------------------------------------------------------------------------
        P = sp.lil_matrix((nz, nz))
        q = np.zeros(nz)
        for i in range(N):
            P[self._ix(i, 0), self._ix(i, 0)] = 2 * c.q_x         # J of eq. 2.57: Q_x (x_i − r_i)²
            P[self._ix(i, 2), self._ix(i, 2)] = 2 * c.q_theta     # Q_θ θ_i²: θ_ref = 0, eq. 2.71
            P[self._ix(i, 1), self._ix(i, 1)] = 2 * c.q_v         # Q_v (ẋ_i − ṙ_i)²
            P[self._isv(i), self._isv(i)] = 2 * w * self.slack_quadratic
            P[self._ist(i), self._ist(i)] = 2 * w * self.slack_quadratic
            q[self._isv(i)] = w
            q[self._ist(i)] = w
        counts = [1] * M
        counts[-1] += N - M
        for j in range(M):                                   # R u² and S Δu² terms of eq. 2.57
            P[self._iu(j), self._iu(j)] += 2 * c.r * counts[j] + 2 * c.s * (2 if j < M - 1 else 1)
            if j >= 1:
                P[self._iu(j), self._iu(j - 1)] += -2 * c.s
                P[self._iu(j - 1), self._iu(j)] += -2 * c.s
        self._q0 = q
        # -- constraints ----------------------------------------------------------------------
        rows: list[tuple[dict[int, float], float, float]] = []
        for i in range(N):                                   # dynamics, 4 rows per stage (eq. 2.59)
            for r in range(4):
                coef = {self._ix(i, r): 1.0}
                if i >= 1:
                    for k in range(4):
                        if self.Ad[r, k] != 0.0:
                            coef[self._ix(i - 1, k)] = coef.get(self._ix(i - 1, k), 0.0) - self.Ad[r, k]
                if self.Bd[r, 0] != 0.0:
                    coef[self._iu(min(i, M - 1))] = -self.Bd[r, 0]   # u held after M (eq. 2.58)
                rows.append((coef, 0.0, 0.0))
        for i in range(N):                                   # soft |ẋ| and |θ|: eq. 2.60 (eq. 2.74, eq. 2.72)
            rows.append(({self._ix(i, 1): 1.0, self._isv(i): -1.0}, -INF, c.v_max))
            rows.append(({self._ix(i, 1): 1.0, self._isv(i): 1.0}, -c.v_max, INF))
            rows.append(({self._ix(i, 2): 1.0, self._ist(i): -1.0}, -INF, c.theta_max))
            rows.append(({self._ix(i, 2): 1.0, self._ist(i): 1.0}, -c.theta_max, INF))
        for i in range(N):                                   # slacks >= 0
            rows.append(({self._isv(i): 1.0}, 0.0, INF))
            rows.append(({self._ist(i): 1.0}, 0.0, INF))
        if c.u_max is not None:                              # eq. 2.61
            for j in range(M):
                rows.append(({self._iu(j): 1.0}, -c.u_max, c.u_max))
        self._row_du0 = None
        if c.du_max is not None:                             # eq. 2.62
            self._row_du0 = len(rows)
            rows.append(({self._iu(0): 1.0}, -c.du_max, c.du_max))    # updated with u_prev
            for j in range(1, M):
                rows.append(({self._iu(j): 1.0, self._iu(j - 1): -1.0}, -c.du_max, c.du_max))
        Acon = sp.lil_matrix((len(rows), nz))
        lo = np.empty(len(rows))
        hi = np.empty(len(rows))
        for k, (coef, a, b) in enumerate(rows):
            for j, v in coef.items():
                Acon[k, j] = v
            lo[k], hi[k] = a, b
        self._l0, self._u0 = lo, hi
        # Input scaling z = D z~ .
        self.u_scale = 1.0 / max(held_input_gain(self.Ad, self.Bd, N), 1e-12)
        d = np.ones(nz)
        d[self._iu(0):self._iu(0) + M] = self.u_scale
        self._D = d
        Dm = sp.diags(d)
        self._q0 = self._q0 * d
        self.P = sp.triu((Dm @ P.tocsc() @ Dm).tocsc()).tocsc()
        self.A = (Acon.tocsc() @ Dm).tocsc()
        self.solver = osqp_setup(self.P, self._q0.copy(), self.A, lo.copy(), hi.copy(), osqp_settings)

    # ---- per step ------------------------------------------------------------------------
    def vectors(self, s0: np.ndarray, ref: np.ndarray, u_prev: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, l, u) of the QP for state ``s0``, position reference ``ref`` (N,) and last input."""
        c = self.cfg
        q = self._q0.copy()
        rdot = reference_velocity(ref, c.dt)
        for i in range(self.N):
            q[self._ix(i, 0)] = -2 * c.q_x * ref[i]                # r_m(k+i) of eq. 2.57
            q[self._ix(i, 1)] = -2 * c.q_v * rdot[i]               # ṙ_i of the reference
        q[self._iu(0)] += -2 * c.s * u_prev * self.u_scale
        lo, hi = self._l0.copy(), self._u0.copy()
        b0 = self.Ad @ s0
        lo[0:4] = b0
        hi[0:4] = b0
        if self._row_du0 is not None:
            lo[self._row_du0] = u_prev - c.du_max
            hi[self._row_du0] = u_prev + c.du_max
        return q, lo, hi

    def solve(self, s0: np.ndarray, ref: np.ndarray, u_prev: float) -> QpSolution:
        N, M = self.N, self.M
        q, lo, hi = self.vectors(s0, ref, u_prev)
        self.solver.update(q=q, l=lo, u=hi)
        t0 = time.perf_counter()
        res = self.solver.solve(raise_error=False)      # eq. 2.58: min J over u_0..u_{M−1}
        wall = time.perf_counter() - t0
        info = res.info
        solve_time = float(getattr(info, 'solve_time', wall) or wall)
        if info.status_val != osqp.SolverStatus.OSQP_SOLVED:
            return QpSolution(None, None, str(info.status), False, solve_time, int(info.iter), math.nan)
        z = res.x
        u = z[self._iu(0):self._iu(0) + M] * self.u_scale
        pred = z[:4 * N].reshape(N, 4)
        slack = float(max(z[self._isv(0):self._isv(0) + 2 * N].max(), 0.0))
        return QpSolution(u, pred, str(info.status), True, solve_time, int(info.iter), slack)
