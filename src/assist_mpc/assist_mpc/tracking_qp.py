"""The tracking QP of the glass MPC (thesis eqs. 2.55–2.62), condensed over the inputs, on OSQP.

At every step, with the measured state s₀ = [x, ẋ, θ, θ̇] (m, m/s, rad, rad/s), the position
reference r₁..r_N [m] and the input applied at the last step u_{−1} [N]:

    min  Σ_{i=1..N} [ Q_x (x_i − r_i)² + Q_θ θ_i² ]  +  Σ_{i=0..N−1} R u_i²
         + Σ_{j=0..M−1} S (u_j − u_{j−1})²  +  Σ_i w (σ_i + c σ_i²)       (σ: slacks ≥ 0)
    s.t. s_{i+1} = A_d s_i + B_d u_i         (ZOH model, i = 0..N−1)
         u_i = u_{M−1} for i ≥ M              (control horizon: inputs held after M)
         |ẋ_i| ≤ v_max + σᵛ_i,  |θ_i| ≤ θ_max + σᶿ_i   (soft state constraints)
         |u_j| ≤ u_max,  |u_j − u_{j−1}| ≤ Δu_max        (optional, hard)

u = F in N; c = ``slack_quadratic`` (1). The cost sums over the predicted states s_1..s_N (s_0
is fixed by the measurement; the thesis writes i = 0..N−1, which differs only by that constant
term). The slack penalty is exact: while no multiplier of a state limit exceeds w, the
soft limits hold exactly whenever they can. The input is scaled so that one unit of
ũ = u / u_scale moves the predicted x_N by about 1 m (held input), so OSQP's absolute
tolerance means the same at every sample time; eps_rel = 0 because the slack multipliers
(up to w) would otherwise loosen the dual tolerance to w·eps_rel. The slacks stay in the
limits' units (m/s, rad).

Condensed form (:class:`CondensedQp`, what :class:`~assist_mpc.slosh_mpc.SloshMpc` solves).
The model is solved forward, so the states are not variables:

    s_i = Φ_i s₀ + Γ_i ũ,   Φ_i = A_dⁱ,   Γ_i = u_scale Σ_{k<i} A_d^{i−1−k} B_d e_{min(k, M−1)}ᵀ

and the variables are z = [ũ_0..ũ_{M−1}, σᵛ_1..σᵛ_N, σᶿ_1..σᶿ_N] (M + 2N; with the thesis's
M = 1 one input and the slacks). Cost ½ ũᵀH ũ + fᵀũ + slack terms with

    H = 2 (Q_x Γ_xᵀΓ_x + Q_v Γ_vᵀΓ_v + Q_θ Γ_θᵀΓ_θ) + 2 u_scale² (R diag(n_j) + S DᵀD),
    f = 2 Q_x Γ_xᵀ(Φ_x s₀ − r) + 2 Q_v Γ_vᵀ(Φ_v s₀ − ṙ) + 2 Q_θ Γ_θᵀ Φ_θ s₀ − 2 S u_scale u_{−1} e_0

(n_j: how many of the N steps apply u_j; D: first differences; Q_v = ``q_v``, 0 in the thesis,
weighs the velocity error against ṙ_i, the reference's own rate, :func:`reference_velocity`),
and per stage and limit two
rows, Γ_vi ũ − σᵛ_i ≤ v_max − Φ_vi s₀ and Γ_vi ũ + σᵛ_i ≥ −v_max − Φ_vi s₀ (θ alike), plus
σ ≥ 0. H, the constraint matrix and the slack terms are fixed; each step changes f and the
bounds only.

Warm start. With M = 1 OSQP starts from the exact solution (:mod:`assist_mpc.m1_warm_start`)
and checks it at its first iteration (``check_termination`` 1 then), so each step costs one
ADMM iteration; OSQP's status decides whether the step is solved and OSQP's solution is the
one applied. Where no exact start is built (M > 1, or the cases that module names), OSQP
warm-starts from its previous solution and checks every ``check_termination`` (10)
iterations. Why (what else was tried, what was measured): docs/assist_mpc.md.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from .m1_warm_start import m1_warm_start

INF = np.inf


OSQP_SETTINGS = dict(verbose=False, warm_starting=True, polishing=False, eps_abs=1e-4,
                     eps_rel=0.0, max_iter=10000, check_termination=10, adaptive_rho=True,
                     adaptive_rho_interval=100)
"""``adaptive_rho_interval`` is fixed: the default (0) derives it from
the measured setup time, so iterations (and fallbacks) varied with machine load."""


@dataclass
class QpSolution:
    """What one solve returns: the inputs u_0..u_{M−1} [N] and the predicted states (N, 4)
    (both None unless ``solved``), OSQP's status, its iteration count, the time to solve
    [s] (OSQP's own solve time, plus building the warm start in the condensed form), and the
    largest slack the solution accepted (m/s or rad)."""

    inputs: np.ndarray | None
    predicted: np.ndarray | None
    status: str
    solved: bool
    solve_time_s: float
    iterations: int
    slack_max: float


def reference_velocity(ref: np.ndarray, dt: float) -> np.ndarray:
    """ṙ_1..ṙ_N [m/s] of a reference r_1..r_N [m] sampled every ``dt`` [s]: backward
    differences (r_i − r_{i−1})/Δt, the first step taking the second's (exact for the
    straight-line horizons r_i = r + ṙ iΔt every reference mode builds; zero for one held
    value or N = 1)."""
    r = np.asarray(ref, float)
    if r.size < 2:
        return np.zeros(r.size)
    v = np.diff(r) / dt
    return np.concatenate([v[:1], v])


def held_input_gain(Ad: np.ndarray, Bd: np.ndarray, N: int) -> float:
    """x_N [m] per newton of an input held over the N steps: (Σ_{k<N} A_dᵏ B_d)[0]."""
    held = sum(np.linalg.matrix_power(Ad, k) @ Bd for k in range(N))
    return abs(float(held[0, 0]))


def prediction(Ad: np.ndarray, Bd: np.ndarray, N: int, M: int) -> tuple[np.ndarray, np.ndarray]:
    """(Φ (N, 4, 4), Γ (N, 4, M)) with s_{i+1} = Φ_i s₀ + Γ_i u (u unscaled, in N): the model
    s_{i+1} = A_d s_i + B_d u_{min(i, M−1)} solved forward."""
    Phi = np.empty((N, 4, 4))
    Gam = np.empty((N, 4, M))
    Ai = np.eye(4)
    G = np.zeros((4, M))
    for i in range(N):
        Ai = Ad @ Ai                                         # eq. 2.59: s_{i+1} = A_d s_i + B_d u_i
        G = Ad @ G
        G[:, min(i, M - 1)] += Bd[:, 0]                      # eq. 2.58: u held after M
        Phi[i], Gam[i] = Ai, G
    return Phi, Gam


def osqp_setup(P, q, A, lo, hi, osqp_settings: dict) -> osqp.OSQP:
    settings = dict(OSQP_SETTINGS)
    settings.update(osqp_settings)
    solver = osqp.OSQP()
    solver.setup(P, q, A, lo, hi, **settings)
    return solver




class CondensedQp:
    """The condensed tracking QP (see the module doc), set up once."""

    def __init__(self, Ad: np.ndarray, Bd: np.ndarray, cfg, osqp_settings: dict | None = None,
                 slack_quadratic: float = 1.0, exact_start: bool = True):
        c = self.cfg = cfg
        N, M = c.horizon, c.control_horizon
        self.N, self.M = N, M
        w = c.slack_weight
        self.u_scale = 1.0 / max(held_input_gain(Ad, Bd, N), 1e-12)
        Phi, Gam = prediction(Ad, Bd, N, M)                  # eq. 2.55 over the horizon
        self.Phi, self.Gam = Phi, Gam * self.u_scale         # Γ per unit of the scaled input
        G = self.Gam
        Gx, Gv, Gt = G[:, 0, :], G[:, 1, :], G[:, 2, :]
        # -- cost (eq. 2.57): ½ ũᵀHũ + fᵀũ, f = L_s s₀ − L_r r − 2 S u_scale u_{−1} e₀ --------------
        counts = np.ones(M)
        counts[-1] += N - M
        D = np.eye(M) - np.eye(M, k=-1)
        q_v = float(c.q_v)
        H = 2 * (c.q_x * Gx.T @ Gx + c.q_theta * Gt.T @ Gt)   # Q = diag(q_x, q_theta), θ_ref = 0 (eq. 2.71)
        H += 2 * q_v * Gv.T @ Gv                             # Q_v (ẋ_i − ṙ_i)²
        H += self.u_scale ** 2 * (2 * c.r * np.diag(counts) + 2 * c.s * D.T @ D)   # R u², S Δu²
        self.H = H
        self._Ls = 2 * (c.q_x * Gx.T @ Phi[:, 0, :] + c.q_theta * Gt.T @ Phi[:, 2, :])   # (M, 4)
        self._Lr = 2 * c.q_x * Gx.T                          # (M, N)
        self._q_v = q_v
        if q_v > 0:
            self._Ls = self._Ls + 2 * q_v * Gv.T @ Phi[:, 1, :]
            self._Lv = 2 * q_v * Gv.T                        # (M, N), against ṙ
        nz = M + 2 * N
        P = np.zeros((nz, nz))
        P[:M, :M] = H
        P[M:, M:] = np.eye(2 * N) * 2 * w * slack_quadratic   # w (σ + c σ²)
        self._q = np.zeros(nz)
        self._q[M:] = w
        # -- constraints ----------------------------------------------------------------------
        # rows [0, N): ẋ upper, [N, 2N): ẋ lower, [2N, 3N): θ upper, [3N, 4N): θ lower (soft:
        # eq. 2.60 with eq. 2.74 and eq. 2.72), [4N, 6N): σ ≥ 0, then the optional input rows.
        I = np.eye(N)
        A = np.zeros((6 * N, nz))
        A[0:N, :M], A[0:N, M:M + N] = Gv, -I
        A[N:2 * N, :M], A[N:2 * N, M:M + N] = Gv, I
        A[2 * N:3 * N, :M], A[2 * N:3 * N, M + N:] = Gt, -I
        A[3 * N:4 * N, :M], A[3 * N:4 * N, M + N:] = Gt, I
        A[4 * N:6 * N, M:] = np.eye(2 * N)
        rows = [A]
        lo = np.zeros(6 * N)
        hi = np.zeros(6 * N)
        lo[0:N] = -INF
        hi[N:2 * N] = INF
        lo[2 * N:3 * N] = -INF
        hi[3 * N:4 * N] = INF
        hi[4 * N:6 * N] = INF
        self._row_umax = self._row_du0 = None
        extra_lo, extra_hi = [], []
        if c.u_max is not None:                              # eq. 2.61, hard, in N
            self._row_umax = 6 * N
            Au = np.zeros((M, nz))
            Au[:, :M] = self.u_scale * np.eye(M)
            rows.append(Au)
            extra_lo += [-c.u_max] * M
            extra_hi += [c.u_max] * M
        if c.du_max is not None:                             # eq. 2.62, hard, in N
            self._row_du0 = 6 * N + (M if c.u_max is not None else 0)
            Ad_ = np.zeros((M, nz))
            Ad_[:, :M] = self.u_scale * D                    # row 0 bounded around u_prev each step
            rows.append(Ad_)
            extra_lo += [-c.du_max] * M
            extra_hi += [c.du_max] * M
        self.A = np.vstack(rows)
        self._lo0 = np.concatenate([lo, extra_lo])
        self._hi0 = np.concatenate([hi, extra_hi])
        self._Phi_vt = np.vstack([Phi[:, 1, :], Phi[:, 2, :]])   # ẋ_i, θ_i free response (ũ = 0)
        self._lim = np.concatenate([np.full(N, c.v_max), np.full(N, c.theta_max)])
        idx = np.arange(N)
        up = np.concatenate([idx, 2 * N + idx])               # the upper-side row of stage limit k
        dn = np.concatenate([N + idx, 3 * N + idx])           # its lower-side row
        self._up, self._dn = up, dn
        # -- warm start of M = 1 (see assist_mpc.m1_warm_start) ---------------------------------
        self.slack_quadratic = slack_quadratic
        self.warm = None
        if M == 1 and exact_start:
            a = np.concatenate([Gv[:, 0], Gt[:, 0]])         # ũ-coefficient of stage limit k
            self.warm = m1_warm_start(a, self._lim, up, dn, float(H[0, 0]), self.u_scale, w,
                                      slack_quadratic, self._row_umax, self._row_du0, nz, len(self._lo0))
        self.exact = self.warm is not None                   # builds the exact warm start
        self._osqp_settings = dict(osqp_settings or {})
        self._check_default = int(self._osqp_settings.get('check_termination',
                                                          OSQP_SETTINGS['check_termination']))
        self._check_now = self._check_default
        self.solver = osqp_setup(sp.triu(sp.csc_matrix(P)).tocsc(), self._q.copy(), sp.csc_matrix(self.A),
                                 self._lo0.copy(), self._hi0.copy(), self._osqp_settings)

    # ---- per step ------------------------------------------------------------------------
    def vectors(self, s0: np.ndarray, ref: np.ndarray, u_prev: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q, l, u, free) of the QP for state ``s0``, position reference ``ref`` (N,) [m] and
        last input [N]; ``free`` = [ẋ_1..ẋ_N, θ_1..θ_N] of the free response (ũ = 0)."""
        c, M = self.cfg, self.M
        q = self._q.copy()
        q[:M] = self._Ls @ s0 - self._Lr @ ref               # r_m(k+i) of eq. 2.57
        if self._q_v > 0:
            q[:M] -= self._Lv @ reference_velocity(ref, c.dt)
        q[0] -= 2 * c.s * self.u_scale * u_prev
        free = self._Phi_vt @ s0
        lo, hi = self._lo0.copy(), self._hi0.copy()
        hi[self._up] = self._lim - free
        lo[self._dn] = -self._lim - free
        if self._row_du0 is not None:
            lo[self._row_du0] = u_prev - c.du_max
            hi[self._row_du0] = u_prev + c.du_max
        return q, lo, hi, free

    def exact_start(self, q: np.ndarray, lo: np.ndarray, hi: np.ndarray, free: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray] | None:
        """The M = 1 solution (x, y) of the QP for the vectors of :meth:`vectors`, or None
        (:meth:`assist_mpc.m1_warm_start.M1WarmStart.start`)."""
        return self.warm.start(q, lo, hi, free)

    def _check_every(self, n: int) -> None:
        if n != self._check_now:
            self.solver.update_settings(check_termination=n)
            self._check_now = n

    def solve(self, s0: np.ndarray, ref: np.ndarray, u_prev: float) -> QpSolution:
        q, lo, hi, free = self.vectors(s0, ref, u_prev)
        self.solver.update(q=q, l=lo, u=hi)
        t0 = time.perf_counter()
        start = self.exact_start(q, lo, hi, free) if self.exact else None
        if start is not None:
            self.solver.warm_start(x=start[0], y=start[1])
            self._check_every(1)                             # optimal already: stop at the first check
        else:
            self._check_every(self._check_default)
        t_ws = time.perf_counter() - t0
        res = self.solver.solve(raise_error=False)           # eq. 2.58: min J over u_0..u_{M−1}
        info = res.info
        solve_time = float(info.solve_time or 0.0) + t_ws
        ok = info.status_val == osqp.SolverStatus.OSQP_SOLVED
        if not ok:
            return QpSolution(None, None, str(info.status), False, solve_time, int(info.iter), math.nan)
        z = res.x
        ut = z[:self.M]
        pred = self.Phi @ s0 + self.Gam @ ut
        slack = float(max(z[self.M:].max(), 0.0))
        return QpSolution(ut * self.u_scale, pred, str(info.status), True, solve_time, int(info.iter), slack)
