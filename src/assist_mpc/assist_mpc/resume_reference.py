"""Back to the reference after a hold without a jump in it (no ROS).

While slosh_mpc holds, the glass stops and the hand goes on; on resume the reference can
lie metres ahead, and the glass has stopped with its water still ringing (a held glass
cannot damp it). The tracking MPC answers a far reference at full speed from the first
step (|ẋ| up to v_max within 50 ms), which on a ringing water is what spills it: the
MPC's horizon (N Δt = 50 ms) is a tenth of a slosh period and does not see the swing
coming back. So after a hold the MPC tracks a reference that starts at the glass and
moves to the live one at a bounded speed v_r [m/s]:

    x_r ← x̂ (glass position) when the hold ends;
    each tick  r'_i = x_r + clip(r_i − x_r, ±v_r i Δt),   i = 1..N                  [m]
               x_r ← x_r + clip(r_1 − x_r, ±v_r Δt)

(r_i the live reference horizon, Δt the MPC step), and plain tracking again once
|r_1 − x_r| ≤ v_r Δt. slosh_mpc: v_r = v_max / 2.
"""
from __future__ import annotations

import math

import numpy as np


class ResumeReference:
    def __init__(self, speed_mps: float, dt: float):
        if not (speed_mps > 0 and dt > 0 and math.isfinite(speed_mps)):
            raise ValueError('speed_mps and dt must be finite and > 0')
        self.v_r, self.dt = float(speed_mps), float(dt)
        self.x_r: float | None = None

    @property
    def active(self) -> bool:
        return self.x_r is not None

    def engage(self, x_glass: float) -> None:
        """The hold ends with the glass at ``x_glass`` [m]."""
        self.x_r = float(x_glass) if math.isfinite(x_glass) else None

    def cancel(self) -> None:
        self.x_r = None

    def horizon(self, ref: np.ndarray) -> np.ndarray:
        """The reference horizon for the MPC this tick (``ref`` when not ramping)."""
        ref = np.asarray(ref, float)
        if self.x_r is None:
            return ref
        step = self.v_r * self.dt
        d = float(ref[0]) - self.x_r
        if abs(d) <= step:
            self.x_r = None
            return ref
        reach = step * np.arange(1, len(ref) + 1)
        out = self.x_r + np.clip(ref - self.x_r, -reach, reach)
        self.x_r += math.copysign(step, d)
        return out
