"""The tracking QP of the glass MPC (thesis eqs. 2.55–2.62) in two forms, both solved by OSQP.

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
soft limits hold exactly whenever they can. Both forms scale the input so that one unit of
ũ = u / u_scale moves the predicted x_N by about 1 m (held input), so OSQP's absolute
tolerance means the same at every sample time; eps_rel = 0 because the slack multipliers
(up to w) would otherwise loosen the dual tolerance to w·eps_rel.

Condensed form (:class:`CondensedQp`, what :class:`~assist_mpc.slosh_mpc.SloshMpc` solves)
--------------------------------------------------------------------------------------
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

Warm start. OSQP (first-order ADMM) needs hundreds to thousands of iterations on this problem
whenever a limit binds, in either form (measured: p99 ≈ 1100 iterations at N = 5 and 10⁴, the
cap, at N = 50 in the condensed form; 3100 and 10⁴ in the sparse one). Most likely because
every limit row touches the one input: ρ AᵀA of the 4N rows dominates the input's update and
the binding row's multiplier builds up slowly. Fixed or adaptive ρ, looser tolerances with
polishing, or scaled slacks left it in the hundreds to thousands. With M = 1 the QP has
structure OSQP does not use: minimising the slacks out,

    J(ũ) = ½ h ũ² + f ũ + Σ_k φ(|free_k + a_k ũ| − lim_k),   φ(e) = w (e + c e²) for e > 0,

over the 2N stage limits k (ẋ_i and θ_i; free_k their free response Φ s₀, a_k = Γ_k), a
convex, piecewise-quadratic function of one variable whose derivative is piecewise linear,
nondecreasing and jumps by w|a_k| where limit k starts to be violated. Its minimiser is found
exactly: in the common case every limit can be met and ũ* = −f/h clipped to the intersection
of the stages' intervals (:meth:`CondensedQp._within_limits`); otherwise by sorting the 4N
breakpoints (:meth:`CondensedQp._breakpoint_search`); the hard input rows then clip it. With
ũ*, the slacks are the violations and every row's multiplier follows from the KKT conditions
(w (1 + 2cσ) on a violated limit, −(h ũ* + f + …)/a on the binding one, −(w − |y|) or −w on
the σ ≥ 0 rows). That primal–dual pair is OSQP's warm start: OSQP checks the full QP's
residuals (every row, to eps_abs) at its first iteration (``check_termination`` 1 then) and
stops, so each step costs one ADMM iteration. The warm start is only a starting point: OSQP's
status decides whether the step is solved and OSQP's solution is the one applied; if the guess
were not optimal, OSQP would iterate from it to the QP's solution (a test feeds it a wrong
one). Where no exact start is built (a hard input bound contradicting another, a tie of
breakpoints, all weights 0, or M > 1), OSQP warm-starts from its previous solution, as the
sparse form always does, and checks every ``check_termination`` (10) iterations.

Scaling the slacks (σ = σ̃/w, unit penalty per unit of σ̃) halved ADMM's iterations with
M > 1 but kept OSQP from converging on starts beyond the limits, so the slacks stay in the
limits' units (m/s, rad) with the linear-plus-quadratic exact penalty of the sparse form.

Sparse form (:class:`SparseQp`, the formulation this replaced)
----------------------------------------------------------------
Variables z = [s_1..s_N, u_0..u_{M−1}, σᵛ, σᶿ]: the dynamics are 4N equality rows. Kept only
for the benchmark ratio (``tests/bench/bench_mpc.py``) and the test that both forms give the
same input (``MpcSettings(formulation='sparse')``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

INF = np.inf

OSQP_SETTINGS = dict(verbose=False, warm_starting=True, polishing=False, eps_abs=1e-4,
                     eps_rel=0.0, max_iter=10000, check_termination=10, adaptive_rho=True,
                     adaptive_rho_interval=100)
"""Shared by both forms. ``adaptive_rho_interval`` is fixed: the default (0) derives it from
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


