"""Rates with 95 % Wilson intervals, quantiles, and rates per bin of a factor.

Wilson score interval for k successes in n trials (z = 1.959964 for 95 %):

    p̂ = k / n,   centre = (p̂ + z²/2n) / (1 + z²/n),
    half = z / (1 + z²/n) · sqrt(p̂(1 − p̂)/n + z²/4n²)

It stays inside [0, 1] and is honest at p̂ = 0 or 1 (where the normal interval collapses):
0 of 10 gives [0, 0.278].
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Optional, Sequence

import numpy as np

from assist_common.clamp import clamp

Z95 = 1.959963984540054


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion; (0, 1) when n = 0."""
    if n <= 0:
        return 0.0, 1.0
    if not 0 <= k <= n:
        raise ValueError(f'k = {k} must lie in [0, n = {n}]')
    p = k / n
    z2 = z * z
    den = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / den
    half = z / den * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class Rate:
    k: int
    n: int

    @property
    def rate(self) -> Optional[float]:
        return self.k / self.n if self.n else None

    @property
    def ci95(self) -> tuple[float, float]:
        return wilson(self.k, self.n)

    def as_dict(self) -> dict[str, Any]:
        lo, hi = self.ci95
        return {'n': self.n, 'k': self.k, 'rate': self.rate, 'ci95': [lo, hi]}


def rate(flags: Iterable[Any]) -> Rate:
    """Rate of true values among the non-None ones."""
    vals = [bool(f) for f in flags if f is not None]
    return Rate(sum(vals), len(vals))


def quantiles(values: Iterable[Any], qs: Sequence[float] = (0.05, 0.25, 0.5, 0.75, 0.95)) -> dict[str, Any]:
    """n, mean, min, max and the given quantiles of the finite values (None when empty)."""
    v = np.array([float(x) for x in values if x is not None and math.isfinite(float(x))])
    out: dict[str, Any] = {'n': int(v.size)}
    if v.size == 0:
        out.update({'mean': None, 'min': None, 'max': None, **{f'p{int(q * 100)}': None for q in qs}})
        return out
    out.update(mean=float(v.mean()), min=float(v.min()), max=float(v.max()))
    out.update({f'p{int(round(q * 100))}': float(np.quantile(v, q)) for q in qs})
    return out


def bin_edges(lo: float, hi: float, bins: int) -> np.ndarray:
    """``bins`` equal-width bins over [lo, hi] (one degenerate bin when lo = hi)."""
    if hi <= lo:
        return np.array([lo, lo])
    return np.linspace(lo, hi, bins + 1)


def bin_index(value: float, edges: np.ndarray) -> int:
    """Bin of a value: [e_i, e_i+1), the last bin closed; values outside clip to the ends."""
    n = len(edges) - 1
    if n <= 0 or edges[-1] == edges[0]:
        return 0
    i = int(np.searchsorted(edges, value, side='right')) - 1
    return clamp(i, 0, n - 1)
