"""The commanded velocity's approach toward nearby obstacles, limited (no ROS).

For each obstacle j (centre C_j, radius R_j) at surface distance d_j = ‖C_j − X‖ − R_j [m],
with n_j = (C_j − X)/‖C_j − X‖ the direction toward it, the component of u along n_j is
capped:

    u · n_j ≤ a_j = max(d_j − d_stop, 0) / τ       [m/s]

d_stop [m] is where approach stops altogether (the clearance margin), τ [s] the time in
which the remaining gap may be closed (d_j − d_stop shrinks at most geometrically, with
time constant τ, so X alone never reaches d_stop). An excess is removed along n_j only, so
the tangential part and any motion away stay. The caps are applied one obstacle after the
other, twice (after the second pass a violation remains only where two obstacles lie on
opposite sides and both caps cannot hold; the remaining excess is then removed by scaling
u down until every cap holds). At d_j ≤ d_stop, u never moves X toward obstacle j: a
contact then comes from the obstacle moving, never from the spoon.
"""
from __future__ import annotations

from typing import Sequence

from . import vec3
from .vec3 import Vec


def limit_approach(x: Vec, u: Vec, obstacles: Sequence[tuple[Vec, float]], d_stop: float,
                   tau: float) -> tuple[Vec, bool]:
    """u with its approach toward every (centre, radius) in ``obstacles`` capped (module
    doc); returns (u', whether anything was cut)."""
    cut = False
    caps = []
    for c, radius in obstacles:
        dv = vec3.sub(c, x)
        dist = vec3.norm(dv)
        if dist == 0.0:
            caps.append(None)
            continue
        n = vec3.scale(dv, 1.0 / dist)
        caps.append((n, max(dist - radius - d_stop, 0.0) / tau))
    for _ in range(2):
        for cap in caps:
            if cap is None:
                continue
            n, a = cap
            excess = vec3.dot(u, n) - a
            if excess > 0.0:
                u = vec3.sub(u, vec3.scale(n, excess))
                cut = True
    worst = 1.0
    for cap in caps:
        if cap is None:
            continue
        n, a = cap
        along = vec3.dot(u, n)
        if along > a + 1e-12:
            worst = min(worst, a / along)
    if worst < 1.0:
        u = vec3.scale(u, max(worst, 0.0))
        cut = True
    return u, cut


def approach_speed(x: Vec, u: Vec, c: Vec) -> float:
    """u's component toward the point c [m/s] (negative: moving away)."""
    dv = vec3.sub(c, x)
    dist = vec3.norm(dv)
    return 0.0 if dist == 0.0 else vec3.dot(u, dv) / dist

