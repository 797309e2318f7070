"""The user's hand carrying the box (thesis §2.1.1): straight legs at constant speed.

True hand: piecewise-linear from ``start`` along each leg at ``speed``; it stays
at the last point after the path ends. ``hand.start`` = [0, 0, 0] is x(0) of eq. 2.5
(ẋ(0) is the first leg's velocity, not 0: the legs run at constant speed from t = 0).
Measured samples (eq. 2.22, drawn in ``scene.HumanSim.measured``) add white
noise of the same sigma to position [m] and velocity [m/s]; none is produced
during the dropout.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from assist_common.clamp import clamp

from .measurement import MeasurementModel
from .snapshot import IDENTITY_QUAT, Snapshot


@dataclass(frozen=True)
class PiecewiseLinearPath:
    start: np.ndarray
    legs: np.ndarray        # (n, 3) displacement per leg, m
    speed: float            # m/s

    def __post_init__(self) -> None:
        lengths = np.linalg.norm(self.legs, axis=1)
        if np.any(lengths <= 0):
            raise ValueError('every leg must have a positive length')
        object.__setattr__(self, '_t_end', np.cumsum(lengths) / self.speed)

    @property
    def duration(self) -> float:
        return float(self._t_end[-1])

    def _leg(self, t: float) -> int:
        return int(min(np.searchsorted(self._t_end, t, side='right'), len(self.legs) - 1))

    def position(self, t: float) -> np.ndarray:
        t = clamp(t, 0.0, self.duration)
        i = self._leg(t)
        t0 = self._t_end[i - 1] if i > 0 else 0.0
        base = self.start + self.legs[:i].sum(axis=0)
        leg = self.legs[i]
        return base + leg / np.linalg.norm(leg) * self.speed * (t - t0)

    def velocity(self, t: float) -> np.ndarray:
        if t < 0.0 or t >= self.duration:
            return np.zeros(3)
        leg = self.legs[self._leg(t)]
        return leg / np.linalg.norm(leg) * self.speed


@dataclass(frozen=True)
class TransportHand:
    path: PiecewiseLinearPath
    measurement: MeasurementModel
    size: float

    @classmethod
    def from_params(cls, p) -> 'TransportHand':
        """From :class:`assist_common.params.transport.TransportParams`."""
        h = p.hand
        dropouts = ((h.dropout_start_s, h.dropout_samples / h.sample_rate_hz),) if h.dropout_samples else ()
        return cls(PiecewiseLinearPath(np.array(h.start, float), np.array(h.legs, float), h.speed),
                   MeasurementModel(h.sample_rate_hz, h.noise_std_m, dropouts, p.seed), h.size)

    def snapshot(self, t: float) -> Snapshot:
        s = Snapshot(t)
        s.poses['right_hand'] = (self.path.position(t), IDENTITY_QUAT)
        s.twists['right_hand'] = self.path.velocity(t)
        s.radii['right_hand'] = 0.5 * self.size
        return s
