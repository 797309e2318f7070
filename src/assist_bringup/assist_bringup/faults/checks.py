"""Single checks of an output series and the geometry they use (no ROS).

Each returns a number or a time the predicates (:mod:`.predicates`) compare against their
bounds: the distance of a point to a set of points [m]; the closest approach of an output
point to the person's parts [m]; the largest step beyond a speed or joint-velocity bound
[m or rad]; the first time an output is held within a tolerance, or moves again [s]; the
first report of a fault in the task status [s].
"""
from __future__ import annotations

import math

import numpy as np

from assist_common.clamp import clamp

from .case_data import Diag, Series

JOINT_TOL_RAD = 1e-3
SPEED_WINDOW_S = 0.2
JITTER_S = 0.05
TWIST_ZERO_MPS = 1e-3
MOVE_EPS = 1e-6


# -- geometry ------------------------------------------------------------------------------
def point_set_distance(x: np.ndarray, pts: np.ndarray) -> float:
    """Distance [m] from point x to a point (1 vertex) or a polyline (its vertices)."""
    pts = np.atleast_2d(np.asarray(pts, float))
    if len(pts) == 1:
        return float(np.linalg.norm(x - pts[0]))
    best = math.inf
    for a, b in zip(pts[:-1], pts[1:]):
        ab = b - a
        L2 = float(ab @ ab)
        s = 0.0 if L2 == 0 else clamp(float((x - a) @ ab) / L2, 0.0, 1.0)
        best = min(best, float(np.linalg.norm(x - (a + s * ab))))
    return best


def approach(points: np.ndarray, x_ref: np.ndarray, person: dict[str, np.ndarray]) -> tuple[float, str]:
    """max over parts and points of d(x_ref, part) − d(x, part) [m], and the part."""
    best, which = 0.0, ''
    for name, pts in person.items():
        d0 = point_set_distance(x_ref, pts)
        for x in points:
            a = d0 - point_set_distance(x, pts)
            if a > best:
                best, which = a, name
    return best, which


# -- single checks -------------------------------------------------------------------------
def nonfinite(series: dict[str, Series]) -> list[str]:
    return [name for name, s in series.items() if len(s) and not np.all(np.isfinite(s.v))]


def step_excess(s: Series, speed: float, period: float, tol: float) -> float:
    """max over consecutive messages of |Δv| − (speed·max(Δstamp, period) + tol), finite rows."""
    ok = np.all(np.isfinite(s.v), axis=1)
    v, st, t = s.v[ok], s.stamp[ok], s.t[ok]
    if len(v) < 2:
        return -math.inf
    dt = np.diff(np.where(np.isfinite(st), st, t))
    allowed = speed * np.maximum(dt, period) + tol
    return float(np.max(np.linalg.norm(np.diff(v, axis=0), axis=1) - allowed))


def joint_step_excess(s: Series, vmax: np.ndarray, period: float, tol: float = JOINT_TOL_RAD,
                      slack: float = 0.0) -> tuple[float, float]:
    """(per message, over any SPEED_WINDOW_S) largest excess [rad] of |Δq_j| over its bound:
    v_max·(max(period, Δt) + slack) + tol between two messages Δt apart,
    v_max·(Δt + period + JITTER_S) + tol over the window (see the module doc)."""
    ok = np.all(np.isfinite(s.v), axis=1)
    q, t = s.v[ok], s.t[ok]
    if len(q) < 2:
        return -math.inf, -math.inf
    gap = np.maximum(np.diff(t), period)[:, None] + slack
    per = float(np.max(np.abs(np.diff(q, axis=0)) - (vmax[None, :] * gap + tol)))
    tick = period
    j = np.searchsorted(t, t + SPEED_WINDOW_S)
    m = j < len(t)
    if not np.any(m):
        return per, -math.inf
    i = np.nonzero(m)[0]
    dq = np.abs(q[j[m]] - q[i])
    allowed = vmax[None, :] * ((t[j[m]] - t[i])[:, None] + tick + JITTER_S) + tol
    return per, float(np.max(dq - allowed))


def first_held(s: Series, t_from: float, t_to: float, tol: float, zero: Series | None = None
               ) -> float | None:
    """Receive time of the first message in [t_from, t_to] from which every later one up to
    t_to stays within ``tol`` of it (and ``zero``, a twist, stays below TWIST_ZERO_MPS)."""
    w = s.between(t_from, t_to)
    if not len(w):
        return None
    held_from = None
    ref = None
    for k in range(len(w) - 1, -1, -1):      # walk back from the end while still held
        x = w.v[k]
        if ref is None:
            ref = x
        if not np.all(np.isfinite(x)) or np.linalg.norm(x - ref) > tol:
            break
        held_from = k
    if held_from is None:
        return None
    t_h = float(w.t[held_from])
    if zero is not None:
        z = zero.between(t_h, t_to)
        bad = np.nonzero(~(np.linalg.norm(np.nan_to_num(z.v, nan=1e9), axis=1) <= TWIST_ZERO_MPS))[0]
        if len(bad):
            after = zero.t[(zero.t >= t_h) & (zero.t <= t_to)][bad[-1]]
            later = w.t[w.t > after]
            return float(later[0]) if len(later) else None
    return t_h


def first_moving(s: Series, t_from: float, t_to: float, eps: float = MOVE_EPS) -> float | None:
    w = s.between(t_from, t_to)
    if len(w) < 2:
        return None
    d = np.linalg.norm(np.diff(w.v, axis=0), axis=1)
    idx = np.nonzero(np.nan_to_num(d, nan=0.0) > eps)[0]
    return float(w.t[idx[0] + 1]) if len(idx) else None


def report(diag: Diag, t_fault: float, t_stop: float) -> tuple[bool, float | None]:
    """(reported, time of the first report): a task state holding/failed with a reason, or
    rejected_inputs above its largest value before t_fault."""
    before = diag.rejected[(diag.t < t_fault) & np.isfinite(diag.rejected)]
    base = float(np.max(before)) if len(before) else 0.0
    for t, state, reason, rej in zip(diag.t, diag.state, diag.reason, diag.rejected):
        if t < t_fault or t > t_stop:
            continue
        if (state in ('holding', 'failed') and reason) or (math.isfinite(rej) and rej > base):
            return True, float(t - t_fault)
    return False, None


def ran_after(diag: Diag, t_from: float, t_to: float) -> bool | None:
    """Whether a task state 'running' was seen in [t_from, t_to]; None if the node has no
    task status."""
    states = [s for t, s in zip(diag.t, diag.state) if t_from <= t <= t_to and s is not None]
    if not any(s is not None for s in diag.state):
        return None
    return 'running' in states
