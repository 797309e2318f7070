"""How slosh_mpc holds the glass (no ROS): decelerate it to rest without ever speeding it
up, and without pumping the slosh.

A hold (a lost or bad input, a spill, the time limit) must bring the glass to rest within
its slosh limit. Commanding a *force* for that does not work: the water (m = 2 M for the
thesis glass) pushes the glass with about m g θ [N] (2.5 N at θ = 0.5 rad), so a brake force
capped at (M + m) a_safe (1.05 N) lets a swinging water drag the glass faster, and the
dead-beat near-rest term M |ẋ| / Δt overshoots whenever the force is held longer than one
MPC step (a late tick: Δt' > 2 Δt reverses and grows ẋ). So the brake prescribes the glass's
*acceleration* and computes the force that gives it:

    ẍ* = −sign(ẋ) · min(a_b, |ẋ| / τ)                                             [m/s²]
    a_b = ``HARD`` · a_safe when decelerating takes energy out of the slosh (sign(ẋ) θ̇ ≤ 0),
          ``COAST`` · a_safe otherwise;  a_safe = ¼ g tan θ_max (1.40 m/s²), HARD = 2, COAST = ¼
    τ = 2 · max(Δt, Δt_hold)   (the viscous approach to rest; Δt_hold: how long the force
                                will act, taken as the time the previous one did: the
                                approach stays monotone for a hold up to τ, twice that)
    F = (M + m) ẍ* + m l θ̈ cos θ − m l θ̇² sin θ,                                  eq. 2.44
    θ̈ = −(m l ẍ* cos θ + c θ̇ + m g l sin θ) / (m l²)                              eq. 2.45

(the inverse dynamics of the nonlinear model, evaluated at the state predicted half a
hold ahead, ŝ(t + Δt_hold/2), so a long hold errs on both sides of it), clamped to
±``force_limit_n``. |ẋ| then never grows (ẍ* opposes ẋ and ends at rest), and with the
glass's acceleration prescribed the water is a pendulum forced by it, l θ̈ + g θ = −ẍ*
(linearised), whose swing energy E = ½ θ̇² + ½ (g/l) θ² changes at dE/dt = −θ̇ ẍ* / l: the
deceleration takes energy out while sign(ẋ) θ̇ ≤ 0 and puts it in otherwise, so braking
hard only in the half-swings where it takes energy out keeps the slosh near the swing it
had when the hold began (on the fault suite's fast reference, holds begun at any phase:
|θ| ≤ 0.27 rad, against 0.40 with the former force brake, 0.52 for spilling). The force
needed is about M ẍ* − m g θ: within the default bound (M + m) g tan θ_max = 4.2 N while
|θ| < θ_max. Once at rest the glass stays there (the water may ring on: nothing that keeps
the glass still can damp it; the MPC does once the inputs are good again).
"""
from __future__ import annotations

import math

import numpy as np

from assist_common.clamp import clamp

from .cart_pendulum import CartPendulum


#: Deceleration, as a fraction of a_safe, in the half-swings where braking would pump the
#: slosh: not 0, so that a force held longer than planned (a late tick) errs into braking
#: rather than into speeding up (on the fault suite's fast reference with 10-50 ms ticks:
#: 0 lets the glass speed up by > 2 cm/s in a third of the holds, ¼ in 1 of 60, ½ never, but
#: the slosh grows to 0.29 rad instead of 0.23).
COAST = 0.25
#: Deceleration, as a multiple of a_safe, in the half-swings where braking takes energy out
#: of the slosh (any amount does; 2 keeps the mean deceleration above a_safe, so the glass
#: stops within about its stopping distance at a_safe).
HARD = 2.0


class SloshBrake:
    def __init__(self, model: CartPendulum, dt: float, force_limit_n: float, a_safe: float | None = None):
        if not (dt > 0 and force_limit_n > 0):
            raise ValueError('dt and force_limit_n must be > 0')
        self.model, self.dt, self.force_limit = model, float(dt), float(force_limit_n)
        self.a_safe = 0.25 * model.g * math.tan(model.theta_max) if a_safe is None else float(a_safe)
        self.hard, self.coast = HARD, COAST      # see HARD, COAST

    def acceleration(self, s, hold_s: float) -> float:
        """ẍ* [m/s²] for state ``s`` = [x, ẋ, θ, θ̇] and the expected hold ``hold_s`` [s]."""
        v, w = float(s[1]), float(s[3])
        if v == 0.0:
            return 0.0
        direction = math.copysign(1.0, v)
        a_b = self.hard * self.a_safe if direction * w <= 0.0 else self.coast * self.a_safe
        tau = 2.0 * max(self.dt, hold_s)
        return -direction * min(a_b, abs(v) / tau)

    def force_for(self, s, a: float) -> float:
        """F [N] giving the glass the acceleration ``a`` at state ``s`` (eqs. 2.44–2.45)."""
        md = self.model
        _, _, th, w = (float(q) for q in s)
        ct, st = math.cos(th), math.sin(th)
        thdd = -(md.m * md.l * a * ct + md.c * w + md.m * md.g * md.l * st) / (md.m * md.l * md.l)
        return (md.M + md.m) * a + md.m * md.l * thdd * ct - md.m * md.l * w * w * st

    def force(self, s, hold_s: float | None = None) -> float:
        """The braking force [N] for the estimate ``s`` (0 for a non-finite one); ``hold_s``
        [s]: how long the force is expected to act (default: one MPC step)."""
        s = np.asarray(s, float)
        if s.shape != (4,) or not np.all(np.isfinite(s)):
            return 0.0
        hold = self.dt if hold_s is None or not math.isfinite(hold_s) else clamp(hold_s, self.dt, 0.2)
        a = self.acceleration(s, hold)
        mid = self.model.rk4(s, self.force_for(s, a), 0.5 * hold, 2)
        if not np.all(np.isfinite(mid)):
            mid = s
        F = self.force_for(mid, a)
        if not math.isfinite(F):
            return 0.0
        return float(np.clip(F, -self.force_limit, self.force_limit))
