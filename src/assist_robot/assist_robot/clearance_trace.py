"""Whole-arm clearance over a whole trajectory, with the closest points: what
:func:`assist_robot.clearance.arm_clearance` gives for one configuration, for every tick
at once and for every (arm segment, person part) pair, so a contact can be located and
its points' velocities taken.

Inputs per tick k (n ticks): the arm's chain points (n, 9, 3) of
:meth:`RobotModel.capsule_points` (base_link, six joint origins, tool0, tcp [m]), and
the person as m capsules with end points a, b (n, m, 3) [m], radii (m,) and tool flags
(m,). Segment i of the arm joins chain points i and i + 1 (i = 0 .. 7; i = 7 is the tool
tool0 -> tcp). For each pair the closest points of the two axes are

    P = p0 + s (p1 - p0),   Q = q0 + t (q1 - q0),   s, t in [0, 1]

(Ericson, Real-Time Collision Detection 5.1.9, the same clamped closed form as
:func:`assist_robot.clearance.segment_distances`, here on aligned pairs), and the
clearance is |P - Q| - r_link - r_part [m, negative = overlap], r_link = ``link_radius``
for i < 7 and ``tool_radius`` for the tool; tool pairs with parts flagged ``tool=False``
are +inf (the dressing ring around the arm, the box held by the hand), as ik_node has it.
Round-off: the distances agree with ``segment_distances`` to ~1e-9 m.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_EPS = 1e-12


def closest_points(p0, p1, q0, q1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(distance, s, t) of the closest points of segments p0-p1 and q0-q1, element-wise
    over broadcast shapes (..., 3) -> (...); see the module doc."""
    d1, d2 = p1 - p0, q1 - q0
    r = p0 - q0
    a = np.einsum('...i,...i->...', d1, d1)
    e = np.einsum('...i,...i->...', d2, d2)
    b = np.einsum('...i,...i->...', d1, d2)
    c = np.einsum('...i,...i->...', d1, r)
    f = np.einsum('...i,...i->...', d2, r)
    a, e, b, c, f = np.broadcast_arrays(a, e, b, c, f)
    denom = a * e - b * b
    s = np.where(denom > _EPS, (b * f - c * e) / np.maximum(denom, _EPS), 0.0)
    s = np.clip(s, 0.0, 1.0)
    t = np.where(e > _EPS, (b * s + f) / np.maximum(e, _EPS), -1.0)     # a point: the t < 0 branch
    t_c = np.clip(t, 0.0, 1.0)
    s = np.where(t != t_c, np.clip((b * t_c - c) / np.maximum(a, _EPS), 0.0, 1.0), s)
    diff = r + s[..., None] * d1 - t_c[..., None] * d2
    return np.sqrt(np.einsum('...i,...i->...', diff, diff)), s, t_c


@dataclass
class ClearanceTrace:
    """Clearance of every arm segment to every person part at every tick."""

    distance: np.ndarray     # (n, 8, m) m, surface to surface (inf: pair not checked)
    s: np.ndarray            # (n, 8, m) closest point's parameter on the arm segment
    t: np.ndarray            # (n, 8, m) closest point's parameter on the part's axis
    names: list[str]         # (m,) the parts

    @property
    def minimum(self) -> np.ndarray:
        """(n,) the whole-arm clearance of each tick (+inf without a person)."""
        if self.distance.shape[2] == 0:
            return np.full(self.distance.shape[0], np.inf)
        return self.distance.reshape(len(self.distance), -1).min(axis=1)


def clearance_trace(points: np.ndarray, link_radius: float, tool_radius: float,
                    part_a: np.ndarray, part_b: np.ndarray, part_radius, part_tool) -> ClearanceTrace:
    """The trace of ``points`` (n, 9, 3) against the person capsules ``part_a``, ``part_b``
    (n, m, 3), ``part_radius`` (m,), ``part_tool`` (m,) bool; names are left to the caller."""
    pts = np.asarray(points, float)
    pa, pb = np.asarray(part_a, float), np.asarray(part_b, float)
    rad = np.asarray(part_radius, float)
    tool = np.asarray(part_tool, bool)
    p0, p1 = pts[:, :-1, None, :], pts[:, 1:, None, :]            # (n, 8, 1, 3)
    d, s, t = closest_points(p0, p1, pa[:, None, :, :], pb[:, None, :, :])
    d = d - rad[None, None, :]
    d[:, :-1, :] -= link_radius
    d[:, -1, :] -= tool_radius
    d[:, -1, ~tool] = np.inf
    return ClearanceTrace(d, s, t, [])
