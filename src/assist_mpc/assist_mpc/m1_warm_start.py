"""The exact warm start of the condensed tracking QP with one free input (M = 1, the thesis's).

With M = 1 the condensed QP (:class:`assist_mpc.tracking_qp.CondensedQp`) has one input ũ
(scaled, u = u_scale ũ [N]) and the 2N slacks of the stage limits k (ẋ_i ≤ v_max [m/s],
|θ_i| ≤ θ_max [rad]). Minimising the slacks out leaves

    J(ũ) = ½ h ũ² + f ũ + Σ_k φ(|free_k + a_k ũ| − lim_k),   φ(e) = w (e + c e²) for e > 0,

with free_k the free response (Φ s₀) of limit k and a_k = Γ_k its ũ-coefficient: a convex,
piecewise-quadratic function of one variable whose derivative is piecewise linear,
nondecreasing and jumps by w|a_k| where limit k starts to be violated. Its minimiser is
found exactly: in the common case every limit can be met and ũ* = −f/h clipped to the
intersection of the stages' intervals (:meth:`M1WarmStart.within_limits`); otherwise by
sorting the 4N breakpoints (:meth:`M1WarmStart.breakpoint_search`); the hard input rows
(|u| ≤ u_max, |u − u_{−1}| ≤ Δu_max) then clip it.

With ũ*, the slacks are the violations and every row's multiplier follows from the KKT
conditions: w (1 + 2cσ) on a violated limit, −(h ũ* + f + …)/a on the binding one,
−(w − |y|) or −w on the σ ≥ 0 rows. That primal–dual pair (x, y) is handed to OSQP as its
warm start; OSQP checks the full QP's residuals (every row, to eps_abs) and decides: an
exact start stops at its first check, a wrong one costs iterations, not the solution.
:meth:`M1WarmStart.start` returns None where no exact start is built this way (no curvature:
all weights 0; a hard input bound contradicting another; a tie of breakpoints);
:func:`m1_warm_start` returns None where no limit depends on the input.
"""
from __future__ import annotations

import numpy as np

INF = np.inf


def m1_warm_start(a: np.ndarray, lim: np.ndarray, up: np.ndarray, dn: np.ndarray, h: float,
                  u_scale: float, w: float, c: float, row_umax: int | None, row_du: int | None,
                  n_var: int, n_rows: int) -> 'M1WarmStart | None':
    """The warm start of a QP with one input, or None where no limit depends on the input.

    ``a`` (2N,): ũ-coefficients of the stage limits (ẋ_1..ẋ_N, θ_1..θ_N); ``lim`` their
    bounds; ``up``/``dn`` the QP rows of each limit's upper and lower side; ``h`` = H[0, 0];
    ``w``, ``c`` the slack penalty; the rows of the hard input bounds (None: absent); the
    QP's variable and row counts."""
    tiny = 1e-12 * max(float(np.max(np.abs(a))), 1e-300)
    still = np.abs(a) <= tiny                                 # a limit that ũ cannot move
    mov = np.flatnonzero(~still)
    if mov.size == 0:
        return None
    return M1WarmStart(a, mov, bool(not still.any()), lim, up, dn, h, u_scale, w, c, row_umax, row_du,
                       n_var, n_rows)


class M1WarmStart:
    """The exact primal–dual solution of the M = 1 condensed QP (see the module doc)."""

    def __init__(self, a, mov, still_none, lim, up, dn, h, u_scale, w, c, row_umax, row_du, n_var, n_rows):
        N = len(a) // 2
        self.N = N
        self.w, self.c, self.h, self.u_scale = float(w), float(c), float(h), float(u_scale)
        self._a, self._mov, self._still_none = a, mov, still_none
        self._lim, self._up, self._dn = lim, up, dn
        self._row_umax, self._row_du = row_umax, row_du
        self._inv_a = 1.0 / a[mov]
        self._half = lim[mov] / np.abs(a[mov])                # half width of stage k's interval in ũ
        self._alpha = 2 * w * c * a[mov] ** 2                 # slope of its penalty's derivative
        self._wa = w * np.abs(a[mov])                         # jump of the derivative at a breakpoint
        idx = np.arange(N)
        self._slack_row = np.concatenate([4 * N + idx, 5 * N + idx])   # σ ≥ 0 row of stage limit k
        self._x_ws = np.zeros(n_var)
        self._y_ws = np.zeros(n_rows)

    def within_limits(self, h: float, f: float, lb: np.ndarray, ub: np.ndarray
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

    def breakpoint_search(self, h: float, f: float, lb: np.ndarray, ub: np.ndarray
                           ) -> tuple[float, int | None]:
        """ũ* where the piecewise-linear, nondecreasing J' crosses zero, by sorting the
        breakpoints (see :meth:`start`); (ũ*, the breakpoint it sits on, if any)."""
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

    def start(self, q: np.ndarray, lo: np.ndarray, hi: np.ndarray, free: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray] | None:
        """The M = 1 solution (x, y) of the QP: primal z = [ũ, σ] and the rows' multipliers, or
        None where it cannot be had this way (see the module doc). Arguments from
        :meth:`assist_mpc.tracking_qp.CondensedQp.vectors`.

        With the slacks minimised out, J(ũ) = ½ h ũ² + f ũ + Σ_k φ(|free_k + a_k ũ| − lim_k),
        φ(e) = w (e + c e²) for e > 0: stage limit k holds on ũ ∈ [lb_k, ub_k] and its penalty's
        derivative is −w|a_k| (1 + 2c |a_k| (lb_k − ũ)) below, w|a_k| (1 + 2c |a_k| (ũ − ub_k))
        above. J' is piecewise linear and nondecreasing (it jumps by w|a_k| at each of the 4N
        breakpoints), so sorting them finds where it crosses zero; the hard input rows then
        clip ũ (one variable, convex)."""
        w, c, h = self.w, self.c, self.h
        if not h > 0.0:
            return None                                       # no curvature (all weights 0)
        f = float(q[0])
        mid = -(free if self._still_none else free[self._mov]) * self._inv_a
        lb, ub = mid - self._half, mid + self._half
        u, at = self.within_limits(h, f, lb, ub)
        if u is None:
            u, at = self.breakpoint_search(h, f, lb, ub)
        u_lo, u_hi, row_lo, row_hi = -INF, INF, None, None
        for r in (self._row_umax, self._row_du):            # hard input rows: u_scale ũ ∈ [l, u]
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
