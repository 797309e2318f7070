"""Dressing controller, thesis eqs. 1.24, 1.33–1.34 (§1.4.3).

    T   = closest point of the arm axis ABCD to the ring centre X (current axis)
    s   = arc length A→T / total length (thesis-notes: eq. 1.24's ‖T − B‖ means this)
    u   = v γ(s) + w β(‖X − T‖)                          (1.33)
    X⁺  = X + u Δt                                       (1.34)

v = unit tangent of the axis at T (towards the shoulder D), w = (T − X)/‖T − X‖,
γ the double smoothed trapezoid (eqs. 1.25–1.27), β the parabola β_2 (eq. 1.29, default;
a = β_max / x_max², x_max = ring radius − arm radius) or the sigmoid β_1 (eq. 1.28).
The loop runs while s < 1. The axis is passed at each step, so a moving arm
(ξ(t) about the shoulder) is followed; as in the thesis the arm's own velocity is not
added to u. (Its motion is fed forward into where the axis is: the node and the sim pass
the axis predicted to the tick time, :mod:`assist_planner.obstacle_prediction`.) Speeds
m/s, lengths m.
"""
from __future__ import annotations

from dataclasses import dataclass

from .arm_axis import ArmAxis, Closest
from .profiles import beta_parabola, beta_sigmoid_attract, gamma_double_trapezoid
from .vec3 import Vec


@dataclass(frozen=True)
class DressingConfig:
    gamma_min: float
    gamma_max: float
    s_a: float
    s_c: float
    s_d: float
    parabola: bool
    beta_max: float
    theta_beta: float
    x_max: float        # ring radius − arm radius [m]: the 0.03 m of eq. 1.29, eq. 1.31

    @classmethod
    def from_params(cls, p) -> 'DressingConfig':
        pl = p.planner
        return cls(pl.gamma_min, pl.gamma_max, pl.s_a, pl.s_c, pl.s_d, pl.beta_profile == 'parabola',
                   pl.beta_max, pl.theta_beta, p.ring.radius - p.arm.radius)

    @property
    def speed_bound(self) -> float:
        """Largest |u| [m/s]: γ_max + β_max."""
        return self.gamma_max + self.beta_max


@dataclass
class DressingInfo:
    s: float
    closest: Closest
    gamma: float
    beta: float


class DressingController:
    def __init__(self, cfg: DressingConfig):
        self.cfg = cfg

    def beta(self, x: float) -> float:
        c = self.cfg
        if c.parabola:
            return beta_parabola(x, c.beta_max, c.x_max)               # β_2, eq. 1.29
        return beta_sigmoid_attract(x, c.beta_max, c.theta_beta)       # β_1, eq. 1.28

    def velocity(self, x: Vec, axis: ArmAxis) -> tuple[Vec, DressingInfo]:
        c = self.cfg
        cl = axis.closest(x)
        s = cl.arc_length / axis.length                 # eq. 1.24 (arc length A→T / length)
        s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
        gam = gamma_double_trapezoid(s, c.gamma_min, c.gamma_max, c.s_a, c.s_c, c.s_d)
        v = cl.tangent
        ux, uy, uz = v[0] * gam, v[1] * gam, v[2] * gam     # v γ(s) of eq. 1.33
        d = cl.distance                                     # x = ‖T − X‖, eq. 1.30
        bet = self.beta(d)
        if d > 0.0:
            k = bet / d                                     # + w β(‖X − T‖) of eq. 1.33
            T = cl.point
            ux += (T[0] - x[0]) * k
            uy += (T[1] - x[1]) * k
            uz += (T[2] - x[2]) * k
        return (ux, uy, uz), DressingInfo(s, cl, gam, bet)

    @staticmethod
    def done(info: DressingInfo) -> bool:
        """The thesis's loop condition 'while s < 1' has ended."""
        return info.s >= 1.0 - 1e-12

    def step(self, x: Vec, axis: ArmAxis, dt: float) -> tuple[Vec, Vec, DressingInfo]:
        u, info = self.velocity(x, axis)
        return (x[0] + u[0] * dt, x[1] + u[1] * dt, x[2] + u[2] * dt), u, info   # eq. 1.34


def axis_distance(x: Vec, axis: ArmAxis) -> float:
    return axis.closest(x).distance


__all__ = ['DressingConfig', 'DressingController', 'DressingInfo', 'axis_distance']
