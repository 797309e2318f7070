"""Tiny 3-vector helpers on plain float tuples (faster than numpy for single 3-vectors).

A vector is a tuple ``(x, y, z)`` of floats; units are whatever the caller's are.
"""
from __future__ import annotations

import math

Vec = tuple[float, float, float]
ZERO: Vec = (0.0, 0.0, 0.0)


def sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(a: Vec, k: float) -> Vec:
    return (a[0] * k, a[1] * k, a[2] * k)


def dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a: Vec) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def unit(a: Vec, fallback: Vec = ZERO) -> Vec:
    """a / |a|, or ``fallback`` when |a| == 0."""
    n = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    if n == 0.0:
        return fallback
    return (a[0] / n, a[1] / n, a[2] / n)


def closest_on_segment(a: Vec, b: Vec, c: Vec) -> Vec:
    """The point of segment [a, b] nearest to c: a + t (b − a), t the projection clamped to [0, 1]."""
    d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    t = 0.0 if dd == 0.0 else ((c[0] - a[0]) * d[0] + (c[1] - a[1]) * d[1] + (c[2] - a[2]) * d[2]) / dd
    t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    return (a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2])


def as_vec(v) -> Vec:
    return (float(v[0]), float(v[1]), float(v[2]))


def finite(a: Vec) -> bool:
    return math.isfinite(a[0]) and math.isfinite(a[1]) and math.isfinite(a[2])
