"""The reference the glass may follow: the hand's, slowed to the glass's limits, not chased.

Given the hand's reference z_k at each MPC step (m, relative to glass.start), the governor
moves its own reference g with |ġ| ≤ v_max and |g̈| ≤ a_max toward it, at the fastest speed
from which it can still stop on z with a_max (discrete, step Δt):

    e = z − g;   v* = sign(e) · min(v_max, a Δt (√(¼ + 2|e| / (a Δt²)) − ½))
    v ← clip(v*, v − a Δt, v + a Δt);   if |v Δt| > |e|: v ← clip(e / Δt, v ± a Δt);   g ← g + v Δt

(v* is the speed that brakes to rest within |e| at a per step). A target at rest is not
passed by more than a Δt² (0.03 mm at 0.3 m/s², the last step's rounding), and one moving away is followed at ≤ v_max: a hand faster than the glass may go is
followed late, not caught up with by a faster glass. The MPC gets the average of g over the
last T_s = one slosh period (``smooth_s``), r = mean(g), ṙ = mean(v), and over its horizon
r_i = r + ṙ·iΔt. Averaging over one period has a zero at the slosh frequency, so a change of
acceleration does not make the water ring; it keeps |ṙ| ≤ v_max and |r̈| ≤ a_max, and the
average of a sequence that never passes the target does not pass it either.

**Overshoot bound.** For a hand reference that comes to rest at x_f without reversing, the
governed reference never passes x_f; what the glass overshoots is the MPC's tracking error of
r at the stop (reported by the eval as ``overshoot_m``), plus, in ``predicted`` mode, the
hand's extrapolation beyond x_f (at most v_hand · (age + NΔt) of its last samples).
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np

from assist_common.clamp import clamp


class ReferenceGovernor:
    def __init__(self, speed_mps: float, accel_mps2: float, dt: float, smooth_s: float) -> None:
        for name, v in (('speed_mps', speed_mps), ('accel_mps2', accel_mps2), ('dt', dt)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f'{name} must be finite and > 0, got {v}')
        if not (math.isfinite(smooth_s) and smooth_s >= 0):
            raise ValueError(f'smooth_s must be finite and >= 0, got {smooth_s}')
        self.v_max, self.a_max, self.dt = float(speed_mps), float(accel_mps2), float(dt)
        self.n = max(1, int(round(smooth_s / dt)))
        self.limited = 0              # steps on which the hand was farther than the glass may go
        self.reset(0.0, 0.0)

    def reset(self, x: float, v: float = 0.0) -> None:
        """Start (or restart after a hold) at the glass: position x [m], velocity v [m/s]."""
        self.g = float(x)
        self.v = float(np.clip(v, -self.v_max, self.v_max))
        self._g = deque([self.g] * self.n, maxlen=self.n)
        self._v = deque([self.v] * self.n, maxlen=self.n)
        self._sum_g, self._sum_v = self.g * self.n, self.v * self.n

    def _stop_speed(self, e: float) -> float:
        a, dt = self.a_max, self.dt
        return a * dt * (math.sqrt(0.25 + 2.0 * abs(e) / (a * dt * dt)) - 0.5)

    def step(self, z: float) -> tuple[float, float]:
        """One MPC step toward the hand's reference z [m]: (r, ṙ) the averaged reference."""
        e = float(z) - self.g
        if not math.isfinite(e):
            e = 0.0
        want = math.copysign(min(self.v_max, self._stop_speed(e)), e)
        dv = self.a_max * self.dt
        v = clamp(want, self.v - dv, self.v + dv)
        if abs(v * self.dt) > abs(e):                 # the last step: land on the target
            v = clamp(e / self.dt, self.v - dv, self.v + dv)
        if abs(e) > self.v_max * self.dt and abs(want) >= self.v_max:
            self.limited += 1
        self.v = v
        self.g += v * self.dt
        old_g, old_v = self._g[0], self._v[0]
        self._g.append(self.g)
        self._v.append(v)
        self._sum_g += self.g - old_g
        self._sum_v += v - old_v
        return self._sum_g / self.n, self._sum_v / self.n

    def horizon(self, z: float, N: int) -> np.ndarray:
        """The MPC's reference r_1..r_N [m] after one :meth:`step` toward z."""
        r, rdot = self.step(z)
        return r + rdot * self.dt * np.arange(1, N + 1)
