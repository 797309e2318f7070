"""The result of one task run (sim or graph) and the contract's metric keys."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

COMMON_KEYS = ('task', 'scenario', 'success', 'completion_time_s', 'dt_s')
TASK_KEYS: dict[str, tuple[str, ...]] = {
    'feeding': ('final_distance_m', 'collision', 'min_clearance_hand_m', 'min_clearance_head_m',
                'path_length_m', 'escape_activations'),
    'dressing': ('final_distance_DT_m', 'collision', 'max_axis_distance_m', 'path_length_m'),
    'transport': ('rms_error_m', 'max_error_m', 'max_error_dropout_m', 'jerk_rms'),
    'glass': ('ei_max_m', 'e_cum_m2', 'e_cum_int_m2s', 'overshoot_m', 'theta_max_rad',
              'rise_time_s', 'max_speed_mps', 'spilled', 'solve_time_p99_ms'),
}


@dataclass
class SimResult:
    """``metrics``: at least the task's contract keys plus ``success`` and
    ``completion_time_s``; ``trace``: time series for plots (arrays, SI units)."""

    metrics: dict[str, Any]
    trace: dict[str, np.ndarray] = field(default_factory=dict)


def _plain(v: Any) -> Any:
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else None
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v


def finalize(task: str, scenario: str, dt: float, metrics: dict[str, Any]) -> dict[str, Any]:
    """Metrics as the contract's JSON object: common keys first, plain Python types.
    Raises KeyError if a contract key is missing."""
    out = {'task': task, 'scenario': scenario}
    m = dict(metrics)
    m.setdefault('dt_s', dt)
    missing = [k for k in COMMON_KEYS[2:] + TASK_KEYS[task] if k not in m]
    if missing:
        raise KeyError(f'{task} metrics lack contract keys: {missing}')
    for k in COMMON_KEYS[2:] + TASK_KEYS[task]:
        out[k] = _plain(m.pop(k))
    out.update({k: _plain(v) for k, v in m.items()})
    return out
