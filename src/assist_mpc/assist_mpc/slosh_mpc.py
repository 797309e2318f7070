"""Tracking MPC of the glass on OSQP (thesis eqs. 2.55–2.62).

At every step k, with measured state s₀ and a reference r₁..r_N for the glass
position, solve

    min  Σ_{i=1..N} [ Q_x (x_i − r_i)² + Q_θ θ_i² ]  +  Σ_{i=0..N−1} R u_i²
         + Σ_{j=0..M−1} S (u_j − u_{j−1})²  +  Σ_i w (σ_i + σ_i²)        (σ: slacks ≥ 0)
    s.t. s_{i+1} = A_d s_i + B_d u_i         (ZOH model, i = 0..N−1)
         u_i = u_{M−1} for i ≥ M              (control horizon: inputs held after M)
         |ẋ_i| ≤ v_max + σᵛ_i,  |θ_i| ≤ θ_max + σᶿ_i   (soft state constraints)
         |u_j| ≤ u_max,  |u_j − u_{j−1}| ≤ Δu_max        (optional, hard)

Units: x in m, θ in rad, u = F in N. u_{−1} is the input applied at the last step.
The cost sums over the predicted states s_1..s_N (s_0 is fixed by the measurement;
the thesis writes i = 0..N−1, which differs only by that constant term).

The sparse QP (variables z = [s_1..s_N, u_0..u_{M−1}, σᵛ, σᶿ]) is built once;
each step only the vectors q, l, u change (reference, s₀, u_{−1}), and OSQP is
warm-started from the previous solution. The slack penalty is linear plus quadratic (an
exact penalty: below w no violation pays); OSQP's relative tolerance is set to 0 because
||q||∞ = w would otherwise loosen the dual tolerance to w·eps_rel. The input is scaled
so one unit moves x_N by about 1 m (see ``u_scale``). If OSQP returns anything but
``solved``, the step falls back to a safe decelerating input (counted in
``fallbacks``): F = −sign(ẋ)·min(M |ẋ|/Δt, (M + m) a_safe), a_safe = ¼ g tan θ_max
(a steady tilt of atan(¼ tan θ_max) ≈ 0.14 rad, at most twice that while it rings).
The same law holds the glass when the reference is lost (NaN or stale).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import osqp
import scipy.sparse as sp

from .cart_pendulum import CartPendulum, check_sample_time

INF = np.inf


@dataclass(frozen=True)
class MpcSettings:
    """Horizons (steps), weights, limits (SI) and sample time of the MPC."""

    dt: float
    horizon: int = 5                  # N, eq. 2.78
    control_horizon: int = 1          # M, eq. 2.79
    q_x: float = 20.0                 # Q = diag(q_x, q_theta): eq. 2.77, eq. 2.80
    q_theta: float = 1.0
    r: float = 0.0                    # R, eq. 2.75
    s: float = 0.0                    # S, eq. 2.76
    v_max: float = 0.5                # ẋ_max, eq. 2.73
    theta_max: float = 0.5191         # eq. 2.29
    u_max: float | None = None        # eq. 2.61 (None: no input bound, as in the thesis)
    du_max: float | None = None       # eq. 2.62 (None: no bound)
    slack_weight: float = 1e6

    def __post_init__(self) -> None:
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f'dt must be > 0, got {self.dt}')
        if self.horizon < 1 or self.control_horizon < 1:
            raise ValueError('horizon and control_horizon must be >= 1')
        if self.control_horizon > self.horizon:
            raise ValueError(f'control_horizon ({self.control_horizon}) must not exceed '
                             f'horizon ({self.horizon})')
        for name in ('q_x', 'q_theta', 'r', 's'):
            if not getattr(self, name) >= 0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')
        for name in ('v_max', 'theta_max', 'slack_weight'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        for name in ('u_max', 'du_max'):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise ValueError(f'{name} must be > 0 or None, got {v}')

    @classmethod
    def from_params(cls, p, model: CartPendulum, **over) -> 'MpcSettings':
        m = p.mpc
        kw = dict(dt=p.dt, horizon=m.horizon, control_horizon=m.control_horizon, q_x=m.q_x,
                  q_theta=m.q_theta, r=m.r, s=m.s, v_max=m.v_max, theta_max=model.theta_max,
                  u_max=m.u_max, du_max=m.du_max, slack_weight=m.slack_weight)
        kw.update(over)
        return cls(**kw)


@dataclass
class MpcStep:
    """Result of one MPC step: the input to apply and solver statistics."""

    u: float                      # N
    status: str
    solved: bool                  # False: the fallback input was applied
    solve_time_s: float           # OSQP's own solve time
    iterations: int
    predicted: np.ndarray         # (N, 4) predicted states (nan on fallback)
    slack_max: float = 0.0        # largest constraint violation the solver accepted


@dataclass
class SloshMpc:
    """The sparse tracking QP for one axis, built once (see module doc)."""

    model: CartPendulum
    cfg: MpcSettings
    osqp_settings: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_sample_time(self.model, self.cfg.dt)
        self.Ad, self.Bd, _, _ = self.model.discrete(self.cfg.dt)
        self.a_safe = 0.25 * self.model.g * math.tan(self.cfg.theta_max)
        self.fallbacks = 0
        self.steps = 0
        self.u_prev = 0.0
        self.slack_quadratic = float(self.osqp_settings.pop('slack_quadratic', 1.0))
        self._build()

    # ---- layout --------------------------------------------------------------------------
    @property
    def n_var(self) -> int:
        N, M = self.cfg.horizon, self.cfg.control_horizon
        return 4 * N + M + 2 * N

    def _ix(self, i: int, j: int) -> int:      # state j of predicted s_{i+1}
        return 4 * i + j

    def _iu(self, j: int) -> int:
        return 4 * self.cfg.horizon + j

    def _isv(self, i: int) -> int:
        return 4 * self.cfg.horizon + self.cfg.control_horizon + i

    def _ist(self, i: int) -> int:
        return 5 * self.cfg.horizon + self.cfg.control_horizon + i

    def _build(self) -> None:
        c = self.cfg
        N, M = c.horizon, c.control_horizon
        nz = self.n_var
        w = c.slack_weight
        # -- cost ---------------------------------------------------------------------------
        P = sp.lil_matrix((nz, nz))
        q = np.zeros(nz)
        for i in range(N):
            P[self._ix(i, 0), self._ix(i, 0)] = 2 * c.q_x         # J of eq. 2.57: Q_x (x_i − r_i)²
            P[self._ix(i, 2), self._ix(i, 2)] = 2 * c.q_theta     # Q_θ θ_i²: θ_ref = 0, eq. 2.71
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
        self._n_dyn = 4 * N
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
        # Input scaling z = D z~: one unit of the scaled input moves the predicted x_N by
        # about 1 m, so OSQP's termination tolerances mean the same at every sample time
        # (at small dt, 1 N moves x_N by ~1e-3 m and OSQP would stop at u ~ 0).
        held = sum(np.linalg.matrix_power(self.Ad, k) @ self.Bd for k in range(N))
        self.u_scale = 1.0 / max(abs(float(held[0, 0])), 1e-12)
        d = np.ones(nz)
        d[self._iu(0):self._iu(0) + M] = self.u_scale
        self._D = d
        Dm = sp.diags(d)
        self._q0 = self._q0 * d
        self.P = sp.triu((Dm @ P.tocsc() @ Dm).tocsc()).tocsc()
        self.A = (Acon.tocsc() @ Dm).tocsc()
        settings = dict(verbose=False, warm_starting=True, polishing=False, eps_abs=1e-4,
                        eps_rel=0.0, max_iter=10000, check_termination=10, adaptive_rho=True,
                        adaptive_rho_interval=100)  # fixed: the default (0) derives it from the measured setup time, so iterations (and fallbacks) varied with machine load
        settings.update(self.osqp_settings)
        self.solver = osqp.OSQP()
        self.solver.setup(self.P, self._q0.copy(), self.A, lo.copy(), hi.copy(), **settings)

    # ---- per step ------------------------------------------------------------------------
    def vectors(self, s0: np.ndarray, ref: np.ndarray, u_prev: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, l, u) of the QP for state ``s0``, position reference ``ref`` (N,) and last input."""
        c = self.cfg
        q = self._q0.copy()
        for i in range(c.horizon):
            q[self._ix(i, 0)] = -2 * c.q_x * ref[i]                # r_m(k+i) of eq. 2.57
        q[self._iu(0)] += -2 * c.s * u_prev * self.u_scale
        lo, hi = self._l0.copy(), self._u0.copy()
        b0 = self.Ad @ s0
        lo[0:4] = b0
        hi[0:4] = b0
        if self._row_du0 is not None:
            lo[self._row_du0] = u_prev - c.du_max
            hi[self._row_du0] = u_prev + c.du_max
        return q, lo, hi

    def safe_input(self, s0: np.ndarray) -> float:
        """Decelerate to rest: F = −sign(ẋ)·min(M |ẋ|/Δt, (M + m) a_safe) [N].

        Far from rest the glass and its water decelerate together at a_safe ((M + m) a_safe);
        near rest the step that cancels ẋ within Δt is M |ẋ|/Δt, because within one step the
        glass answers a force alone (ẍ = F/M, B[1] = 1/M). With (M + m) there it overshot
        by (M + m)/M and chattered at ±(M + m) a_safe instead of coming to rest."""
        v = float(s0[1])
        if not math.isfinite(v):
            return 0.0
        F = -math.copysign(min(self.model.M * abs(v) / self.cfg.dt,
                               (self.model.M + self.model.m) * self.a_safe), v)
        if self.cfg.u_max is not None:
            F = float(np.clip(F, -self.cfg.u_max, self.cfg.u_max))
        return F

    def step(self, s0: np.ndarray, ref: np.ndarray) -> MpcStep:
        """One MPC step from state ``s0`` = [x, ẋ, θ, θ̇] with reference ``ref`` (N,) [m]."""
        N = self.cfg.horizon
        s0 = np.asarray(s0, float)
        ref = np.broadcast_to(np.asarray(ref, float), (N,))
        self.steps += 1
        if not (np.all(np.isfinite(s0)) and np.all(np.isfinite(ref))):
            self.fallbacks += 1
            u = self.safe_input(s0) if np.isfinite(s0[1]) else 0.0
            self.u_prev = u
            return MpcStep(u, 'non-finite input', False, 0.0, 0, np.full((N, 4), np.nan))
        q, lo, hi = self.vectors(s0, ref, self.u_prev)
        self.solver.update(q=q, l=lo, u=hi)
        t0 = time.perf_counter()
        res = self.solver.solve(raise_error=False)      # eq. 2.58: min J over u_0..u_{M−1}
        wall = time.perf_counter() - t0
        info = res.info
        solve_time = float(getattr(info, 'solve_time', wall) or wall)
        ok = info.status_val == osqp.SolverStatus.OSQP_SOLVED
        if ok:
            z = res.x
            u = float(z[self._iu(0)]) * self.u_scale
            pred = z[:4 * N].reshape(N, 4)
            slack = float(max(z[self._isv(0):self._isv(0) + 2 * N].max(), 0.0))
        else:
            self.fallbacks += 1
            u = self.safe_input(s0)
            pred = np.full((N, 4), np.nan)
            slack = math.nan
        self.u_prev = u
        return MpcStep(u, str(info.status), ok, solve_time, int(info.iter), pred, slack)


