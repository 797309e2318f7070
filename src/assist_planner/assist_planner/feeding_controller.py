"""Feeding controller, thesis eqs. 1.4, 1.21–1.22 (§1.3.3), with the escape loop of §1.2.1.

    s   = (‖A − B‖ − ‖X − B‖) / ‖A − B‖, clamped to [0, 1]                    (1.4)
    u   = v γ(s) + Σ_hands w_j β(‖X − C_j‖ − R_hand) + q ε(‖X − C_head‖ − R_head)  (1.21)
          [+ u_esc, eqs. 1.9–1.10, see :mod:`escape_loop`]
    X⁺  = X + u Δt                                                          (1.22)

v = (B − X)/‖B − X‖, w_j = (X − C_j)/‖X − C_j‖, q = (X − C_head)/‖X − C_head‖; speeds in
m/s, positions in m, Δt in s. Obstacles are passed at every step (positions and, when
known, velocities), so the same code serves static and moving hands, the simulation
and the live node.

Discrete-time safety (not in the thesis, which relies on ε → ∞): ε is capped at
``eps_cap`` (the design rule requires eps_cap > γ_max + Σβ_max), and one Euler step never
moves X by more than ``head_step_fraction`` of its current clearance from the head
surface, so X cannot jump into the head however large Δt is.

Thesis values come from config/tasks/feeding.yaml through :meth:`FeedingConfig.from_params`:
``planner.beta_max`` max_β = 0.2 m/s (eq. 1.14), ``planner.theta_beta`` θ_β = 44 1/m
(eq. 1.15), ``planner.w_eps`` W_ε = 200000 (eq. 1.18).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from . import vec3
from .escape_loop import EscapeLoop, escape_direction
from .profiles import beta_bump, epsilon, gamma_trapezoid
from .vec3 import Vec


@dataclass(frozen=True)
class Obstacle:
    """A sphere X must keep out of (a hand, the head): centre [m], radius [m], velocity
    [m/s] (None when unknown). (Not :class:`assist_common.params.base.Sphere`, the
    parameter model: this is the obstacle as measured at one step.)"""

    center: Vec
    radius: float
    velocity: Vec | None = None


@dataclass(frozen=True)
class FeedingConfig:
    start: Vec
    goal: Vec
    tolerance_m: float          # b [m]
    gamma_min: float
    gamma_max: float
    s_a: float
    s_c: float
    beta_max: float
    theta_beta: float
    w_eps: float
    eps_cap: float
    escape_r: float
    escape_wait_s: float        # escape_k · escape_ref_dt [s]
    escape_speed: float         # escape_gain · γ_max
    escape_max_s: float
    head_step_fraction: float

    @classmethod
    def from_params(cls, p) -> 'FeedingConfig':
        """From :class:`assist_common.params.feeding.FeedingParams`."""
        pl = p.planner
        return cls(vec3.as_vec(p.path.start), vec3.as_vec(p.path.goal), p.path.tolerance_m,
                   pl.gamma_min, pl.gamma_max, pl.s_a, pl.s_c, pl.beta_max, pl.theta_beta,
                   pl.w_eps, pl.eps_cap, pl.escape_r, pl.escape_k * pl.escape_ref_dt,
                   pl.escape_gain * pl.gamma_max, pl.escape_max_s, pl.head_step_fraction)

    def speed_bound(self, n_hands: int) -> float:
        """Largest |u| the controller can command [m/s]: γ_max + n β_max + ε_cap + escape
        (n β_max is the worst case of eq. 1.17: n hands pushing the same way)."""
        return self.gamma_max + n_hands * self.beta_max + self.eps_cap + self.escape_speed


@dataclass
class StepInfo:
    s: float
    gamma: float
    betas: tuple[float, ...]
    eps: float
    field_speed: float
    escaping: bool
    limited: bool


class FeedingController:
    """Stateful only through the escape loop and the last step's speed."""

    def __init__(self, cfg: FeedingConfig):
        self.cfg = cfg
        self.ab = vec3.norm(vec3.sub(cfg.start, cfg.goal))
        self.escape = EscapeLoop(cfg.escape_r * cfg.gamma_min, cfg.escape_wait_s, cfg.gamma_min,
                                 cfg.escape_speed, cfg.escape_max_s)
        self.last_speed = math.inf

    def reset(self) -> None:
        self.escape.reset()
        self.last_speed = math.inf

    def progress(self, x: Vec) -> float:
        """s of eq. 1.4, clamped to [0, 1]."""
        s = (self.ab - vec3.norm(vec3.sub(x, self.cfg.goal))) / self.ab
        return 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)

    def distance_to_goal(self, x: Vec) -> float:
        return vec3.norm(vec3.sub(self.cfg.goal, x))

    def reached(self, x: Vec) -> bool:
        return self.distance_to_goal(x) <= self.cfg.tolerance_m

    def fields(self, x: Vec, hands: Sequence[Obstacle], head: Obstacle) -> tuple[Vec, StepInfo]:
        """u of eq. 1.21 (eq. 1.7 with two hands and the head) without the escape term [m/s]."""
        c = self.cfg
        gx, gy, gz = c.goal
        bx, by, bz = gx - x[0], gy - x[1], gz - x[2]
        db = math.sqrt(bx * bx + by * by + bz * bz)
        s = (self.ab - db) / self.ab                        # eq. 1.4
        s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
        gam = gamma_trapezoid(s, c.gamma_min, c.gamma_max, c.s_a, c.s_c)
        if db > 0.0:
            k = gam / db
            ux, uy, uz = bx * k, by * k, bz * k             # v γ(s), v of eq. 1.12
        else:
            ux = uy = uz = 0.0
        betas = []
        for h in hands:
            hx, hy, hz = x[0] - h.center[0], x[1] - h.center[1], x[2] - h.center[2]
            d = math.sqrt(hx * hx + hy * hy + hz * hz)
            beta = beta_bump(max(d - h.radius, 0.0), c.beta_max, c.theta_beta)   # β(‖X − C‖ − R_hand), eq. 1.21
            betas.append(beta)
            if d > 0.0:
                k = beta / d                                # w β, w of eq. 1.13
                ux += hx * k
                uy += hy * k
                uz += hz * k
        qx, qy, qz = x[0] - head.center[0], x[1] - head.center[1], x[2] - head.center[2]
        dq = math.sqrt(qx * qx + qy * qy + qz * qz)
        eps = epsilon(dq - head.radius, c.w_eps, c.eps_cap)    # ε(‖X − C_head‖ − R_head), eq. 1.21
        if dq > 0.0:
            k = eps / dq                                    # q ε, q of eq. 1.16
            ux += qx * k
            uy += qy * k
            uz += qz * k
        speed = math.sqrt(ux * ux + uy * uy + uz * uz)
        return (ux, uy, uz), StepInfo(s, gam, tuple(betas), eps, speed, False, False)

    def velocity(self, x: Vec, hands: Sequence[Obstacle], head: Obstacle, dt: float) -> tuple[Vec, StepInfo]:
        """The commanded velocity u [m/s] for a step of ``dt`` [s] from X (advances the
        escape loop's timers by dt)."""
        u, info = self.fields(x, hands, head)
        c = self.cfg

        def direction() -> Vec:
            if not hands:
                return escape_direction(x, c.start, c.goal)
            j = max(range(len(hands)), key=lambda i: info.betas[i])
            return escape_direction(x, hands[j].center, c.goal, hands[j].velocity)

        esc = self.escape.update(self.last_speed, info.field_speed, dt, direction)
        if self.escape.active:
            u = vec3.add(u, esc)                            # + u_esc of eq. 1.10
            info.escaping = True
        # one step never covers more than a fraction of the clearance from the head
        step = vec3.norm(u) * dt
        clear = vec3.norm(vec3.sub(x, head.center)) - head.radius
        if clear > 0.0 and step > c.head_step_fraction * clear:
            u = vec3.scale(u, c.head_step_fraction * clear / step)
            info.limited = True
        self.last_speed = vec3.norm(u)
        return u, info

    def step(self, x: Vec, hands: Sequence[Obstacle], head: Obstacle, dt: float) -> tuple[Vec, Vec, StepInfo]:
        """One Euler step (eq. 1.22; eq. 1.8 in general): returns (X⁺, u, info)."""
        u, info = self.velocity(x, hands, head, dt)
        return (x[0] + u[0] * dt, x[1] + u[1] * dt, x[2] + u[2] * dt), u, info
