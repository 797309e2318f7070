"""Gaps in a recorded stream: where a periodic topic stopped, and for how long (no ROS).

A stream sampled at times t_0 < t_1 < ... (seconds: the messages' own header stamps, or the
recorder's receive times) has gaps g_i = t_{i+1} - t_i. Its period T is the median gap; a gap
of more than ``k`` periods is a *stall* (a driver's watchdog, or anyone plotting the stream,
sees the stream stop). :func:`stream_gaps` gives the largest gap, where it starts (from the
first sample) and how many gaps exceed ``k`` periods and a fixed bound in seconds.

Header stamps tell when the publishing loop ran; receive times add the middleware and the
recorder. A stall in the stamps is the loop's; one only in the receive times was delivery.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class StreamGaps:
    """Gaps of one time series [s]."""

    count: int                 # samples
    period_s: float            # the median gap (nan with fewer than 2 samples)
    max_gap_s: float           # the largest gap (0 with fewer than 2 samples)
    max_gap_at_s: float        # its start, from the first sample
    over_periods: int          # gaps longer than k periods
    over_bound: int            # gaps longer than bound_s
    backwards: int             # times that went back (t_{i+1} < t_i), left out of the gaps

    def row(self) -> dict:
        return {'count': self.count, 'period_s': round(self.period_s, 6),
                'max_gap_s': round(self.max_gap_s, 6), 'max_gap_at_s': round(self.max_gap_at_s, 3),
                'over_periods': self.over_periods, 'over_bound': self.over_bound,
                'backwards': self.backwards}


def stream_gaps(times: Sequence[float], k_periods: float = 5.0, bound_s: float = 0.02,
                period_s: float | None = None) -> StreamGaps:
    """The gaps of ``times`` [s] in the order given; ``period_s`` overrides the median gap
    (the loop's nominal period, when known)."""
    t = np.asarray(times, dtype=float)
    if len(t) < 2:
        return StreamGaps(len(t), float('nan'), 0.0, 0.0, 0, 0, 0)
    g = np.diff(t)
    back = int(np.count_nonzero(g < 0))
    fwd = np.where(g >= 0, g, 0.0)
    period = float(np.median(fwd)) if period_s is None else float(period_s)
    i = int(np.argmax(fwd))
    return StreamGaps(len(t), period, float(fwd[i]), float(t[i] - t[0]),
                      int(np.count_nonzero(fwd > k_periods * period)) if period > 0 else 0,
                      int(np.count_nonzero(fwd > bound_s)), back)
