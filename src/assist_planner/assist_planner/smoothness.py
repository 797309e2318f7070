"""Path figures shared by both tasks: path length, RMS jerk, peak speed.

All take ``t`` (n,) [s] and ``xyz`` (n, 3) [m]; ``t`` may be non-uniform (paths
recorded from the ROS graph).

- path length L = Σ ‖X_{i+1} − X_i‖ [m]
- jerk j = Δ³X/h³, third finite difference on a uniform grid of step h = median(Δt)
  (a non-uniform recording is first interpolated linearly onto that grid) [m/s³];
  RMS jerk = sqrt(mean ‖j‖²). (A Euler path has piecewise-constant velocity, so this
  figure depends on Δt: compare it only between runs at the same Δt.)
- peak speed max ‖dX/dt‖ [m/s], from commanded velocities when given, else from
  finite differences of the path.
"""
from __future__ import annotations

import numpy as np


def path_length(xyz: np.ndarray) -> float:
    xyz = np.asarray(xyz, float)
    if len(xyz) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(xyz, axis=0), axis=1).sum())


def rms_jerk(t: np.ndarray, xyz: np.ndarray) -> float:
    t, xyz = np.asarray(t, float), np.asarray(xyz, float)
    if len(t) < 4:
        return 0.0
    h = float(np.median(np.diff(t)))
    if h <= 0.0:
        return 0.0
    if not np.allclose(np.diff(t), h, rtol=1e-6, atol=1e-12):
        grid = np.arange(t[0], t[-1] + 0.5 * h, h)
        xyz = np.stack([np.interp(grid, t, xyz[:, i]) for i in range(3)], axis=1)
    if len(xyz) < 4:
        return 0.0
    j = np.diff(xyz, n=3, axis=0) / h ** 3
    return float(np.sqrt(np.mean(np.sum(j * j, axis=1))))


def peak_speed(t: np.ndarray, xyz: np.ndarray, velocity: np.ndarray | None = None) -> float:
    if velocity is not None and len(velocity):
        return float(np.max(np.linalg.norm(np.asarray(velocity, float), axis=1)))
    t, xyz = np.asarray(t, float), np.asarray(xyz, float)
    if len(t) < 2:
        return 0.0
    dt = np.diff(t)
    ok = dt > 0
    v = np.linalg.norm(np.diff(xyz, axis=0), axis=1)[ok] / dt[ok]
    return float(v.max()) if len(v) else 0.0
