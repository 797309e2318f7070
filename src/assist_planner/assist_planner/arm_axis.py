"""The arm axis ABCD of dressing (thesis §1.4.1) on plain floats, for the planner's hot path.

Built from its four key points (what /human/measured/arm_axis/path carries): forearm
A→B, elbow arc B→C tangent to both straight parts, upper arm C→D. With u1 = (B−A)/‖B−A‖,
u2 = (D−C)/‖D−C‖ and bend α = acos(u1·u2), the arc radius is ρ = ‖C−B‖ / (2 sin(α/2)),
its centre O = B + ρ (n × u1), n = (u1 × u2)/‖·‖; arc points
P(φ) = O + ρ (cos φ r0 + sin φ u1), r0 = (B − O)/ρ, φ ∈ [0, α].
Lengths l1 = ‖B−A‖, l2 = ρα, l3 = ‖D−C‖ [m]; arc length is measured from A.

:meth:`ArmAxis.closest` gives T (foot of the perpendicular from X, the closest point of
the three pieces), its arc length from A, the unit tangent at T (towards D) and ‖X − T‖.
Same geometry as ``human_sim.arm_curve.ArmCurve`` (tested against it).
"""
from __future__ import annotations

import math
from typing import NamedTuple

from assist_common.clamp import clamp

from . import vec3
from .vec3 import Vec

_STRAIGHT = 1e-9  # rad


class Closest(NamedTuple):
    point: Vec          # T [m]
    arc_length: float   # from A [m]; s of eq. 1.24 = arc_length / length
    tangent: Vec        # unit, towards D
    distance: float     # ‖X − T‖ [m], x of eq. 1.30


class ArmAxis:
    __slots__ = ('A', 'B', 'C', 'D', 'u1', 'u2', 'alpha', 'rho', 'center', 'r0', 'l1', 'l2', 'l3', 'length')

    def __init__(self, A: Vec, B: Vec, C: Vec, D: Vec):
        self.A, self.B, self.C, self.D = A, B, C, D
        ab, cd = vec3.sub(B, A), vec3.sub(D, C)
        self.l1, self.l3 = vec3.norm(ab), vec3.norm(cd)
        if self.l1 == 0.0 or self.l3 == 0.0:
            raise ValueError('arm axis: forearm and upper arm must have non-zero length')
        self.u1, self.u2 = vec3.scale(ab, 1.0 / self.l1), vec3.scale(cd, 1.0 / self.l3)
        c = max(-1.0, min(1.0, vec3.dot(self.u1, self.u2)))
        self.alpha = math.acos(c)
        chord = vec3.norm(vec3.sub(C, B))
        if self.alpha > _STRAIGHT and chord > 0.0:
            self.rho = chord / (2.0 * math.sin(0.5 * self.alpha))
            n = vec3.unit(vec3.cross(self.u1, self.u2))
            self.center = vec3.add(B, vec3.scale(vec3.unit(vec3.cross(n, self.u1)), self.rho))
            self.r0 = vec3.scale(vec3.sub(B, self.center), 1.0 / self.rho)
            self.l2 = self.rho * self.alpha
        else:
            self.rho, self.center, self.r0, self.l2 = 0.0, None, None, chord
        self.length = self.l1 + self.l2 + self.l3

    @classmethod
    def from_points(cls, pts) -> 'ArmAxis':
        """From a (4, 3) array-like A, B, C, D [m]."""
        return cls(*(vec3.as_vec(p) for p in pts))

    def _arc(self, phi: float) -> tuple[Vec, Vec]:
        c, s = math.cos(phi), math.sin(phi)
        r0, u1, o, rho = self.r0, self.u1, self.center, self.rho
        p = (o[0] + rho * (c * r0[0] + s * u1[0]), o[1] + rho * (c * r0[1] + s * u1[1]),
             o[2] + rho * (c * r0[2] + s * u1[2]))
        tan = (-s * r0[0] + c * u1[0], -s * r0[1] + c * u1[1], -s * r0[2] + c * u1[2])
        return p, tan

    def point_at(self, s_len: float) -> Vec:
        """Point at arc length ``s_len`` from A (clamped)."""
        s_len = clamp(s_len, 0.0, self.length)
        if s_len <= self.l1:
            return vec3.add(self.A, vec3.scale(self.u1, s_len))
        if s_len <= self.l1 + self.l2:
            if self.center is None:
                return vec3.add(self.B, vec3.scale(self.u1, s_len - self.l1))
            return self._arc((s_len - self.l1) / self.rho)[0]
        return vec3.add(self.C, vec3.scale(self.u2, s_len - self.l1 - self.l2))

    def closest(self, x: Vec) -> Closest:
        A, u1, C, u2 = self.A, self.u1, self.C, self.u2
        # forearm
        s = (x[0] - A[0]) * u1[0] + (x[1] - A[1]) * u1[1] + (x[2] - A[2]) * u1[2]
        s = 0.0 if s < 0.0 else (self.l1 if s > self.l1 else s)
        p = (A[0] + s * u1[0], A[1] + s * u1[1], A[2] + s * u1[2])
        d = math.dist(x, p)
        best = Closest(p, s, u1, d)
        # upper arm
        s = (x[0] - C[0]) * u2[0] + (x[1] - C[1]) * u2[1] + (x[2] - C[2]) * u2[2]
        s = 0.0 if s < 0.0 else (self.l3 if s > self.l3 else s)
        p = (C[0] + s * u2[0], C[1] + s * u2[1], C[2] + s * u2[2])
        d = math.dist(x, p)
        if d < best.distance:
            best = Closest(p, self.l1 + self.l2 + s, u2, d)
        # elbow arc
        if self.center is not None:
            rel = vec3.sub(x, self.center)
            phi = math.atan2(vec3.dot(rel, u1), vec3.dot(rel, self.r0))
            phi = 0.0 if phi < 0.0 else (self.alpha if phi > self.alpha else phi)
            p, tan = self._arc(phi)
            d = math.dist(x, p)
            if d < best.distance:
                best = Closest(p, self.l1 + self.rho * phi, tan, d)
        return best
