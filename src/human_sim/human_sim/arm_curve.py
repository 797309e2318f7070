"""The arm axis ABCD (thesis §1.4.1): forearm A->B, elbow arc B->C, upper arm C->D.

The two straight parts are tangent to the arc at B and C. A curve is fully
given by its four points: the tangents at B and C are the directions of the
straight parts, the bend angle alpha is the angle between them, and the arc
radius follows from the chord, rho = |BC| / (2 sin(alpha/2)).
Arc length is measured from A (tip) to D (shoulder).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from assist_common.clamp import clamp

_STRAIGHT = 1e-9  # rad: below this bend the elbow arc is dropped


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if n == 0.0:
        raise ValueError('zero-length direction')
    return v / n


@dataclass(frozen=True)
class ClosestPoint:
    """Foot T of the perpendicular from X on the axis."""

    point: np.ndarray       # T [m]
    arc_length: float       # from A to T [m]
    tangent: np.ndarray     # unit tangent at T, towards D
    distance: float         # |X - T| [m]


@dataclass(frozen=True)
class ArmCurve:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def __post_init__(self) -> None:
        for name in 'ABCD':
            v = np.asarray(getattr(self, name), float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ValueError(f'arm point {name} must be 3 finite numbers, got {v}')
            object.__setattr__(self, name, v)
        u1 = _unit(self.B - self.A)
        u2 = _unit(self.D - self.C)
        alpha = math.acos(max(-1.0, min(1.0, float(u1 @ u2))))
        object.__setattr__(self, 'u1', u1)
        object.__setattr__(self, 'u2', u2)
        object.__setattr__(self, 'alpha', alpha)
        l1 = float(np.linalg.norm(self.B - self.A))
        l3 = float(np.linalg.norm(self.D - self.C))
        if alpha > _STRAIGHT:
            chord = float(np.linalg.norm(self.C - self.B))
            rho = chord / (2.0 * math.sin(alpha / 2.0))
            normal = _unit(np.cross(u1, u2))
            center = self.B + rho * _unit(np.cross(normal, u1))
            l2 = rho * alpha
        else:
            rho, normal, center, l2 = 0.0, None, None, float(np.linalg.norm(self.C - self.B))
        object.__setattr__(self, 'rho', rho)
        object.__setattr__(self, 'normal', normal)
        object.__setattr__(self, 'center', center)
        object.__setattr__(self, 'lengths', (l1, l2, l3))

    # --- construction -------------------------------------------------------------
    @classmethod
    def bent(cls, tip, forearm_dir, bend_axis, alpha: float, forearm: float,
             upper_arm: float, arc_radius: float) -> 'ArmCurve':
        """Arm with its tip at ``tip``, forearm along ``forearm_dir``, upper arm turned
        by ``alpha`` [rad] about ``bend_axis``; straight-part lengths measured to the
        elbow vertex (where the two lines meet), so s = 0.5 at the elbow."""
        from scipy.spatial.transform import Rotation

        tip = np.asarray(tip, float)
        u1 = _unit(np.asarray(forearm_dir, float))
        u2 = Rotation.from_rotvec(alpha * _unit(np.asarray(bend_axis, float))).apply(u1)
        vertex = tip + forearm * u1
        d = arc_radius * math.tan(alpha / 2.0)
        if d >= min(forearm, upper_arm):
            raise ValueError(f'elbow arc (radius {arc_radius} m) does not fit a {math.degrees(alpha):.1f} deg bend')
        return cls(tip, vertex - d * u1, vertex + d * u2, vertex + upper_arm * u2)

    # --- geometry ----------------------------------------------------------------
    @property
    def length(self) -> float:
        return float(sum(self.lengths))

    def point_at(self, s_len: float) -> np.ndarray:
        """Point at arc length ``s_len`` from A (clamped to the curve)."""
        l1, l2, l3 = self.lengths
        s_len = clamp(s_len, 0.0, self.length)
        if s_len <= l1:
            return self.A + s_len * self.u1
        if s_len <= l1 + l2:
            if self.center is None:
                return self.B + (s_len - l1) * self.u1
            phi = (s_len - l1) / self.rho
            return self._arc_point(phi)
        return self.C + (s_len - l1 - l2) * self.u2

    def tangent_at(self, s_len: float) -> np.ndarray:
        l1, l2, _ = self.lengths
        if s_len <= l1 or self.center is None:
            return self.u1 if s_len <= l1 + l2 else self.u2
        if s_len >= l1 + l2:
            return self.u2
        return self._arc_tangent((s_len - l1) / self.rho)

    def _arc_point(self, phi: float) -> np.ndarray:
        r0 = self.B - self.center  # from centre to B, radius rho
        return self.center + math.cos(phi) * r0 + math.sin(phi) * self.rho * self.u1

    def _arc_tangent(self, phi: float) -> np.ndarray:
        r0 = (self.B - self.center) / self.rho
        return -math.sin(phi) * r0 + math.cos(phi) * self.u1

    def closest(self, x) -> ClosestPoint:
        """Closest point T on ABCD to ``x``, with its arc length and tangent."""
        x = np.asarray(x, float)
        l1, l2, l3 = self.lengths
        best = None
        # forearm A-B
        s = clamp(float((x - self.A) @ self.u1), 0.0, l1)
        cands = [(self.A + s * self.u1, s, self.u1)]
        # upper arm C-D
        s = clamp(float((x - self.C) @ self.u2), 0.0, l3)
        cands.append((self.C + s * self.u2, l1 + l2 + s, self.u2))
        # elbow arc
        if self.center is not None:
            rel = x - self.center
            r0 = (self.B - self.center) / self.rho
            phi = math.atan2(float(rel @ self.u1), float(rel @ r0))
            phi = clamp(phi, 0.0, self.alpha)
            cands.append((self._arc_point(phi), l1 + self.rho * phi, self._arc_tangent(phi)))
        for p, s_len, tan in cands:
            d = float(np.linalg.norm(x - p))
            if best is None or d < best.distance:
                best = ClosestPoint(p, s_len, tan, d)
        return best

    def sample(self, n: int = 50) -> np.ndarray:
        """``n`` points evenly spaced in arc length, A first."""
        return np.array([self.point_at(s) for s in np.linspace(0.0, self.length, n)])

    def key_points(self) -> np.ndarray:
        return np.vstack([self.A, self.B, self.C, self.D])

    def rotated_about(self, pivot, rotation) -> 'ArmCurve':
        """The curve moved rigidly by ``rotation`` (a scipy ``Rotation`` or a 3x3 matrix)
        about ``pivot``. A rigid motion keeps the bend, the radius and the lengths, so the
        derived quantities are rotated rather than rebuilt from the points (the same curve
        to round-off, at a fraction of the cost: the dressing truth is evaluated per step)."""
        m = rotation if isinstance(rotation, np.ndarray) else rotation.as_matrix()
        m = np.asarray(m, float)
        pivot = np.asarray(pivot, float)
        out = object.__new__(ArmCurve)
        put = object.__setattr__
        for name in 'ABCD':
            put(out, name, m @ (getattr(self, name) - pivot) + pivot)
        put(out, 'u1', m @ self.u1)
        put(out, 'u2', m @ self.u2)
        put(out, 'alpha', self.alpha)
        put(out, 'rho', self.rho)
        put(out, 'normal', None if self.normal is None else m @ self.normal)
        put(out, 'center', None if self.center is None else m @ (self.center - pivot) + pivot)
        put(out, 'lengths', self.lengths)
        return out
