"""Box co-transport metrics (contract keys), from arrays — the sim's or a graph recording's.

    compute(t, ee, hand_true, params) -> dict      # what `assist run` calls; the rest from params
    transport_metrics(t, ee, hand_true, offset, dropout=None, *, grid_dt=0.1,
                      path_end_s=None, settle_s=0.5, tolerance_final_m=0.02,
                      tolerance_max_m=0.1) -> dict

Inputs: ``t`` (n,) times [s] of task time (0 = /assist/start), increasing;
``ee`` (n, 3) end-effector (tcp) positions [m] in world (e.g. forward kinematics of
/joint_states); ``hand_true`` (n, 3) true hand centre at the same times [m];
``offset`` (3,) the box offset o [m]; ``dropout`` (t0, t1) [s] the window with no
measurement, or None. All series are first resampled (linear interpolation) on the
uniform grid t = 0, grid_dt, 2 grid_dt, ... ≤ t[-1], so a 500 Hz recording and the
10 Hz sim are scored the same way.

With e(t) = ‖ee(t) − (hand_true(t) + o)‖ on the grid:
- ``rms_error_m`` = sqrt(mean e²); ``max_error_m`` = max e;
- ``max_error_dropout_m`` = max e over t ∈ [t0, t1] (NaN without dropout);
- ``max_error_outside_dropout_m``: max e elsewhere;
- ``jerk_rms`` [m/s³] = sqrt(mean ‖Δ³ee / grid_dt³‖²) (third finite difference);
- ``lag_s``: the shift τ ∈ [0, 1] s minimising the RMS of ee(t) − o − hand_true(t − τ)
  while the hand moves (0.005 s resolution): the time lag of the imitation;
- ``placement_error_m``: ‖mean ee over the last ``settle_s`` − (final hand + o)‖;
- ``completion_time_s``: the first grid time ≥ ``path_end_s`` (default: when the true
  hand stops moving) from which the mean of ee over the trailing ``settle_s`` window
  (not reaching back before ``path_end_s``) stays within ``tolerance_final_m`` of
  hand + o up to the end of the record; None if never;
- ``success``: completed and max_error_m ≤ ``tolerance_max_m``.
"""
from __future__ import annotations

import math

import numpy as np


def _resample(t: np.ndarray, x: np.ndarray, grid: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(grid, t, x[:, i]) for i in range(x.shape[1])])


def imitation_lag(grid: np.ndarray, ee_minus_o: np.ndarray, hand: np.ndarray, moving: np.ndarray,
                  max_lag_s: float = 1.0, step_s: float = 0.005) -> float:
    """τ minimising RMS ‖ee(t) − o − hand(t − τ)‖ over the ``moving`` samples [s]."""
    if not np.any(moving):
        return float('nan')
    taus = np.arange(0.0, max_lag_s + 1e-12, step_s)
    tm = grid[moving]
    best, best_tau = math.inf, float('nan')
    for tau in taus:
        shifted = _resample(grid, hand, tm - tau)
        c = float(np.mean(np.sum((ee_minus_o[moving] - shifted) ** 2, axis=1)))
        if c < best - 1e-15:
            best, best_tau = c, float(tau)
    return best_tau


