"""The person at the other end of the box: a hand on its path, slowed by what the box tells it.

The intended hand path is the :class:`~human_sim.transport_path.PiecewiseLinearPath` (legs at
``speed``). The partner walks it at a speed u(t) ∈ [0, speed] along the path (arc length
s(t), ṡ = u); the hand is at the path's point of arc length s, its velocity the leg's
direction times u.

``scripted`` (the thesis's person): u = speed always, whatever the robot does.

``coupled``: the box is rigid between the two hands, so a robot end that does not come along
pulls on the partner's hand. The pull is the box-to-hand error vector e(t) = ee(t) − (hand(t) + o)
[m]; the partner feels it as a sustained pull, its mean over ``WINDOW_S`` (a jittering box, the
robot imitating a noisy measurement, is felt as vibration, not as a pull), and reacts
``reaction_s`` later:

    felt(t) = ‖ mean e over (t − τ_r − w, t − τ_r] ‖ > feel_m        (τ_r = reaction_s, w = WINDOW_S)
    u̇ = −decel  while felt (down to 0),   u̇ = +decel  otherwise (up to speed)

so a partner who feels the box stop comes to rest within v (τ_r + w) + v²/(2·decel) of where
the pull passed feel_m, and walks on once the robot has caught up. Units SI; e is given by
the caller at each step (the robot's end-effector is not this module's business).
"""
from __future__ import annotations

from collections import deque

import numpy as np

from .transport_path import PiecewiseLinearPath

#: [s] the pull is felt as the mean of the error over this window.
WINDOW_S = 0.1


class BoxPartner:
    def __init__(self, path: PiecewiseLinearPath, *, coupled: bool, feel_m: float,
                 reaction_s: float, decel_mps2: float) -> None:
        if not (feel_m > 0 and reaction_s >= 0 and decel_mps2 > 0):
            raise ValueError('feel_m and decel_mps2 must be > 0, reaction_s >= 0')
        self.path, self.coupled = path, bool(coupled)
        self.feel_m, self.reaction, self.decel = float(feel_m), float(reaction_s), float(decel_mps2)
        self.speed = float(path.speed)
        self.length = self.speed * path.duration
        self.t = 0.0
        self.s = 0.0                    # arc length walked, m
        self.u = self.speed             # walking speed along the path, m/s
        self._felt: deque[tuple[float, np.ndarray]] = deque()
        self.stops = 0                  # times the partner began to slow for the box
        self._slowing = False

    @classmethod
    def from_params(cls, path: PiecewiseLinearPath, partner) -> 'BoxPartner':
        """From :class:`assist_common.params.transport.Partner`."""
        return cls(path, coupled=partner.model == 'coupled', feel_m=partner.feel_m,
                   reaction_s=partner.reaction_s, decel_mps2=partner.decel_mps2)

    def _tau(self) -> float:
        """The scripted path's time at the partner's arc length."""
        return min(self.s / self.speed, self.path.duration)

    def position(self) -> np.ndarray:
        return self.path.position(self._tau())

    def velocity(self) -> np.ndarray:
        if self.s >= self.length:
            return np.zeros(3)
        return self.path.velocity(self._tau()) * (self.u / self.speed)

    @property
    def arrived(self) -> bool:
        return self.s >= self.length - 1e-12

    def feel(self, t: float, error) -> None:
        """The box-to-hand error vector ee − (hand + o) at time t [s] (felt ``reaction_s`` later)."""
        e = np.asarray(error, float).reshape(3)
        if self.coupled and np.all(np.isfinite(e)):
            self._felt.append((float(t), e.copy()))

    def _felt_now(self, t: float) -> bool:
        """Whether the mean pull over (t − τ_r − w, t − τ_r] exceeded ``feel_m``."""
        q = self._felt
        lo, hi = t - self.reaction - WINDOW_S + 1e-12, t - self.reaction + 1e-12
        while q and q[0][0] <= lo:
            q.popleft()
        inside = [e for s, e in q if s <= hi]
        return bool(inside) and float(np.linalg.norm(np.mean(inside, axis=0))) > self.feel_m

    def advance(self, t: float) -> None:
        """Walk from the last time to t [s] (one step: u changes by at most decel·Δt)."""
        dt = float(t) - self.t
        if dt <= 0:
            return
        if self.coupled:
            felt = self._felt_now(t)
            if felt and not self._slowing:
                self.stops += 1
            self._slowing = felt
            du = self.decel * dt
            u_new = max(0.0, self.u - du) if felt else min(self.speed, self.u + du)
            self.s = min(self.length, self.s + 0.5 * (self.u + u_new) * dt)
            self.u = u_new
        else:
            self.s = min(self.length, self.s + self.speed * dt)
        self.t = float(t)
