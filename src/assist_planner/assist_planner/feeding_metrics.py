"""Feeding metrics (contract keys) from arrays — from `assist sim` or recorded from the graph.

    compute(t, ee_xyz, right_hand_xyz, left_hand_xyz, params, *,
            head_xyz=None, escape_activations=0, velocity=None) -> dict

- ``t`` (n,) task time [s]; ``ee_xyz`` (n, 3) end-effector (tcp) positions [m];
  ``right_hand_xyz`` / ``left_hand_xyz`` (n, 3) hand centres at the same times [m]
  (e.g. the /human/truth streams interpolated onto t); ``head_xyz`` (n, 3) or None
  (then the head centre of ``params``); ``params`` a FeedingParams; ``velocity``
  (n, 3) commanded velocities [m/s] for the peak speed (else finite differences).
- success: ‖B − X‖ ≤ b at some sample and no collision; completion_time_s = the first
  such t (None when not successful); reach_time_s = that t even after a collision.
- final_distance_m = ‖B − X‖ at completion (or at the last sample when not completed).
- clearances are distances from the sphere surfaces, negative inside; collision: the
  end-effector point enters a hand sphere or the head sphere (thesis-notes), over the
  samples up to completion.
- path_length_m, rms_jerk_mps3, peak_speed_mps up to completion (or the end).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .smoothness import path_length, peak_speed, rms_jerk


def _clearance(ee: np.ndarray, centres: np.ndarray, radius: float) -> np.ndarray:
    return np.linalg.norm(ee - centres, axis=1) - radius


def compute(t, ee_xyz, right_hand_xyz, left_hand_xyz, params, *, head_xyz=None,
            escape_activations: int = 0, velocity=None) -> dict[str, Any]:
    t = np.asarray(t, float)
    ee = np.asarray(ee_xyz, float).reshape(-1, 3)
    if len(t) != len(ee) or len(t) == 0:
        raise ValueError(f't ({len(t)}) and ee_xyz ({len(ee)}) must have the same, non-zero length')
    rh = np.broadcast_to(np.asarray(right_hand_xyz, float), ee.shape)
    lh = np.broadcast_to(np.asarray(left_hand_xyz, float), ee.shape)
    head = np.broadcast_to(np.asarray(params.human.head.center if head_xyz is None else head_xyz, float),
                           ee.shape)
    goal = np.asarray(params.path.goal, float)
    dist = np.linalg.norm(ee - goal, axis=1)
    hit = np.nonzero(dist <= params.path.tolerance_m)[0]
    end = int(hit[0]) if len(hit) else len(t) - 1
    sl = slice(0, end + 1)
    c_r = _clearance(ee[sl], rh[sl], params.human.right_hand.radius)
    c_l = _clearance(ee[sl], lh[sl], params.human.left_hand.radius)
    c_h = _clearance(ee[sl], head[sl], params.human.head.radius)
    min_hand = float(min(c_r.min(), c_l.min()))
    min_head = float(c_h.min())
    vel = None if velocity is None else np.asarray(velocity, float)[sl]
    collision = bool(min_hand < 0.0 or min_head < 0.0)
    return {
        'success': bool(len(hit)) and not collision,
        'completion_time_s': float(t[end]) if len(hit) and not collision else None,
        'final_distance_m': float(dist[end]),
        'collision': collision,
        'reach_time_s': float(t[end]) if len(hit) else None,
        'min_clearance_hand_m': min_hand,
        'min_clearance_head_m': min_head,
        'min_clearance_right_hand_m': float(c_r.min()),
        'min_clearance_left_hand_m': float(c_l.min()),
        'path_length_m': path_length(ee[sl]),
        'escape_activations': int(escape_activations),
        'rms_jerk_mps3': rms_jerk(t[sl], ee[sl]),
        'peak_speed_mps': peak_speed(t[sl], ee[sl], vel),
    }
