"""What a glass filled to a given level may do: acceleration, speed and horizon that keep
the water below the rim, and whether a move fits in the time limit with them.

The water's surface is the pendulum of :mod:`assist_mpc.cart_pendulum` (length l = the
water column, spill angle θ_s = atan((h − l)/(D/2)), eq. 2.29). Carried at a steady
acceleration a, the surface settles at

    tan θ = a / g                                                   (steady state)

so g·tan θ_s is the largest acceleration the glass can ever hold. A change of acceleration
excites the slosh mode ω_n = √((M + m) g / (M l)) on top: a step of acceleration rings to
twice the steady tilt, and the rings of successive steps add. The MPC (N = 5 steps of 10 ms,
one held input) sees 50 ms ahead, a quarter of the slosh period T_s = 2π/ω_n ≈ 0.42 s, so it
brakes a moving glass about T_s/2 late: where the reference decelerates at a, the glass runs
on by about a (T_s/2)² (measured on the eval's scenes: 1.3 cm p95 at 0.3 m/s², 2.7 cm at
0.5 m/s², 3.4 cm at 1.7 m/s²). The limits therefore are

    a_max = min(κ g tan θ_s,  e_o / (T_s/2)²)     [m/s²]   κ = ``margin`` (0.5), e_o = ``overshoot_m``
    v_max = ``speed_share`` · v_MPC                [m/s]    inside the MPC's soft speed limit
    T_s   = 2π / ω_n                               [s]      the reference is averaged over it

the first term keeps the steady tilt at atan(κ tan θ_s) ≈ κ θ_s with the other half for the
tracking transients, the second keeps the overshoot near e_o. With the thesis's weights the
braking also excites the closed loop's low mode (about 1 Hz): the glass swings up to 2e_o past
the goal and back; the velocity weight Q_v (``mpc.q_v``, :mod:`assist_mpc.tracking_qp`) damps
it (measured on 60 of the eval's scenes, seed 3: overshoot p95 2.2 cm at Q_v = 0, 0.3 cm at 10). The MPC's horizon stays its own
N: with one held input a longer horizon plans one force held over it, and at N = 23 (half a
slosh period) the loop went unstable (|θ| 2.2 rad measured); the braking is anticipated by the
reference instead, which slows down v/a ahead of the goal.

The reference the MPC tracks is slowed to these limits (:mod:`assist_mpc.reference_governor`:
|ṙ| ≤ v_max, |r̈| ≤ a_max, then averaged over T_s, which has a zero at ω_n, so a change of
acceleration leaves no ringing).

**Feasibility.** A move of ``travel_m`` at these limits takes

    t_move = d / v + v / a   (d ≥ v²/a),   2 √(d / a)   (shorter moves)

plus T_s (the averaging delays the end by up to one period) and ``settle_s``. A scene whose
t_move + T_s + settle exceeds the time limit, or a glass so full that θ_s < ``theta_min_rad``
(any motion spills it), is *infeasible*: the controller says so at the start with the reason
and still moves at its limits (slower than asked), never faster.

Units: SI (m, s, rad). No ROS.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .cart_pendulum import CartPendulum

#: [rad] a spill angle below this leaves no room for any motion (sensor noise alone tilts it).
THETA_MIN_RAD = 0.02


@dataclass(frozen=True)
class SpillLimits:
    """Limits of one run (see the module doc); ``reason`` is '' when feasible."""

    theta_spill_rad: float
    accel_mps2: float
    speed_mps: float
    horizon: int
    smooth_s: float
    accel_spill_mps2: float = math.inf     # κ g tan θ_s, the spill's share of a_max
    move_time_s: float | None = None
    feasible: bool = True
    reason: str = ''

    @property
    def steady_tilt_rad(self) -> float:
        """atan(a_max / g): the tilt at the largest acceleration held."""
        return math.atan(self.accel_mps2 / 9.81)


def move_time(travel_m: float, speed: float, accel: float) -> float:
    """[s] rest-to-rest time of a move of ``travel_m`` with |v| ≤ speed, |a| ≤ accel."""
    d = abs(float(travel_m))
    if d <= speed * speed / accel:
        return 2.0 * math.sqrt(d / accel)
    return d / speed + speed / accel


def spill_limits(model: CartPendulum, dt: float, mpc_v_max: float, mpc_horizon: int, *,
                 margin: float = 0.5, speed_share: float = 0.9, overshoot_m: float = 0.01,
                 travel_m: float | None = None,
                 time_limit_s: float | None = None, settle_s: float = 1.0,
                 theta_min_rad: float = THETA_MIN_RAD) -> SpillLimits:
    """The limits for ``model``'s fill level (its ``theta_max`` is the spill angle θ_s)."""
    if not (0.0 < margin < 1.0):
        raise ValueError(f'margin must be in (0, 1), got {margin}')
    if not (0.0 < speed_share <= 1.0):
        raise ValueError(f'speed_share must be in (0, 1], got {speed_share}')
    if not (dt > 0 and mpc_v_max > 0 and mpc_horizon >= 1):
        raise ValueError('dt, mpc_v_max must be > 0 and mpc_horizon >= 1')
    if not overshoot_m > 0:
        raise ValueError(f'overshoot_m must be > 0, got {overshoot_m}')
    th = float(model.theta_max)
    period = 2.0 * math.pi / model.natural_frequency
    accel_spill = margin * model.g * math.tan(th)
    accel = min(accel_spill, overshoot_m / (0.5 * period) ** 2)
    speed = speed_share * float(mpc_v_max)
    horizon = int(mpc_horizon)
    t_move, reason = None, ''
    if th < theta_min_rad:
        reason = (f'the glass is filled to {model.l:.4g} m: spill angle {th:.3f} rad below '
                  f'{theta_min_rad:g} rad, any motion spills it')
    elif travel_m is not None:
        t_move = move_time(travel_m, speed, accel) + period + settle_s
        if time_limit_s is not None and t_move > time_limit_s:
            reason = (f'{abs(travel_m):.3g} m at <= {accel:.3g} m/s^2 (spill acceleration '
                      f'g tan {th:.3f} rad = {accel_spill / margin:.3g} m/s^2) and <= {speed:.3g} m/s '
                      f'take {t_move:.1f} s, '
                      f'more than the {time_limit_s:g} s time limit: moving slower than asked')
    return SpillLimits(th, accel, speed, horizon, period, accel_spill, t_move, reason == '', reason)


def from_params(p, model: CartPendulum) -> SpillLimits | None:
    """The run's limits for :class:`~assist_common.params.glass.GlassParams` with
    ``mpc.limits: fill_level`` (None with ``thesis``). The move's length is the reference's
    goal |x_final| (the destination the task was asked for)."""
    if p.mpc.limits != 'fill_level':
        return None
    return spill_limits(model, p.dt, p.mpc.v_max, p.mpc.horizon, margin=p.mpc.spill_margin,
                        overshoot_m=p.mpc.overshoot_m, travel_m=p.reference.x_final_m,
                        time_limit_s=p.time_limit_s)


def unavoidable_spill_time(model: CartPendulum, travel_m: float) -> float:
    """[s] the shortest rest-to-rest time any controller needs for ``travel_m`` without the
    steady tilt reaching θ_s: accelerating and braking at g·tan θ_s, speed unbounded
    (2 √(d / (g tan θ_s))). A time limit below it cannot be met without a spill."""
    a = model.g * math.tan(model.theta_max)
    return 2.0 * math.sqrt(abs(float(travel_m)) / a) if a > 0 else math.inf
