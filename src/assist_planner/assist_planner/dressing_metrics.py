"""Dressing metrics (contract keys) from arrays — from `assist sim` or recorded from the graph.

    compute(t, ring_xyz, arm_points, params, *, velocity=None, tol_m=1e-6) -> dict

- ``t`` (n,) [s]; ``ring_xyz`` (n, 3) ring centre X (the tcp) [m]; ``arm_points``
  (n, 4, 3) the true axis key points A, B, C, D at the same times (/human/truth/arm_axis/path),
  or (4, 3) for a static arm; ``params`` a DressingParams; ``velocity`` (n, 3) commanded
  velocities for the peak speed.
- T_i = closest point of axis_i to X_i; completion when the arc length from T to D is
  ≤ ``tol_m`` (s = 1, the end of the thesis's loop); completion_time_s = first such t.
- max_axis_distance_m = max ‖X − T‖ up to completion; collision when it exceeds
  ring radius − arm radius (the ring touches the arm cylinder).
- final_distance_DT_m = ‖D − T‖ at completion (or the last sample).
- success = completed and no collision; path_length_m, rms_jerk_mps3, peak_speed_mps.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from . import vec3
from .arm_axis import ArmAxis
from .smoothness import path_length, peak_speed, rms_jerk


def compute(t, ring_xyz, arm_points, params, *, velocity=None, tol_m: float = 1e-6) -> dict[str, Any]:
    t = np.asarray(t, float)
    x = np.asarray(ring_xyz, float).reshape(-1, 3)
    if len(t) != len(x) or len(t) == 0:
        raise ValueError(f't ({len(t)}) and ring_xyz ({len(x)}) must have the same, non-zero length')
    pts = np.asarray(arm_points, float)
    if pts.shape == (4, 3):
        pts = np.broadcast_to(pts, (len(t), 4, 3))
    if pts.shape != (len(t), 4, 3):
        raise ValueError(f'arm_points must be (4, 3) or (n, 4, 3), got {pts.shape}')
    dist, to_d, dt_dist = np.empty(len(t)), np.empty(len(t)), np.empty(len(t))
    static = np.all(pts == pts[0])
    axis = ArmAxis.from_points(pts[0])
    for i in range(len(t)):
        if not static and i:
            axis = ArmAxis.from_points(pts[i])
        cl = axis.closest(vec3.as_vec(x[i]))
        dist[i] = cl.distance
        to_d[i] = axis.length - cl.arc_length
        dt_dist[i] = vec3.norm(vec3.sub(axis.D, cl.point))
    hit = np.nonzero(to_d <= tol_m)[0]
    end = int(hit[0]) if len(hit) else len(t) - 1
    sl = slice(0, end + 1)
    gap = params.ring.radius - params.arm.radius
    max_d = float(dist[sl].max())
    collision = max_d > gap
    vel = None if velocity is None else np.asarray(velocity, float)[sl]
    return {
        'success': bool(len(hit)) and not collision,
        'completion_time_s': float(t[end]) if len(hit) and not collision else None,
        'final_distance_DT_m': float(dt_dist[end]),
        'collision': bool(collision),
        'max_axis_distance_m': max_d,
        'path_length_m': path_length(x[sl]),
        'reach_time_s': float(t[end]) if len(hit) else None,
        'allowed_axis_distance_m': gap,
        'rms_jerk_mps3': rms_jerk(t[sl], x[sl]),
        'peak_speed_mps': peak_speed(t[sl], x[sl], vel),
    }
