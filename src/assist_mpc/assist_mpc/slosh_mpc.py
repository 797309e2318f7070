"""Tracking MPC of the glass on OSQP (thesis eqs. 2.55–2.62).

At every step k, with measured state s₀ and a reference r₁..r_N for the glass position,
:class:`SloshMpc` solves the tracking QP of :mod:`assist_mpc.tracking_qp` (the cost J of
eq. 2.57 over the N predicted states, M free inputs held after M, soft |ẋ| ≤ v_max and
|θ| ≤ θ_max with an exact slack penalty, optional hard |u| ≤ u_max, |Δu| ≤ Δu_max) and applies
the first input. Units: x in m, θ in rad, u = F in N; u_{−1} (``u_prev``) is the input applied
at the last step.

The QP is condensed over the inputs (states eliminated), set up once; each step changes only
its vectors, and OSQP is warm-started (with M = 1 from the exact minimiser over the one input,
which OSQP accepts at its first iteration; see :mod:`assist_mpc.tracking_qp` and
:mod:`assist_mpc.m1_warm_start`).

If OSQP returns anything but ``solved``, the step falls back to a safe decelerating input
(counted in ``fallbacks``): F = −sign(ẋ)·min(M |ẋ|/Δt, (M + m) a_safe),
a_safe = ¼ g tan θ_max (a steady tilt of atan(¼ tan θ_max) ≈ 0.14 rad, at most twice that while
it rings). The same law holds the glass when the reference is lost (NaN or stale).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .cart_pendulum import CartPendulum, check_sample_time
from .tracking_qp import CondensedQp


@dataclass(frozen=True)
class MpcSettings:
    """Horizons (steps), weights, limits (SI) and sample time of the MPC."""

    dt: float
    horizon: int = 5                  # N, eq. 2.78
    control_horizon: int = 1          # M, eq. 2.79
    q_x: float = 20.0                 # Q = diag(q_x, q_theta): eq. 2.77, eq. 2.80
    q_theta: float = 1.0
    q_v: float = 0.0                  # velocity error (ẋ_i − ṙ_i)² weight; 0: the thesis's Q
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
        for name in ('q_x', 'q_theta', 'q_v', 'r', 's'):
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
                  q_theta=m.q_theta, q_v=m.q_v, r=m.r, s=m.s, v_max=m.v_max, theta_max=model.theta_max,
                  u_max=m.u_max, du_max=m.du_max, slack_weight=m.slack_weight)
        kw.update(over)
        return cls(**kw)


@dataclass
class MpcStep:
    """Result of one MPC step: the input to apply and solver statistics."""

    u: float                      # N
    status: str
    solved: bool                  # False: the fallback input was applied
    solve_time_s: float           # OSQP's own solve time (+ its warm start, condensed form)
    iterations: int
    predicted: np.ndarray         # (N, 4) predicted states (nan on fallback)
    slack_max: float = 0.0        # largest constraint violation the solver accepted
    inputs: np.ndarray | None = None   # (M,) the planned u_0..u_{M−1} [N] (None on fallback)


@dataclass
class SloshMpc:
    """The tracking MPC for one axis: the QP set up once (see the module doc)."""

    model: CartPendulum
    cfg: MpcSettings
    osqp_settings: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_sample_time(self.model, self.cfg.dt)
        self.Ad, self.Bd, _, _ = self.model.discrete(self.cfg.dt)   # eq. 2.55
        self.a_safe = 0.25 * self.model.g * math.tan(self.cfg.theta_max)
        self.fallbacks = 0
        self.steps = 0
        self.u_prev = 0.0
        settings = dict(self.osqp_settings)
        self.slack_quadratic = float(settings.pop('slack_quadratic', 1.0))
        self.qp = CondensedQp(self.Ad, self.Bd, self.cfg, settings, slack_quadratic=self.slack_quadratic)

    @property
    def u_scale(self) -> float:
        """Newtons per unit of the QP's scaled input (see :mod:`assist_mpc.tracking_qp`)."""
        return self.qp.u_scale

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
        sol = self.qp.solve(s0, ref, self.u_prev)            # eq. 2.58: min J over u_0..u_{M−1}
        if sol.solved:
            u = float(sol.inputs[0])
            pred, inputs = sol.predicted, sol.inputs
        else:
            self.fallbacks += 1
            u = self.safe_input(s0)
            pred, inputs = np.full((N, 4), np.nan), None
        self.u_prev = u
        return MpcStep(u, sol.status, sol.solved, sol.solve_time_s, sol.iterations, pred,
                       sol.slack_max, inputs)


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