def _osqp_setup(P, q, A, lo, hi, osqp_settings: dict) -> osqp.OSQP:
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
        # -- warm start of M = 1 (see the module doc) --------------------------------------------
        self.slack_quadratic = slack_quadratic
        a = np.concatenate([Gv[:, 0], Gt[:, 0]])             # ũ-coefficient of stage limit k
        tiny = 1e-12 * max(float(np.max(np.abs(a))), 1e-300)
        still = np.abs(a) <= tiny                             # a limit that ũ cannot move
        mov = np.flatnonzero(~still)
        self.exact = M == 1 and exact_start and mov.size > 0  # builds the exact warm start
        if self.exact:
            self._a = a
            self._mov = mov
            self._still_none = not still.any()
            self._inv_a = 1.0 / a[mov]
            self._half = self._lim[mov] / np.abs(a[mov])      # half width of stage k's interval in ũ
            self._alpha = 2 * w * slack_quadratic * a[mov] ** 2   # slope of its penalty's derivative
            self._wa = w * np.abs(a[mov])                     # jump of the derivative at a breakpoint
            self._slack_row = np.concatenate([4 * N + idx, 5 * N + idx])   # σ ≥ 0 row of stage limit k
            self._x_ws = np.zeros(nz)
            self._y_ws = np.zeros(len(self._lo0))
        self._osqp_settings = dict(osqp_settings or {})
        self._check_default = int(self._osqp_settings.get('check_termination',
                                                          OSQP_SETTINGS['check_termination']))
        self._check_now = self._check_default
        self.solver = _osqp_setup(sp.triu(sp.csc_matrix(P)).tocsc(), self._q.copy(), sp.csc_matrix(self.A),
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

    def _within_limits(self, h: float, f: float, lb: np.ndarray, ub: np.ndarray
                       ) -> tuple[float | None, int | None]:
        """The common case: every limit can be met (max lb ≤ min ub) and the penalty holds
        the binding one (its multiplier ≤ w). Then J' = h ũ + f between the bounds and ũ* is
        −f/h clipped to them. Returns (ũ*, the breakpoint it sits on) or (None, None)."""
        k_lo, k_hi = int(lb.argmax()), int(ub.argmin())
        if not lb[k_lo] <= ub[k_hi]:
            return None, None
        u = -f / h
        if u > ub[k_hi]:                     # J'(ub⁻) < 0; ub binds if J'(ub⁺) = J'(ub⁻) + w|a| ≥ 0
            t = float(ub[k_hi])
            return (t, len(lb) + k_hi) if h * t + f + self._wa[k_hi] >= 0.0 else (None, None)
        if u < lb[k_lo]:
            t = float(lb[k_lo])
            return (t, k_lo) if h * t + f - self._wa[k_lo] <= 0.0 else (None, None)
        return u, None

    def _breakpoint_search(self, h: float, f: float, lb: np.ndarray, ub: np.ndarray
                           ) -> tuple[float, int | None]:
        """ũ* where the piecewise-linear, nondecreasing J' crosses zero, by sorting the
        breakpoints (see :meth:`exact_start`); (ũ*, the breakpoint it sits on, if any)."""
        alpha, wa = self._alpha, self._wa
        beta_lo = -wa - alpha * lb                            # J' term below lb: alpha ũ + beta_lo
        beta_up = wa - alpha * ub                             # above ub: alpha ũ + beta_up
        t = np.concatenate([lb, ub])
        order = np.argsort(t, kind='stable')
        t = t[order]
        d_slope = np.concatenate([-alpha, alpha])[order]      # crossing lb_k leaves its lower term,
        d_icpt = np.concatenate([-beta_lo, beta_up])[order]   # crossing ub_k enters its upper term
        slope0, icpt0 = h + alpha.sum(), f + beta_lo.sum()   # left of every breakpoint
        slope = slope0 + np.cumsum(d_slope)                   # J' = slope_j ũ + icpt_j right of t_j
        icpt = icpt0 + np.cumsum(d_icpt)
        right = slope * t + icpt                              # J'(t_j⁺)
        left = right - np.concatenate([wa, wa])[order]        # J'(t_j⁻): less the jump w|a_k|
        j = int(np.searchsorted(right, 0.0))                  # first breakpoint with J'(t_j⁺) ≥ 0
        if j < len(t) and left[j] <= 0.0:
            return float(t[j]), int(order[j])
        if j == 0:
            return -icpt0 / slope0, None
        return -float(icpt[j - 1]) / float(slope[j - 1]), None

    def exact_start(self, q: np.ndarray, lo: np.ndarray, hi: np.ndarray, free: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray] | None:
        """The M = 1 solution (x, y) of the QP: primal z = [ũ, σ] and the rows' multipliers, or
        None where it cannot be had this way (see the module doc). Arguments from :meth:`vectors`.

        With the slacks minimised out, J(ũ) = ½ h ũ² + f ũ + Σ_k φ(|free_k + a_k ũ| − lim_k),
        φ(e) = w (e + c e²) for e > 0: stage limit k holds on ũ ∈ [lb_k, ub_k] and its penalty's
        derivative is −w|a_k| (1 + 2c |a_k| (lb_k − ũ)) below, w|a_k| (1 + 2c |a_k| (ũ − ub_k))
        above. J' is piecewise linear and nondecreasing (it jumps by w|a_k| at each of the 4N
        breakpoints), so sorting them finds where it crosses zero; the hard input rows then
        clip ũ (one variable, convex)."""
        w, c = self.cfg.slack_weight, self.slack_quadratic
        h = float(self.H[0, 0])
        if not h > 0.0:
            return None                                       # no curvature (all weights 0)
        f = float(q[0])
        mid = -(free if self._still_none else free[self._mov]) * self._inv_a
        lb, ub = mid - self._half, mid + self._half
        u, at = self._within_limits(h, f, lb, ub)
        if u is None:
            u, at = self._breakpoint_search(h, f, lb, ub)
        u_lo, u_hi, row_lo, row_hi = -INF, INF, None, None
        for r in (self._row_umax, self._row_du0):            # hard input rows: u_scale ũ ∈ [l, u]
            if r is not None:
                if hi[r] / self.u_scale < u_hi:
                    u_hi, row_hi = hi[r] / self.u_scale, r
                if lo[r] / self.u_scale > u_lo:
                    u_lo, row_lo = lo[r] / self.u_scale, r
        if not u_lo <= u_hi:
            return None                                       # infeasible: OSQP says so
        clip_row = None
        if u > u_hi:
            u, clip_row, at = u_hi, row_hi, None
        elif u < u_lo:
            u, clip_row, at = u_lo, row_lo, None
        # primal: the slacks are the violations; multipliers of the rows that hold them
        N = self.N
        vals = free + self._a * u
        e = np.abs(vals) - self._lim
        k_at = None if at is None else int(self._mov[at % len(self._mov)])
        viol = e > 1e-12 * self._lim
        if k_at is not None:
            viol[k_at] = False
        x, y = self._x_ws, self._y_ws
        y[:] = 0.0
        y[4 * N:6 * N] = -w                                   # σ ≥ 0 rows: active where σ = 0
        g = h * u + f                                         # what the binding row must balance
        if viol.any():
            kv = np.flatnonzero(viol)
            sigma = e[kv]
            side = np.sign(vals[kv])
            rows = np.where(side > 0, self._up[kv], self._dn[kv])
            y[rows] = side * w * (1 + 2 * c * sigma)          # w (1 + 2cσ): the slack's price
            y[self._slack_row[kv]] = 0.0
            g += float(self._a[kv] @ y[rows])
            x[1:] = 0.0
            x[1 + kv] = sigma
        else:
            x[1:] = 0.0
        if clip_row is not None:
            y[clip_row] = -g / self.u_scale
        elif k_at is not None:
            yk = -g / self._a[k_at]
            row = self._up[k_at] if vals[k_at] > 0 else self._dn[k_at]
            upper_side = row == self._up[k_at]
            if abs(yk) > w or (yk != 0.0 and (yk > 0) != upper_side):
                return None                                   # a tie of breakpoints: let OSQP split it
            y[row] = yk
            y[self._slack_row[k_at]] = -(w - abs(yk))
        x[0] = u
        return x, y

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


class SparseQp:
    """The sparse tracking QP, states as variables (see the module doc), set up once."""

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
            P[self._ix(i, 1), self._ix(i, 1)] = 2 * c.q_v   # Q_v (ẋ_i − ṙ_i)²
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
        # Input scaling z = D z~ (see the module doc).
        self.u_scale = 1.0 / max(held_input_gain(self.Ad, self.Bd, N), 1e-12)
        d = np.ones(nz)
        d[self._iu(0):self._iu(0) + M] = self.u_scale
        self._D = d
        Dm = sp.diags(d)
        self._q0 = self._q0 * d
        self.P = sp.triu((Dm @ P.tocsc() @ Dm).tocsc()).tocsc()
        self.A = (Acon.tocsc() @ Dm).tocsc()
        self.solver = _osqp_setup(self.P, self._q0.copy(), self.A, lo.copy(), hi.copy(), osqp_settings)

    # ---- per step ------------------------------------------------------------------------
    def vectors(self, s0: np.ndarray, ref: np.ndarray, u_prev: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, l, u) of the QP for state ``s0``, position reference ``ref`` (N,) and last input."""
        c = self.cfg
        q = self._q0.copy()
        rdot = reference_velocity(ref, c.dt)
        for i in range(self.N):
            q[self._ix(i, 0)] = -2 * c.q_x * ref[i]                # r_m(k+i) of eq. 2.57
            q[self._ix(i, 1)] = -2 * c.q_v * rdot[i]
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
