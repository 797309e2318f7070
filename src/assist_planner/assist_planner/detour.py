"""A path from X to a goal around keep-out spheres (no ROS): the global half of the hybrid
feeding planner (the hybrid the thesis names as future work: a global planner whose path the field follows).

Keep-out spheres K_j = (C_j, ρ_j), ρ_j = R_j + m [m] (hand or head radius plus a clearance
margin). The path is the shortest one on a visibility graph:

- nodes: X, the goal G, and around each sphere the 14 points P = C_j + κ ρ_j d_i, d_i the
  unit vectors to the cube's faces and corners (neighbours 54.7° apart);
  κ = 1.15 ≥ 1/cos(27.4°) = 1.126, so the chord between two neighbouring points of one
  sphere stays outside it. Points inside another keep-out sphere are dropped;
- edges: every segment that meets no keep-out sphere: the distance from C_j to the segment,
  ‖C_j − (P_0 + t (P_1 − P_0))‖ with t the clamped projection, is ≥ ρ_j for every j. A sphere
  that already contains X (a hand came closer than the margin) is shrunk, for the edges from
  X, to the sphere through X: those edges may not go deeper toward the hand, only along or
  away from it; likewise one that contains G for the edges into G (the field's repulsion and
  the approach limit of :mod:`assist_planner.approach_limit` keep the spoon off the hand);
- Dijkstra from X to G (dense, :func:`_dijkstra`).

The result is exact on this graph, not the true shortest path: around one sphere it is
longer than the tangent path by the factor κ = 1.15 and the polygon's corners at most.
Cost: one vectorised segment-sphere test of every node pair (≤ 44 nodes for two hands and
the head) and one Dijkstra, ~0.5 ms. :func:`segment_clear` alone (straight path free?) is ~10 µs.
"""
from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


from . import vec3
from .vec3 import Vec

KAPPA = 1.15
SHRINK = 1.0 - 1e-9      # a sphere containing an end point is shrunk to just inside it
_DIRS = np.array([d for d in itertools.product((-1.0, 0.0, 1.0), repeat=3)
                  if sum(map(abs, d)) in (1.0, 3.0)], float)       # faces and corners
_DIRS /= np.linalg.norm(_DIRS, axis=1, keepdims=True)          # (14, 3)


@dataclass(frozen=True)
class KeepOut:
    """A sphere the path must not enter: centre [m], radius ρ = R + margin [m]."""

    center: Vec
    radius: float


def segment_distance(p0: Vec, p1: Vec, c: Vec) -> float:
    """Distance from point c to segment [p0, p1] [m]."""
    return vec3.norm(vec3.sub(c, vec3.closest_on_segment(p0, p1, c)))


def inside(p: Vec, k: KeepOut) -> bool:
    return vec3.norm(vec3.sub(p, k.center)) < k.radius


def segment_clear(p0: Vec, p1: Vec, keep: Sequence[KeepOut]) -> bool:
    """Whether [p0, p1] meets no keep-out sphere (one containing p0 or p1 shrunk to pass
    through it, as for the graph's edges from X and into G)."""
    for k in keep:
        radius = k.radius
        for end in (p0, p1):
            dist = vec3.norm(vec3.sub(end, k.center))
            if dist < radius:
                radius = dist * SHRINK
        if segment_distance(p0, p1, k.center) < radius:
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
    dc2 = ((around[:, None, :] - c[None, :, :]) ** 2).sum(axis=2)
    around = around[np.all(dc2 >= r[None, :] ** 2, axis=1)]       # drop points inside a keep-out
    pts = np.vstack([np.asarray(x, float), np.asarray(goal, float), around])    # 0 = X, 1 = G
    n = len(pts)
    # segment i -> j: P_i + t (P_j - P_i); squared distance of C to it, t clamped to [0, 1]:
    # |C - P_i|^2 - 2 t (C - P_i).d + t^2 |d|^2, t = (C - P_i).d / |d|^2
    pd = pts @ pts.T                                   # P_i . P_j
    sq = np.diag(pd).copy()                            # |P_i|^2
    dd = sq[:, None] + sq[None, :] - 2.0 * pd          # |d|^2
    pid = pd - sq[:, None]                             # P_i . d  (d = P_j - P_i)
    safe_dd = np.where(dd > 0.0, dd, 1.0)
    pc = pts @ c.T                                     # P_i . C_k, (n, m)
    free = np.ones((n, n), bool)
    for k in range(len(r)):
        cd = pc[None, :, k] - pc[:, None, k]           # C . d = C.P_j - C.P_i
        cpd = cd - pid                                 # (C - P_i) . d
        cp2 = (sq - 2.0 * pc[:, k] + c[k] @ c[k])[:, None]   # |C - P_i|^2
        t = np.clip(cpd / safe_dd, 0.0, 1.0)
        d2 = cp2 - 2.0 * t * cpd + t * t * dd
        blocked = d2 < r[k] * r[k]
        for end in (0, 1):                             # a sphere containing X (G): shrunk to it
            if cp2[end, 0] < r[k] * r[k]:
                inner = cp2[end, 0] * SHRINK * SHRINK
                blocked[end, :] = d2[end, :] < inner
                blocked[:, end] = d2[:, end] < inner
        if cp2[0, 0] < r[k] * r[k] and cp2[1, 0] < r[k] * r[k]:
            blocked[0, 1] = blocked[1, 0] = d2[0, 1] < min(cp2[0, 0], cp2[1, 0]) * SHRINK * SHRINK
        free &= ~blocked
    np.fill_diagonal(free, False)
    w = np.where(free, np.sqrt(np.maximum(dd, 0.0)), np.inf)
    pred = _dijkstra(w, 0, 1)
    if pred[1] < 0:
        return None
    path, i = [], 1
    while i != 0:
        path.append(i)
        i = int(pred[i])
    path.append(0)
    return [vec3.as_vec(pts[i]) for i in reversed(path)]


def _dijkstra(w: np.ndarray, source: int, target: int) -> np.ndarray:
    """Predecessors on the shortest paths from ``source`` (dense weights ``w``, inf = no
    edge), searched until ``target`` is settled: heap-based Dijkstra over the finite
    entries; for the ≤ 50 nodes here faster than scipy.sparse.csgraph's, whose input
    validation alone costs more than the search."""
    n = len(w)
    rows = [np.nonzero(np.isfinite(w[i]))[0].tolist() for i in range(n)]
    wl = w.tolist()
    dist = [math.inf] * n
    pred = np.full(n, -1)
    dist[source] = 0.0
    heap = [(0.0, source)]
    done = [False] * n
    while heap:
        d, i = heapq.heappop(heap)
        if done[i]:
            continue
        done[i] = True
        if i == target:
            break
        wi = wl[i]
        for j in rows[i]:
            nd = d + wi[j]
            if nd < dist[j]:
                dist[j] = nd
                pred[j] = i
                heapq.heappush(heap, (nd, j))
    return pred


def path_length(path: Sequence[Vec]) -> float:
    return sum(vec3.norm(vec3.sub(b, a)) for a, b in zip(path, path[1:]))
