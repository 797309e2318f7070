"""Bounding a value to a range, and a time since a stamp to [0, cap] (no ROS).

:func:`clamp` is min(max(x, lo), hi), so a NaN ``x`` stays NaN (as ``np.clip``): callers
whose input may be non-finite check it first. :func:`elapsed` is the age every loop takes
of an input or of its previous tick,

    τ = min(max(now − since, 0), cap) [s],

with τ = 0 when ``now − since`` is not a positive number (a stamp ahead of ``now``, within
an input guard's future tolerance, or NaN): a step or a prediction over a time that is not
known is no step at all, never a negative or non-finite one. ``cap`` bounds how far a late
tick or an old sample may integrate or predict.
"""
from __future__ import annotations


def clamp(x: float, lo: float, hi: float) -> float:
    """x bounded to [lo, hi] (lo ≤ hi); NaN stays NaN."""
    return min(max(x, lo), hi)


def elapsed(now: float, since: float, cap: float) -> float:
    """τ = min(max(now − since, 0), cap) [s]; 0 when now − since is not > 0 (incl. NaN)."""
    tau = now - since
    if not tau > 0.0:
        return 0.0
    return tau if tau < cap else cap
