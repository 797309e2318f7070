"""A path from X to a goal around keep-out spheres (no ROS): the global half of the hybrid
feeding planner (the hybrid the thesis names as future work: a global planner whose path the field follows).

Keep-out spheres K_j = (C_j, ρ_j), ρ_j = R_j + m [m] (hand or head radius plus a clearance
margin). The path is the shortest one on a visibility graph:

- nodes: X, the goal G, and around each sphere the 26 points P = C_j + κ ρ_j d_i, d_i the
  unit vectors of the cube's faces, edges and corners (neighbours at most 45° apart);
  κ = 1.1 ≥ 1/cos(22.5°) = 1.082, so the chord between two neighbouring points of one sphere
  stays outside it. Points inside another keep-out sphere are dropped;
- edges: every segment that meets no keep-out sphere: the distance from C_j to the segment,
  ‖C_j − (P_0 + t (P_1 − P_0))‖ with t the clamped projection, is ≥ ρ_j for every j. A sphere
  that already contains X (a hand came closer than the margin) does not constrain the edges
  from X, and one that contains G does not constrain the edges into G: the path may then
  start or end inside that margin (the field's repulsion and the approach limit of
  :mod:`assist_planner.approach_limit` keep the spoon off the hand itself);
- Dijkstra (scipy.sparse.csgraph) from X to G.

The result is exact on this graph, not the true shortest path: around one sphere it is at
most the factor κ = 1.1 (plus the 45° polygon) longer than the tangent path. Cost: one
vectorised segment-sphere test of every node pair (≤ 80 nodes for two hands and the head)
and one Dijkstra, ~0.3 ms. :func:`segment_clear` alone (straight path free?) is ~10 µs.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.sparse.csgraph import dijkstra

from . import vec3
from .vec3 import Vec

KAPPA = 1.1
_DIRS = np.array([d for d in itertools.product((-1.0, 0.0, 1.0), repeat=3) if any(d)], float)
_DIRS /= np.linalg.norm(_DIRS, axis=1, keepdims=True)          # (26, 3)


@dataclass(frozen=True)
class KeepOut:
    """A sphere the path must not enter: centre [m], radius ρ = R + margin [m]."""

    center: Vec
    radius: float


def segment_distance(p0: Vec, p1: Vec, c: Vec) -> float:
    """Distance from point c to segment [p0, p1] [m]."""
    d = vec3.sub(p1, p0)
    dd = vec3.dot(d, d)
    t = 0.0 if dd == 0.0 else min(max(vec3.dot(vec3.sub(c, p0), d) / dd, 0.0), 1.0)
    return vec3.norm(vec3.sub(c, (p0[0] + t * d[0], p0[1] + t * d[1], p0[2] + t * d[2])))


def inside(p: Vec, k: KeepOut) -> bool:
    return vec3.norm(vec3.sub(p, k.center)) < k.radius


def segment_clear(p0: Vec, p1: Vec, keep: Sequence[KeepOut]) -> bool:
    """Whether [p0, p1] meets no keep-out sphere (those containing p0 or p1 excepted, as
    for the graph's edges from X and into G)."""
    for k in keep:
        if inside(p0, k) or inside(p1, k):
            continue
        if segment_distance(p0, p1, k.center) < k.radius:
            return False
    return True


def plan(x: Vec, goal: Vec, keep: Sequence[KeepOut]) -> list[Vec] | None:
    """Shortest path [X, ..., G] on the visibility graph (module doc); [X, G] when the
    straight segment is clear; None when the graph holds no path."""
    if segment_clear(x, goal, keep):
        return [x, goal]
    c = np.array([k.center for k in keep], float).reshape(-1, 3)
    r = np.array([k.radius for k in keep], float)
    around = (c[:, None, :] + KAPPA * r[:, None, None] * _DIRS[None, :, :]).reshape(-1, 3)
    # drop points inside any keep-out sphere
    dc = np.linalg.norm(around[:, None, :] - c[None, :, :], axis=2)
    around = around[np.all(dc >= r[None, :], axis=1)]
    pts = np.vstack([np.asarray(x, float), np.asarray(goal, float), around])    # 0 = X, 1 = G
    n = len(pts)
    p0 = pts[:, None, :]                       # (n, 1, 3)
    d = pts[None, :, :] - p0                   # (n, n, 3) segment i -> j
    dd = np.einsum('ijk,ijk->ij', d, d)
    free = np.ones((n, n), bool)
    ignore_x = np.linalg.norm(c - pts[0], axis=1) < r     # spheres containing X
    ignore_g = np.linalg.norm(c - pts[1], axis=1) < r     # spheres containing G
    for j in range(len(r)):
        cp = c[j] - p0                         # (n, 1, 3)
        with np.errstate(invalid='ignore', divide='ignore'):
            t = np.clip(np.einsum('ijk,ijk->ij', np.broadcast_to(cp, d.shape), d) / dd, 0.0, 1.0)
        t = np.nan_to_num(t)
        closest = p0 + t[:, :, None] * d
        blocked = np.linalg.norm(closest - c[j], axis=2) < r[j]
        if ignore_x[j]:
            blocked[0, :] = blocked[:, 0] = False
        if ignore_g[j]:
            blocked[1, :] = blocked[:, 1] = False
        free &= ~blocked
    np.fill_diagonal(free, False)
    weights = np.where(free, np.sqrt(dd), 0.0)       # dense input: 0 = no edge
    dist, pred = dijkstra(weights, directed=False, indices=0, return_predecessors=True)
    if not math.isfinite(dist[1]):
        return None
    path, i = [], 1
    while i != 0:
        path.append(i)
        i = int(pred[i])
    path.append(0)
    return [vec3.as_vec(pts[i]) for i in reversed(path)]


def path_length(path: Sequence[Vec]) -> float:
    return sum(vec3.norm(vec3.sub(b, a)) for a, b in zip(path, path[1:]))
