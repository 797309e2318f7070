"""Performance metrics of the glass task (thesis §2.2.3), on arrays from `assist sim` or
recorded from the ROS graph.

With e_k = r(t_k) − x(t_k) [m] at the sample times t_k [s]:

- ``ei_max_m``      = max_k |e_k|                        (Ei_max; thesis value eq. 2.85)
- ``e_cum_m2``      = Σ_k e_k²                           (E_cum as the thesis computes it;
                                                         depends on the sample count;
                                                         thesis values eq. 2.81, eq. 2.86)
- ``e_cum_int_m2s`` = ∫ e² dt (trapezoid)                (independent of the sample rate)
- ``overshoot_m``   = max(0, max_k sgn(x_f)(x_k − x_f))   (O_max, beyond the final reference x_f;
                                                         thesis values eq. 2.82, eq. 2.87)
- ``theta_max_rad`` = max_k |θ_k|                        (θ_max(MPC); eq. 2.83, eq. 2.88)
- ``rise_time_s``   = t(95 % of x_f) − t(5 % of x_f), first crossings, linearly
                      interpolated; ``None`` unless ``step`` (R_t5%; eq. 2.84)
- ``max_speed_mps`` = max_k |ẋ_k| (ẋ given, or np.gradient of x)
- ``spilled``       = any |θ_k| > θ_max
- ``solve_time_p99_ms`` = 99th percentile of the solve times given (``None`` if none)
- ``completion_time_s`` = first time after which |x − x_f| ≤ ``arrive_tol_m`` for the rest
                      of the record (``None`` if never); ``success`` = arrived and not spilled.
"""
from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np


def _first_crossing(t: np.ndarray, y: np.ndarray, level: float) -> Optional[float]:
    idx = np.nonzero(y >= level)[0]
    if idx.size == 0:
        return None
    k = int(idx[0])
    if k == 0:
        return float(t[0])
    y0, y1 = y[k - 1], y[k]
    return float(t[k - 1] + (level - y0) / (y1 - y0) * (t[k] - t[k - 1]))


def glass_metrics(t: Sequence[float], x: Sequence[float], theta: Sequence[float],
                  reference: Sequence[float], *, x_final: float, theta_max: float,
                  step: bool, xdot: Optional[Sequence[float]] = None,
                  solve_times_s: Optional[Sequence[float]] = None,
                  arrive_tol_m: float = 0.02) -> dict[str, Any]:
    """Metrics of one run (see the module doc).

    ``t`` [s] task time of each sample, ``x`` [m] glass position along the carrying axis
    relative to the start (from /glass/joint_states ``glass_x``), ``theta`` [rad] slosh angle
    (``slosh_theta``), ``reference`` [m] the user's reference at the same times (e.g. the
    true hand x minus ``glass.start`` x, interpolated to ``t``), ``x_final`` [m] its final value,
    ``theta_max`` [rad] the spill angle, ``step``: whether the reference is a step (rise
    time). ``xdot`` [m/s] if recorded (joint velocity), else differentiated from ``x``.
    Raises ValueError on mismatched, empty or non-finite arrays.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    th = np.asarray(theta, float)
    r = np.asarray(reference, float)
    n = t.size
    if n < 2 or x.shape != (n,) or th.shape != (n,) or r.shape != (n,):
        raise ValueError(f'need >= 2 samples of equal length; got t {t.shape}, x {x.shape}, '
                         f'theta {th.shape}, reference {r.shape}')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x)) and np.all(np.isfinite(th))
            and np.all(np.isfinite(r))):
        raise ValueError('metrics arrays contain NaN or infinity')
    if np.any(np.diff(t) <= 0):
        raise ValueError('sample times must increase strictly')
    v = np.gradient(x, t) if xdot is None else np.asarray(xdot, float)
    e = r - x
    sgn = 1.0 if x_final >= 0 else -1.0
    rise = None
    if step and x_final != 0:
        y = sgn * x / abs(x_final)
        t5, t95 = _first_crossing(t, y, 0.05), _first_crossing(t, y, 0.95)
        rise = None if t5 is None or t95 is None else t95 - t5
    near = np.abs(x - x_final) <= arrive_tol_m
    completion = None
    if near[-1]:
        far = np.nonzero(~near)[0]
        completion = float(t[far[-1] + 1]) if far.size else float(t[0])
    spilled = bool(np.any(np.abs(th) > theta_max))
    st = np.asarray(solve_times_s if solve_times_s is not None else [], float)
    return {
        'ei_max_m': float(np.max(np.abs(e))),
        'e_cum_m2': float(np.sum(e * e)),
        'e_cum_int_m2s': float(np.trapezoid(e * e, t)),
        'overshoot_m': float(max(0.0, np.max(sgn * (x - x_final)))),
        'theta_max_rad': float(np.max(np.abs(th))),
        'rise_time_s': rise,
        'max_speed_mps': float(np.max(np.abs(v))),
        'spilled': spilled,
        'solve_time_p99_ms': float(np.percentile(st, 99) * 1e3) if st.size else None,
        'solve_time_median_ms': float(np.median(st) * 1e3) if st.size else None,
        'final_error_m': float(abs(x[-1] - x_final)),
        'completion_time_s': completion,
        'success': bool(completion is not None and not spilled),
    }
