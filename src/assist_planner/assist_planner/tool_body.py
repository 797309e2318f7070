"""The rigid part of the arm that moves with the spoon, as the feeding planner sees it (no ROS).

The feeding planner commands the spoon point X at a fixed orientation (identity). Whatever
is rigid with the spoon — the holder from the spoon to the flange ``tool0`` and the flange
link back to the wrist-3 joint — then only translates with X: a point of it at offset o
(world axes) is at X + o whatever the joints do. That body is a polyline

    X + o_0, X + o_1, ..., X + o_m,     o_0 = 0,   segment i of radius r_i   [m]

(``planner.tool_body_points_m``, ``planner.tool_body_radii_m``; the feeding task's values
are the arm's own: ``assist_robot``'s tests check them against the UR model at the start
configuration).

Two views of a spherical obstacle (centre C, radius R) follow from it, both exact for a
translating body:

- **as seen by X** (:meth:`ToolBody.as_seen_by_x`): the body's point P nearest to C, on
  segment i, has surface distance ‖P − C‖ − R − r_i; the same distance and direction as X
  to the shifted sphere C' = C − (P − X) of radius R + r_i. A field or speed limit written
  for X against spheres (eq. 1.21's β, the approach limit) then acts on the body's nearest
  point, and moving X moves P equally;
- **in X's space** (:meth:`ToolBody.keep_out_spheres`): the body meets the sphere of radius
  ρ iff X lies in the capsules {C − o : o on segment i} of radius ρ + r_i. Each capsule is
  covered by spheres of radius √(ρ_i² + (δ/2)²) at spacing δ ≤ ρ_i / 2 along its axis
  (ρ_i = ρ + r_i; a union of such spheres contains the capsule, and overshoots its radius by
  at most 3 %), so a path planner for a point around spheres plans the whole body.

Parts of the arm that are not rigid with the spoon (the wrist-2 link, the forearm, the upper
arm) are ik_node's to watch (its clearance hold and speed and separation monitoring).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from . import vec3
from .vec3 import Vec


@dataclass(frozen=True)
class ToolBody:
    """Offsets o_0 = 0, ..., o_m [m] (world axes at the planner's orientation) and the m
    segment radii r_i [m] (module doc)."""

    offsets: tuple[Vec, ...]
    radii: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.offsets) < 2 or len(self.radii) != len(self.offsets) - 1:
            raise ValueError(f'a tool body needs m + 1 >= 2 points and m radii, got {len(self.offsets)} '
                             f'points and {len(self.radii)} radii')
        if any(abs(c) > 0.0 for c in self.offsets[0]):
            raise ValueError(f'the first point of a tool body is the spoon point itself (0, 0, 0), '
                             f'got {self.offsets[0]}')
        if any(not (math.isfinite(r) and r >= 0.0) for r in self.radii):
            raise ValueError(f'tool body radii must be finite and >= 0, got {self.radii}')

    @classmethod
    def from_params(cls, planner) -> 'ToolBody | None':
        """From ``planner.tool_body*`` (:class:`assist_common.params.feeding.FeedingPlanner`);
        None when ``planner.tool_body`` is off (the thesis: the spoon is a point)."""
        if not planner.tool_body:
            return None
        return cls(tuple(vec3.as_vec(p) for p in planner.tool_body_points_m),
                   tuple(float(r) for r in planner.tool_body_radii_m))

    def nearest(self, x: Vec, c: Vec) -> tuple[Vec, float]:
        """(P, r_i): the body's axis point of smallest surface distance ‖P − c‖ − r_i to
        ``c``, with X at ``x``, and the radius of its segment [m]."""
        best, best_s, best_r = x, math.inf, self.radii[0]
        for i, r in enumerate(self.radii):
            p = vec3.closest_on_segment(vec3.add(x, self.offsets[i]), vec3.add(x, self.offsets[i + 1]), c)
            surface = vec3.norm(vec3.sub(p, c)) - r
            if surface < best_s:
                best, best_s, best_r = p, surface, r
        return best, best_r

    def as_seen_by_x(self, x: Vec, center: Vec, radius: float) -> tuple[Vec, float]:
        """(C', R'): the sphere (``center``, ``radius``) shifted so that X's distance and
        direction to it are the body's nearest point's (module doc) [m]."""
        p, r = self.nearest(x, center)
        return vec3.sub(center, vec3.sub(p, x)), radius + r

    def keep_out_spheres(self, center: Vec, radius: float) -> list[tuple[Vec, float]]:
        """Spheres (centre, radius) [m] whose union contains every X at which the body comes
        within ``radius`` of ``center`` (module doc)."""
        out: list[tuple[Vec, float]] = []
        for i, r in enumerate(self.radii):
            rho = radius + r
            a = vec3.sub(center, self.offsets[i])
            b = vec3.sub(center, self.offsets[i + 1])
            length = vec3.norm(vec3.sub(b, a))
            n = max(1, math.ceil(length / (0.5 * rho))) if rho > 0.0 else 1
            delta = length / n
            big = math.sqrt(rho * rho + 0.25 * delta * delta)
            for k in range(n + 1):
                w = k / n
                out.append(((a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])), big))
        return out