# ---- references ---------------------------------------------------------------------------
def reference_horizon(mode: str, z: float, v: float, age_s: float, dt: float, N: int) -> np.ndarray:
    """Position reference r_1..r_N [m] from the latest measurement z (taken ``age_s`` ago).

    ``hold`` (thesis): r_i = z, x_ref(k) = z_k of eq. 2.70. ``predicted``: r_i = z + v (age + i Δt),
    v the measured (or estimated) hand velocity [m/s].
    """
    if mode == 'hold':
        return np.full(N, float(z))
    if mode == 'predicted':
        return float(z) + float(v) * (age_s + dt * np.arange(1, N + 1))
    raise ValueError(f"reference mode must be 'hold' or 'predicted', got {mode!r}")


def stop_reference(s0: np.ndarray, a_safe: float) -> float:
    """Where to hold when the reference is lost: the stopping point x + ẋ|ẋ| / (2 a_safe) [m],
    so the MPC brings the glass to rest within its constraints instead of reversing.
    Compute it once, when the reference is lost, and hold it (recomputing it every step
    from the moving state would chase a target that keeps moving ahead)."""
    x, v = float(s0[0]), float(s0[1])
    return x + v * abs(v) / (2.0 * a_safe)


# ---- planar carrying ------------------------------------------------------------------------
class PlanarSloshMpc:
    """The same controller on x and y at once (the thesis's superposition of orthogonal
    coordinates). Each axis limits its slosh angle to θ_max/√2, so the combined surface tilt
    √(θ_x² + θ_y²) stays below θ_max (a box inside the spill circle)."""

    def __init__(self, model: CartPendulum, cfg: MpcSettings, osqp_settings: dict | None = None):
        import dataclasses
        axis_cfg = dataclasses.replace(cfg, theta_max=cfg.theta_max / math.sqrt(2.0),
                                       v_max=cfg.v_max / math.sqrt(2.0))
        self.axes = (SloshMpc(model, axis_cfg, dict(osqp_settings or {})),
                     SloshMpc(model, axis_cfg, dict(osqp_settings or {})))

    def step(self, s_xy: np.ndarray, ref_xy: np.ndarray) -> tuple[np.ndarray, list[MpcStep]]:
        """``s_xy`` (2, 4) states of the x and y axes, ``ref_xy`` (2, N) → (F_xy (2,), steps)."""
        steps = [mpc.step(s, r) for mpc, s, r in zip(self.axes, s_xy, ref_xy)]
        return np.array([st.u for st in steps]), steps
