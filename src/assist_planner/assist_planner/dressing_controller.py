"""Dressing controller, thesis eqs. 1.24, 1.33–1.34 (§1.4.3).

    T   = closest point of the arm axis ABCD to the ring centre X (current axis)
    s   = arc length A→T / total length (thesis-notes: eq. 1.24's ‖T − B‖ means this)
    u   = v γ(s) + w β(‖X − T‖)                          (1.33)
    X⁺  = X + u Δt                                       (1.34)

v = unit tangent of the axis at T (towards the shoulder D), w = (T − X)/‖T − X‖,
γ the double smoothed trapezoid (eqs. 1.25–1.27), β the parabola β_2 (eq. 1.29, default;
a = β_max / x_max², x_max = ring radius − arm radius) or the sigmoid β_1 (eq. 1.28).
The loop runs while s < 1. The axis is passed at each step, so a moving arm
(ξ(t) about the shoulder) is followed. Speeds m/s, lengths m.

Beyond the thesis (each a parameter; all off is the thesis's loop exactly):

- ``feed_forward`` (``planner.feed_forward_arm``): the velocity of the arm's own material
  point at T is added, u = V_T + v γ(s) + w β(‖X − T‖). V_T is interpolated along the
  piece of T from the velocities of its end points (exact on the straight pieces for a
  rigid motion, linear in φ on the elbow arc). Without it the ring only follows the arm
  through β, which must then grow with the arm's speed: β reaches β_max = 0.2 m/s only at
  ‖X − T‖ = x_max, where the ring touches the arm, and the tip of a forearm swung at
  a = 2 rad/s moves at 0.6 m · 15° · a ≈ 0.31 m/s.
- ``axis_gain`` k_a [1/s] (``planner.axis_gain``): a linear pull k_a (T − X)⊥ on top of β, the
  part of T − X across the tangent (towards the axis, never along it: beyond D it leaves the
  end's balance of γ_min and β alone). β₂ is
  quadratic in ‖X − T‖, weak near the axis; before the arm's velocity is known (the first
  samples of a swing) or when its estimate is off, the ring then lags the axis by only
  ‖V_T − V̂_T‖ / k_a (2 cm at 0.3 m/s for k_a = 15 1/s) instead of until β catches up at the gap's edge.
  For a step of Δt the pull is capped so that one Euler step never carries X across the axis:
  (β/‖X − T‖ + k_a) Δt ≤ 1.
- ``end_margin_sigma`` k: the task ends when X has passed the shoulder D along the upper
  arm by m = min(k σ_D, m_max), (X − D)·u₂ ≥ m, with σ_D [m] the standard deviation of the
  planner's estimate of D (the person-state filter's posterior, 0 on the truth). The
  thesis's end (s reaches 1: X's projection reaches D, m = 0) stops short of the true
  shoulder by the estimate's error whenever D is seen too near. m_max is half the
  equilibrium overshoot d_eq beyond D where γ_min along the tangent balances β's pull back
  (β(d_eq) = γ_min; for β_2: d_eq = x_max √(γ_min/β_max) = 6.7 mm with the thesis's values),
  so the end stays reachable.
- ``confidence_sigma`` k_c (``planner.confidence_sigma``): the estimate of the axis is only
  as good as its standard deviation, and acting on its noise moves the ring away from the
  true axis as readily as towards it. With σ_T [m] the per-coordinate standard deviation of
  T as estimated and predicted to the tick (interpolated along T's piece from A, B, C, D's;
  the prediction's part τ² P_vv dominates while a track is young: the velocity of two noisy
  samples carried over the latency), the corrections act on the part of the distance beyond
  it, d_c = max(‖X − T‖ − k_c σ_T, 0): β(d_c), and the pull scaled by d_c / ‖X − T‖; the
  fed-forward V_T is shrunk by k_c of its own spread, V_T · max(0, 1 − k_c √3 σ_V / ‖V_T‖)
  (σ_V [m/s] per coordinate, √3 σ_V the spread of its norm). γ along the tangent is left
  alone. So the ring follows the axis as fast as it is known: at a track's start (the second
  sample's velocity is the difference of two noisy samples, √2 σ / Δt per coordinate) the
  ring waits for the next samples instead of leaping up to 1 m/s at a predicted axis several
  centimetres off, and on a converged track (σ_T of a millimetre or two) the loop is the
  one above. k_c = 0: the estimate as if exact.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import vec3
from .arm_axis import ArmAxis, Closest
from .profiles import beta_parabola, beta_sigmoid_attract, gamma_double_trapezoid
from .vec3 import Vec

SQRT3 = math.sqrt(3.0)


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
    feed_forward: bool = False      # + V_T, the arm's velocity at T (module doc)
    axis_gain: float = 0.0          # k [1/s] of the linear pull k (T − X) (module doc)
    end_margin_sigma: float = 0.0   # k of the end margin m = min(k σ_D, m_max) (module doc)
    confidence_sigma: float = 0.0   # k_c of the confidence dead zone and shrinkage (module doc)

    @classmethod
    def from_params(cls, p) -> 'DressingConfig':
        pl = p.planner
        return cls(pl.gamma_min, pl.gamma_max, pl.s_a, pl.s_c, pl.s_d, pl.beta_profile == 'parabola',
                   pl.beta_max, pl.theta_beta, p.ring.radius - p.arm.radius, pl.feed_forward_arm,
                   pl.axis_gain, pl.end_margin_sigma, pl.confidence_sigma)

    @property
    def speed_bound(self) -> float:
        """Largest |u| [m/s] of the fields: γ_max + β_max (+ the arm's speed with feed_forward)."""
        return self.gamma_max + self.beta_max

    @property
    def overshoot_eq_m(self) -> float:
        """d_eq [m]: the distance beyond D where γ_min balances β (module doc)."""
        if self.parabola:
            return self.x_max * math.sqrt(self.gamma_min / self.beta_max)
        # β_1(d) = β_max − β_bump(d) = γ_min: solve the bump for d
        e = 1.0 - self.gamma_min / self.beta_max            # 4 w/(1+w)² = e, w = exp(−θ d)
        w = (2.0 - e - 2.0 * math.sqrt(1.0 - e)) / e
        return -math.log(w) / self.theta_beta

    def end_margin(self, sigma_d: float) -> float:
        """m = min(k σ_D, d_eq / 2) [m]."""
        return min(self.end_margin_sigma * max(sigma_d, 0.0), 0.5 * self.overshoot_eq_m)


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

    def velocity(self, x: Vec, axis: ArmAxis, axis_velocity=None, dt: float = 0.0,
                 uncertainty=None) -> tuple[Vec, DressingInfo]:
        """u of eq. 1.33 at X for ``axis``; with ``feed_forward`` and ``axis_velocity`` (the
        (4, 3) velocities of A, B, C, D [m/s]) plus the arm's velocity at T; ``dt`` [s], the
        step u will be integrated over, caps the axis pull (module doc; 0: no cap);
        ``uncertainty``: (position std (4,) [m], velocity std (4,) [m/s]) of A, B, C, D per
        coordinate, for the confidence terms (module doc; None: known exactly)."""
        c = self.cfg
        cl = axis.closest(x)
        sig_p = sig_v = 0.0
        if c.confidence_sigma > 0.0 and uncertainty is not None:
            lo, f = _piece(axis, cl.arc_length)
            ps, vs = uncertainty
            sig_p = c.confidence_sigma * (ps[lo] + f * (ps[lo + 1] - ps[lo]))
            sig_v = c.confidence_sigma * SQRT3 * (vs[lo] + f * (vs[lo + 1] - vs[lo]))
        s = cl.arc_length / axis.length                 # eq. 1.24 (arc length A→T / length)
        s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
        gam = gamma_double_trapezoid(s, c.gamma_min, c.gamma_max, c.s_a, c.s_c, c.s_d)
        v = cl.tangent
        ux, uy, uz = v[0] * gam, v[1] * gam, v[2] * gam     # v γ(s) of eq. 1.33
        d = cl.distance                                     # x = ‖T − X‖, eq. 1.30
        d_c = d - sig_p if d > sig_p else 0.0               # the part of d beyond the axis's uncertainty
        bet = self.beta(d_c)
        if d > 0.0:
            k = bet / d                                     # + w β(‖X − T‖) of eq. 1.33
            T = cl.point
            rx, ry, rz = T[0] - x[0], T[1] - x[1], T[2] - x[2]
            ux += rx * k
            uy += ry * k
            uz += rz * k
            if c.axis_gain > 0.0:                           # + k_a (T − X)⊥, never past the axis
                ka = c.axis_gain if dt <= 0.0 else min(c.axis_gain, max(1.0 / dt - k, 0.0))
                ka *= d_c / d
                along = rx * v[0] + ry * v[1] + rz * v[2]
                ux += ka * (rx - along * v[0])
                uy += ka * (ry - along * v[1])
                uz += ka * (rz - along * v[2])
        if c.feed_forward and axis_velocity is not None:
            vt = velocity_at(axis, cl.arc_length, axis_velocity)
            if sig_v > 0.0:                                 # shrunk by its uncertainty
                n = math.sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2])
                g = 1.0 - sig_v / n if n > sig_v else 0.0
                vt = (vt[0] * g, vt[1] * g, vt[2] * g)
            ux, uy, uz = ux + vt[0], uy + vt[1], uz + vt[2]
        return (ux, uy, uz), DressingInfo(s, cl, gam, bet)

    def done(self, info: DressingInfo, x: Vec | None = None, axis: ArmAxis | None = None,
             sigma_d: float = 0.0) -> bool:
        """The task has ended: s reached 1 (the thesis's 'while s < 1'), and with an end
        margin m > 0 X has passed D along the upper arm by m (module doc)."""
        if info.s < 1.0 - 1e-12:
            return False
        m = self.cfg.end_margin(sigma_d)
        if m <= 0.0 or x is None or axis is None:
            return True
        return vec3.dot(vec3.sub(x, axis.D), axis.u2) >= m

    def step(self, x: Vec, axis: ArmAxis, dt: float, axis_velocity=None,
             uncertainty=None) -> tuple[Vec, Vec, DressingInfo]:
        u, info = self.velocity(x, axis, axis_velocity, dt, uncertainty)
        return (x[0] + u[0] * dt, x[1] + u[1] * dt, x[2] + u[2] * dt), u, info   # eq. 1.34


def velocity_at(axis: ArmAxis, arc_length: float, point_velocity) -> Vec:
    """Velocity [m/s] of the arm's material point at ``arc_length`` [m] from A, from the
    velocities (4, 3) of A, B, C, D: interpolated along its piece (module doc)."""
    v = point_velocity
    lo, f = _piece(axis, arc_length)
    a, b = v[lo], v[lo + 1]
    return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]))


def _piece(axis: ArmAxis, s_len: float) -> tuple[int, float]:
    """(index of the piece's first key point, fraction along the piece) of arc length s_len."""
    if s_len <= axis.l1:
        return 0, (s_len / axis.l1 if axis.l1 > 0.0 else 0.0)
    if s_len <= axis.l1 + axis.l2:
        return 1, ((s_len - axis.l1) / axis.l2 if axis.l2 > 0.0 else 0.0)
    return 2, min((s_len - axis.l1 - axis.l2) / axis.l3, 1.0)


def axis_distance(x: Vec, axis: ArmAxis) -> float:
    return axis.closest(x).distance


__all__ = ['DressingConfig', 'DressingController', 'DressingInfo', 'axis_distance', 'velocity_at']
