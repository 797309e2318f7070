"""What a Dask worker runs: a batch of trials through the task's ``simulate(params)``.

Each trial is the base scenario's tree (cached per process) with the trial's overrides,
validated by the task's schema, then run by the same core as ``assist sim``
(``SIMULATORS`` in :mod:`assist_bringup.cli`) and scored by
:func:`assist_common.results.finalize`. Feeding and dressing trials then put the arm in
(:mod:`.arm_check`: the tcp trace through ik_node's tracker on a mock UR, whole-arm contacts
and who caused them, the failure cause): their ``success`` and ``collision`` are judged
where the arm is, the sim's own planned-point verdict stays as ``planned_collision``. Transport and glass
trials get their failure cause and solvability from :mod:`.carry_causes`. One table row per trial (:data:`METRICS` columns);
a scene the schema refuses (a cross-key design rule) is a row with ``valid`` false, a
simulator exception a row with ``error`` set — neither counts in the rates. ``cpu_s`` is
the trial's CPU time (the only column that differs between two runs of the same trials).
Importable on any worker whose ``sys.path`` holds the workspace (the venv's ``.pth``).
"""
from __future__ import annotations

import copy
import functools
import importlib
import math
import time
from typing import Any, Iterable

from assist_common.params.registry import ParamError, _set_dotted, _validate, scenario_tree
from assist_common.results import finalize

from . import arm_check, carry_causes
from .trials import Trial

#: The task's metric columns, in table order: (column, metrics key or callable).
METRICS: dict[str, tuple[str, ...]] = {
    'feeding': ('collision', 'clearance_m', 'min_clearance_hand_m', 'min_clearance_head_m',
                'final_distance_m', 'path_length_m', 'escape_activations') + arm_check.COLUMNS,
    'dressing': ('collision', 'clearance_m', 'max_axis_distance_m', 'final_distance_DT_m',
                 'path_length_m') + arm_check.COLUMNS,
    'transport': ('max_error_m', 'rms_error_m', 'max_error_dropout_m', 'jerk_rms', 'max_error_outside_dropout_m',
                  'partner_stops', 'blind_ticks') + carry_causes.COLUMNS,
    'glass': ('spilled', 'theta_max_rad', 'ei_max_m', 'overshoot_m', 'max_speed_mps', 'fallbacks', 'infeasible',
              'accel_limit_mps2', 'reference_limited_steps') + carry_causes.COLUMNS,
}
#: Columns every row has, before the factors.
HEAD = ('trial', 'scene', 'option', 'seed', 'valid', 'error', 'success', 'completion_time_s')


def _simulators() -> dict[str, str]:
    from assist_bringup.cli import SIMULATORS
    return SIMULATORS


@functools.lru_cache(maxsize=16)
def _base_tree(task: str, scenario: str) -> dict:
    return scenario_tree(task, scenario)


def clearance(task: str, m: dict[str, Any]) -> float | None:
    """Feeding: the smallest surface distance to a hand or the head (m, negative inside);
    dressing: the ring's margin to the arm, allowed minus largest axis distance (m)."""
    if task == 'feeding':
        vals = [m.get('min_clearance_hand_m'), m.get('min_clearance_head_m')]
        vals = [v for v in vals if v is not None]
        return min(vals) if vals else None
    if task == 'dressing':
        a, d = m.get('allowed_axis_distance_m'), m.get('max_axis_distance_m')
        return a - d if a is not None and d is not None else None
    return None


def _plain(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def run_trial(task: str, trial: Trial) -> dict[str, Any]:
    """One table row."""
    t0 = time.process_time()
    row: dict[str, Any] = {'trial': trial.index, 'scene': trial.scene, 'option': trial.option or '',
                           'seed': trial.seed, 'valid': True, 'error': '', 'success': False,
                           'completion_time_s': None}
    row.update({k: _plain(v) for k, v in trial.values.items()})
    for c in METRICS[task]:
        row[c] = None
    try:
        tree = copy.deepcopy(_base_tree(task, trial.scenario))
        for k, v in trial.overrides.items():
            _set_dotted(tree, k, v, f'trial {trial.index}')
        params = _validate(task, tree, f'trial {trial.index}')
    except ParamError as exc:
        row.update(valid=False, error=str(exc))
        row['cpu_s'] = time.process_time() - t0
        return row
    try:
        sim = importlib.import_module(_simulators()[task])
        result = sim.simulate(params)
        m = finalize(task, trial.scenario, params.dt, result.metrics)
        if task in arm_check.TASKS:
            arm = arm_check.check(task, params, result)
            arm.pop('_contacts')
            if not arm['success']:
                m['completion_time_s'] = None
            m.update(arm)
        if task in carry_causes.TASKS:
            m.update(carry_causes.cause(task, params, m))
    except Exception as exc:  # a simulator bug is a finding: recorded, not fatal to the sweep
        row['error'] = f'{type(exc).__name__}: {exc}'
        row['cpu_s'] = time.process_time() - t0
        return row
    m['clearance_m'] = clearance(task, m)
    row['success'] = bool(m['success'])
    row['completion_time_s'] = m.get('completion_time_s')
    for c in METRICS[task]:
        row[c] = _plain(m.get(c))
    row['cpu_s'] = time.process_time() - t0
    return row


def run_batch(task: str, trials: Iterable[Trial]) -> list[dict[str, Any]]:
    """Rows of a batch of trials (what one Dask task runs)."""
    return [run_trial(task, t) for t in trials]
