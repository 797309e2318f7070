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

Error of the constant-velocity model, for a point accelerating at a [m/s²]: ½ a τ².
The fastest scenarios: the f = 4 rad/s hand, a ≤ A f² = 1.6 m/s². At 30 Hz and 50 ms added
latency (τ ≤ 83 ms) that is ≤ 5.5 mm, against the 33 mm that using the sample as if it had
no age costs at the peak speed (0.4 m/s). (The dressing arm axis is predicted by the person
state, :mod:`assist_estimator.person_state`.)
"""
from __future__ import annotations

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
