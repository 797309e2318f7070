"""Obstacles predicted to the tick time (no ROS): the latency-aware part of the planners.

A measured sample of an obstacle is stamped t_s, the time it was taken; the planner acts
on it at its tick time t ≥ t_s (transport, the measurement period and ``latency_s`` in
between). With the obstacle's velocity v [m/s], constant over the gap,

    C(t) = C(t_s) + v τ,    τ = min(max(t − t_s, 0), τ_max)   [s]

τ_max is the planner's ``input_timeout_s`` (an older sample holds the tick anyway, so no
prediction reaches further); a stamp ahead of t (clock skew within the input guard's
tolerance) predicts nothing. Without a velocity the obstacle stays where it was measured.
v is the measured twist of a hand, or hand_tracker's estimate (``planner.use_tracker``:
its Odometry is already predicted to its publish time, so τ is only the transport delay).
The head has no twist (it is static in every scenario) and is used as measured.

The arm axis of dressing carries no twist: :class:`AxisMotion` takes the velocity of each
of its points A, B, C, D from the two newest accepted samples P_{k−1}, P_k (stamps
t_{k−1} < t_k):

    V = (P_k − P_{k−1}) / (t_k − t_{k−1}),  |V_i| ≤ v_max per point,   P(t) = P_k + V τ

V is zero (the axis used as measured) until a second sample arrives and when the two
newest are more than ``max_gap_s`` apart (after a long dropout the difference is no
velocity of now). v_max is the plausibility bound of the inputs (2 m/s): a noisy pair
cannot extrapolate faster than any person moves.

Error of the constant-velocity model, for a point accelerating at a [m/s²]: ½ a τ², plus
a Δt τ / 2 for the axis (the difference is the velocity half a sample interval Δt ago).
The fastest scenarios: the f = 4 rad/s hand, a ≤ A f² = 1.6 m/s²; the dressing arm at
a = 1.5 rad/s, a ≤ 0.6 m · a² ξ_max ≈ 0.35 m/s² at the tip A. At 30 Hz and 50 ms added
latency (τ ≤ 83 ms) that is ≤ 5.5 mm and ≤ 1.7 mm, against the 33 and 20 mm that using
the sample as if it had no age costs at the peak speeds (0.4 and 0.24 m/s).
"""
from __future__ import annotations

import math

import numpy as np

from .feeding_controller import Obstacle
from .vec3 import Vec


def horizon(stamp: float, now: float, max_horizon_s: float) -> float:
    """τ = min(max(now − stamp, 0), max_horizon_s) [s]."""
    tau = now - stamp
    if not tau > 0.0:
        return 0.0
    return tau if tau < max_horizon_s else max_horizon_s


def predict_point(p: Vec, v: Vec | None, tau: float) -> Vec:
    """p + v τ [m] (p itself without a velocity or for τ = 0)."""
    if v is None or tau == 0.0:
        return p
    return (p[0] + v[0] * tau, p[1] + v[1] * tau, p[2] + v[2] * tau)


def predict_obstacle(ob: Obstacle, stamp: float, now: float, max_horizon_s: float) -> Obstacle:
    """The obstacle measured at ``stamp`` [s] moved with its velocity to ``now`` [s]."""
    tau = horizon(stamp, now, max_horizon_s)
    if ob.velocity is None or tau == 0.0:
        return ob
    return Obstacle(predict_point(ob.center, ob.velocity, tau), ob.radius, ob.velocity)


class AxisMotion:
    """The newest accepted arm-axis sample and the velocity of its points (module doc)."""

    __slots__ = ('max_gap_s', 'max_speed', 'points', 'stamp', 'velocity')

    def __init__(self, max_gap_s: float, max_speed_mps: float):
        if not (max_gap_s > 0 and math.isfinite(max_gap_s)):
            raise ValueError(f'max_gap_s must be finite and > 0, got {max_gap_s}')
        if not (max_speed_mps > 0 and math.isfinite(max_speed_mps)):
            raise ValueError(f'max_speed_mps must be finite and > 0, got {max_speed_mps}')
        self.max_gap_s, self.max_speed = float(max_gap_s), float(max_speed_mps)
        self.points: np.ndarray | None = None     # (n, 3) [m], the newest sample
        self.stamp: float | None = None           # [s]
        self.velocity: np.ndarray | None = None   # (n, 3) [m/s], None while unknown

    def add(self, stamp: float, points) -> None:
        """An accepted sample (stamps never go back: the input guard refuses that)."""
        pts = np.array(points, float)
        if self.points is not None and pts.shape == self.points.shape:
            gap = stamp - self.stamp
            if gap <= 1e-9:               # same stamp: newer values, the velocity stays
                self.points = pts
                return
            if gap <= self.max_gap_s:
                v = (pts - self.points) / gap
                speed = np.linalg.norm(v, axis=1, keepdims=True)
                self.velocity = v * np.minimum(1.0, self.max_speed / np.maximum(speed, 1e-12))
            else:
                self.velocity = None
        else:
            self.velocity = None
        self.points, self.stamp = pts, float(stamp)

    def predicted(self, now: float, max_horizon_s: float) -> np.ndarray | None:
        """The axis points at ``now`` [s] (None before any sample)."""
        if self.points is None:
            return None
        tau = horizon(self.stamp, now, max_horizon_s)
        if self.velocity is None or tau == 0.0:
            return self.points
        return self.points + self.velocity * tau
