"""Closest points between every pair of two sets of segments, compiled (numba).

The same algorithm as :func:`assist_robot.clearance.segment_closest_reference` (Ericson,
Real-Time Collision Detection, 5.1.9), pair by pair in a compiled loop: with d1 = p1 - p0,
d2 = q1 - q0, r = p0 - q0, a = d1·d1, e = d2·d2, b = d1·d2, c = d1·r, f = d2·r,

    s = clamp((b f - c e) / (a e - b²), 0, 1)      (0 for parallel segments, a e - b² <= eps)
    t = (b s + f) / e                               (-1 for a point, e <= eps)
    where t leaves [0, 1]: t = clamp(t), s = clamp((b t - c) / a, 0, 1)
    dist = |r + s d1 - t d2|                         [m]

Why compiled: the reference takes some thirty numpy calls on (8, m) arrays, about 200 us for
the arm's 8 capsules against four person parts, and ik_node evaluates it at the person's
rate and in every tick that comes near the person; the loop here takes about a microsecond.
The distance is computed directly from the closest points rather than from the reference's
expanded dot products, so it is the more accurate of the two where the segments nearly touch
(both agree to 1e-9 m elsewhere; ``test/test_segment_kernel.py``).

The signature is compiled when the module is imported (``cache=True``: later processes load
it from numba's cache in about 0.2 s), so no control loop tick waits for a compiler.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

EPS = 1e-12

_SIGNATURE = 'void(f8[:, :], f8[:, :], f8[:, :], f8[:, :], f8[:, :], f8[:, :], f8[:, :])'


@njit(_SIGNATURE, cache=True, nogil=True)
def _closest(p0, p1, q0, q1, dist, s_out, t_out):  # pragma: no cover - compiled
    n, m = p0.shape[0], q0.shape[0]
    for i in range(n):
        d1x, d1y, d1z = p1[i, 0] - p0[i, 0], p1[i, 1] - p0[i, 1], p1[i, 2] - p0[i, 2]
        a = d1x * d1x + d1y * d1y + d1z * d1z
        for k in range(m):
            d2x, d2y, d2z = q1[k, 0] - q0[k, 0], q1[k, 1] - q0[k, 1], q1[k, 2] - q0[k, 2]
            rx, ry, rz = p0[i, 0] - q0[k, 0], p0[i, 1] - q0[k, 1], p0[i, 2] - q0[k, 2]
            e = d2x * d2x + d2y * d2y + d2z * d2z
            b = d1x * d2x + d1y * d2y + d1z * d2z
            c = d1x * rx + d1y * ry + d1z * rz
            f = d2x * rx + d2y * ry + d2z * rz
            denom = a * e - b * b
            s = (b * f - c * e) / denom if denom > EPS else 0.0
            s = min(max(s, 0.0), 1.0)
            t = (b * s + f) / e if e > EPS else -1.0
            tc = min(max(t, 0.0), 1.0)
            if t != tc:
                s = min(max((b * tc - c) / max(a, EPS), 0.0), 1.0)
            x = rx + s * d1x - tc * d2x
            y = ry + s * d1y - tc * d2y
            z = rz + s * d1z - tc * d2z
            dist[i, k] = math.sqrt(x * x + y * y + z * z)
            s_out[i, k] = s
            t_out[i, k] = tc


def _f8(x) -> np.ndarray:
    if isinstance(x, np.ndarray) and x.dtype == np.float64 and x.ndim == 2:
        return x
    return np.asarray(x, np.float64).reshape(-1, 3)


def segment_closest(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(dist, s, t), each (n, m): as :func:`assist_robot.clearance.segment_closest_reference`
    for segments p0[i]-p1[i] (n, 3) and q0[k]-q1[k] (m, 3)."""
    p0, p1, q0, q1 = _f8(p0), _f8(p1), _f8(q0), _f8(q1)
    shape = (p0.shape[0], q0.shape[0])
    dist, s, t = np.empty(shape), np.empty(shape), np.empty(shape)
    _closest(p0, p1, q0, q1, dist, s, t)
    return dist, s, t
