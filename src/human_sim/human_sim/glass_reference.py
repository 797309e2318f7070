"""The user's hand reference for the glass of water (thesis §2.2.5).

``step``: x jumps from 0 to x_f at t = 0. ``smooth``: a quintic (minimum-jerk)
x(t) = x_f (10 tau^3 - 15 tau^4 + 6 tau^5), tau = t / T, whose peak speed is
1.875 x_f / T (2 m in 2.5 s peaks at 1.5 m/s; in 8 s at 0.47 m/s).
The hand moves along world x from the glass's start point.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .snapshot import IDENTITY_QUAT, Snapshot


@dataclass(frozen=True)
class GlassReference:
    kind: str               # 'step' or 'smooth'
    x_final: float          # m
    duration: float         # s (smooth only)
    origin: np.ndarray      # world position of x = 0

    @classmethod
    def from_params(cls, p) -> 'GlassReference':
        """From :class:`assist_common.params.glass.GlassParams`."""
        r = p.reference
        return cls(r.kind, r.x_final_m, r.duration_s, np.array(p.glass.start, float))

    def x(self, t: float) -> float:
        if t < 0.0:
            return 0.0
        if self.kind == 'step':
            return self.x_final
        tau = min(t / self.duration, 1.0)
        return self.x_final * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)

    def xdot(self, t: float) -> float:
        if self.kind == 'step' or t < 0.0 or t >= self.duration:
            return 0.0
        tau = t / self.duration
        return self.x_final * (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / self.duration

    @property
    def motion_end(self) -> float:
        return 0.0 if self.kind == 'step' else self.duration

    def snapshot(self, t: float) -> Snapshot:
        s = Snapshot(t)
        s.poses['right_hand'] = (self.origin + np.array([self.x(t), 0.0, 0.0]), IDENTITY_QUAT)
        s.twists['right_hand'] = np.array([self.xdot(t), 0.0, 0.0])
        s.radii['right_hand'] = 0.05
        return s