def transport_metrics(t, ee, hand_true, offset, dropout=None, *, grid_dt: float = 0.1,
                      path_end_s: float | None = None, settle_s: float = 0.5,
                      tolerance_final_m: float = 0.02, tolerance_max_m: float = 0.1) -> dict:
    """See the module docstring."""
    t = np.asarray(t, float).ravel()
    ee = np.asarray(ee, float).reshape(-1, 3)
    hand = np.asarray(hand_true, float).reshape(-1, 3)
    o = np.asarray(offset, float).reshape(3)
    if not (len(t) == len(ee) == len(hand)) or len(t) < 4:
        raise ValueError(f'need >= 4 samples of equal length, got t {len(t)}, ee {len(ee)}, hand {len(hand)}')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(ee)) and np.all(np.isfinite(hand))):
        raise ValueError('inputs must be finite')
    if np.any(np.diff(t) <= 0):
        raise ValueError('t must be strictly increasing')
    if not grid_dt > 0:
        raise ValueError('grid_dt must be > 0')
    start = max(t[0], 0.0)
    grid = start + np.arange(0, int(math.floor((t[-1] - start) / grid_dt + 1e-9)) + 1) * grid_dt
    E, Hh = _resample(t, ee, grid), _resample(t, hand, grid)
    err = np.linalg.norm(E - (Hh + o), axis=1)
    in_drop = np.zeros(len(grid), bool)
    if dropout is not None:
        d0, d1 = float(dropout[0]), float(dropout[1])
        in_drop = (grid >= d0 - 1e-9) & (grid <= d1 + 1e-9)
    jerk = np.diff(E, n=3, axis=0) / grid_dt ** 3 if len(grid) >= 4 else np.zeros((1, 3))
    speed = np.linalg.norm(np.gradient(Hh, grid_dt, axis=0), axis=1)
    moving = speed > 1e-6
    if path_end_s is None:
        path_end_s = float(grid[moving][-1]) if np.any(moving) else float(grid[0])
    # placement: mean of ee over the last settle_s (never reaching back before the path end)
    w = max(1, int(round(settle_s / grid_dt)))
    i_end = int(np.searchsorted(grid, path_end_s - 1e-9))
    csum = np.vstack([np.zeros(3), np.cumsum(E, axis=0)])
    completion = None
    placed_from = None
    for i in range(len(grid) - 1, i_end - 1, -1):
        lo = max(i - w + 1, i_end)
        mean_i = (csum[i + 1] - csum[lo]) / (i + 1 - lo)
        if np.linalg.norm(mean_i - (Hh[i] + o)) > tolerance_final_m:
            break
        placed_from = i
    if placed_from is not None:
        completion = float(grid[placed_from])
    lo = max(len(grid) - w, min(i_end, len(grid) - 1))
    mean_last = (csum[-1] - csum[lo]) / (len(grid) - lo)
    placement = float(np.linalg.norm(mean_last - (Hh[-1] + o)))
    max_err = float(err.max())
    return {
        'rms_error_m': float(np.sqrt(np.mean(err ** 2))),
        'max_error_m': max_err,
        'max_error_dropout_m': float(err[in_drop].max()) if np.any(in_drop) else float('nan'),
        'max_error_outside_dropout_m': float(err[~in_drop].max()) if np.any(~in_drop) else float('nan'),
        'jerk_rms': float(np.sqrt(np.mean(np.sum(jerk ** 2, axis=1)))),
        'lag_s': imitation_lag(grid, E - o, Hh, moving),
        'placement_error_m': placement,
        'completion_time_s': completion,
        'success': bool(completion is not None and max_err <= tolerance_max_m),
    }


def path_end_s(hand) -> float:
    """When the scripted hand path ends [s]: Σ‖leg‖ / speed (``hand``: the scenario's
    :class:`~assist_common.params.transport.HandPath`). Scoring knows the script; the
    controller does not (it ends the task from its input, :mod:`assist_estimator.placement`)."""
    return float(sum(np.linalg.norm(np.asarray(leg, float)) for leg in hand.legs) / hand.speed)


def compute(t, ee, hand_true, params) -> dict:
    """:func:`transport_metrics` with offset, dropout window, grid step, path end and
    tolerances taken from :class:`~assist_common.params.transport.TransportParams`
    (what ``assist run`` calls on arrays recorded from the graph). Samples before
    task time 0 are dropped."""
    p = params
    t = np.asarray(t, float).ravel()
    keep = t >= 0
    h = p.hand
    dropout = ((h.dropout_start_s, h.dropout_start_s + h.dropout_samples / h.sample_rate_hz)
               if h.dropout_samples else None)
    path_end = path_end_s(h)
    m = transport_metrics(t[keep], np.asarray(ee, float)[keep], np.asarray(hand_true, float)[keep],
                          p.box.offset, dropout, grid_dt=p.dt, path_end_s=path_end,
                          settle_s=p.imitation.settle_s, tolerance_final_m=p.imitation.tolerance_final_m,
                          tolerance_max_m=p.imitation.tolerance_max_m)
    m['mode'] = p.imitation.mode
    return m
