"""Back to the hand after a hold without a jump: the command ramps to the live target.

While a controller holds, the hand goes on moving, so on resume the live target
x* = hand + o can lie centimetres from the held command x (at 0.1-0.2 m/s and a
0.3-0.5 s hold: 30-100 mm in one tick). After :meth:`ResumeRamp.engage` each tick of
nominal period Δt [s] moves the command toward the live target by at most v_max·Δt:

    d = x* − x;   x ← x* if ‖d‖ ≤ v_max Δt,  else x + v_max Δt · d/‖d‖         [m]
    ẋ = v_max · d/‖d‖ while ramping (the motion the command really makes), else ẋ*

and the ramp ends (plain imitation again) on the tick it reaches x*. It catches a hand
moving at speed u only if v_max > u; the gap then shrinks by (v_max − u)·Δt per tick.
Δt is the nominal period, not the measured one, so a late tick never makes a longer step.
"""
from __future__ import annotations

import numpy as np


class ResumeRamp:
    def __init__(self, max_speed_mps: float, period_s: float) -> None:
        if not (max_speed_mps > 0 and period_s > 0):
            raise ValueError('max_speed_mps and period_s must be > 0')
        self.speed, self.period = float(max_speed_mps), float(period_s)
        self.active = False

    @property
    def max_step_m(self) -> float:
        return self.speed * self.period

    def engage(self) -> None:
        self.active = True

    def step(self, command, target, target_velocity) -> tuple[np.ndarray, np.ndarray]:
        """(position, velocity) to command this tick, from the current command and the live target."""
        target = np.asarray(target, float).reshape(3)
        target_velocity = np.asarray(target_velocity, float).reshape(3)
        if not self.active or command is None:
            self.active = False
            return target, target_velocity
        command = np.asarray(command, float).reshape(3)
        d = target - command
        dist = float(np.linalg.norm(d))
        if dist <= self.max_step_m:
            self.active = False
            return target, target_velocity
        u = d / dist
        return command + self.max_step_m * u, self.speed * u
