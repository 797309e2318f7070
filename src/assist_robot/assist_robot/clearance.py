"""Whole-arm clearance: smallest distance between the arm's link capsules and the person.

Every link is a capsule (segment between consecutive chain points of
:meth:`RobotModel.capsule_points` — base_link, the six joint origins, tool0 —
radius ``link_radius``) plus the tool (tool0 -> tcp, radius ``tool_radius``).
Every part of the person is a capsule too (a sphere is a capsule of length 0;
the torso cylinder is bounded by the capsule on its axis, a conservative cover):

    clearance = min_{i, k} ( dist(S_i, O_k) - r_i - r_k )     [m, negative = overlap]

with dist the closest distance between two segments (clamped closed form over all pairs:
:func:`segment_closest`, compiled in :mod:`assist_robot.segment_kernel`, with the numpy
:func:`segment_closest_reference` it is tested against). Parts flagged ``tool=False``
are not checked against the tool: the dressing ring must be around the arm, the transport
box is held between gripper and hand.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .segment_kernel import segment_closest

_EPS = 1e-12


def segment_distances(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """(n, m) closest distances [m] between segments p0[i]-p1[i] (n, 3) and q0[k]-q1[k] (m, 3)
    (:func:`segment_closest` without the parameters)."""
    return segment_closest(p0, p1, q0, q1)[0]


def segment_closest_reference(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(dist, s, t), each (n, m): closest distances [m] between segments p0[i]-p1[i] (n, 3)
    and q0[k]-q1[k] (m, 3), and where they are: p0 + s (p1 - p0) and q0 + t (q1 - q0),
    s, t in [0, 1].

    Ericson (Real-Time Collision Detection, 5.1.9) over all pairs at once, on the pairs'
    dot products only: with d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0, a = d1·d1, e = d2·d2,
    b = d1·d2, c = d1·r, f = d2·r, the parameters are s = clamp((b f - c e) / (a e - b²)),
    t = (b s + f) / e, and where t leaves [0, 1] it is clamped and s = clamp((b t - c) / a)
    (a point segment, e = 0, is the t < 0 case: s = clamp(-c / a); a = 0 gives b = c = 0,
    so s = 0). The distance is |r + s d1 - t d2|, expanded:
    r·r + a s² + e t² + 2 s c - 2 t f - 2 s t b (clamped at 0 against round-off).
    """
    d1, d2 = p1 - p0, q1 - q0
    a = np.einsum('ij,ij->i', d1, d1)[:, None]            # (n,1)
    e = np.einsum('ij,ij->i', d2, d2)[None, :]            # (1,m)
    b = d1 @ d2.T                                         # (n,m)
    c = np.einsum('ij,ij->i', d1, p0)[:, None] - d1 @ q0.T
    f = p0 @ d2.T - np.einsum('ij,ij->i', d2, q0)[None, :]
    rr = (np.einsum('ij,ij->i', p0, p0)[:, None] + np.einsum('ij,ij->i', q0, q0)[None, :]
          - 2.0 * (p0 @ q0.T))
    a_s, e_s = np.maximum(a, _EPS), np.maximum(e, _EPS)
    denom = a * e - b * b
    s = np.where(denom > _EPS, (b * f - c * e) / np.maximum(denom, _EPS), 0.0)
    np.clip(s, 0.0, 1.0, out=s)
    t = np.where(e > _EPS, (b * s + f) / e_s, -1.0)       # a point: the t < 0 branch
    t_c = np.clip(t, 0.0, 1.0)
    s = np.where(t != t_c, np.clip((b * t_c - c) / a_s, 0.0, 1.0), s)
    d2_ = rr + a * s * s + e * t_c * t_c + 2.0 * (s * c - t_c * f - s * t_c * b)
    return np.sqrt(np.maximum(d2_, 0.0)), s, np.broadcast_to(t_c, s.shape)


@dataclass
class Person:
    """The person as capsules: names, end points a, b (k, 3), radii (k,), tool flags."""

    names: list[str] = field(default_factory=list)
    a: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    b: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    radius: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tool: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))

    def set(self, name: str, a, b=None, radius: float | None = None, tool: bool = True) -> None:
        """Add or move a part (``b`` None: a sphere at ``a``)."""
        a = np.asarray(a, float)
        b = a if b is None else np.asarray(b, float)
        if name in self.names:
            i = self.names.index(name)
            self.a[i], self.b[i] = a, b
            if radius is not None:
                self.radius[i] = radius
            return
        self.names.append(name)
        self.a = np.vstack([self.a, a])
        self.b = np.vstack([self.b, b])
        self.radius = np.append(self.radius, float(radius if radius is not None else 0.0))
        self.tool = np.append(self.tool, bool(tool))

    def set_polyline(self, name: str, points, radius: float, tool: bool = True) -> None:
        """A polyline (e.g. the arm axis A, B, C, D) as parts ``name/0``, ``name/1``, ..."""
        pts = np.asarray(points, float)
        for i in range(len(pts) - 1):
            self.set(f'{name}/{i}', pts[i], pts[i + 1], radius, tool)

    def __len__(self) -> int:
        return len(self.names)


@dataclass
class ClearanceResult:
    distance: float          # m, from the surfaces; +inf when there is no person
    link: int                # index of the closest arm segment (last = tool), -1 if none
    part: str                # name of the closest person part


def arm_clearance(points: np.ndarray, link_radius: float, tool_radius: float,
                  person: Person) -> ClearanceResult:
    """Clearance between the arm given by its chain points (base_link ... tool0, tcp;
    see module doc) and ``person``."""
    if len(person) == 0:
        return ClearanceResult(float('inf'), -1, '')
    p0, p1 = points[:-1], points[1:]
    d = segment_distances(p0, p1, person.a, person.b)
    d -= person.radius[None, :]
    d[:-1] -= link_radius
    d[-1] -= tool_radius
    d[-1, ~person.tool] = np.inf
    i, k = divmod(int(d.argmin()), d.shape[1])
    return ClearanceResult(float(d[i, k]), int(i), person.names[k])
