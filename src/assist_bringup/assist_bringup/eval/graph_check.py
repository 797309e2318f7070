"""``assist eval --graph``: a few of the trials through ``assist run`` beside the sim.

Each trial of the sample (the first ones: with a comparison, scene 0 under every option,
then scene 1 ...) runs as ``python -m assist_bringup.cli run TASK --scenario BASE
--set K=V ... --json`` (this interpreter; one graph at a time: a graph takes most of this
machine), and its JSON line is scored like the sim's row: success, and collision (feeding,
dressing) or spill (glass). The sim's rates on the same trials are set beside the graph's;
a trial where they differ is listed (with the graph's whole-arm clearance and hold time,
which the sim does not have).
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from typing import Any, Optional, Sequence

from .stats import rate
from .table import EVENT
from .trials import Trial

RUN_MARGIN_S = 180.0       # beyond the scenario's time limit, for start-up and discovery


def command(task: str, trial: Trial) -> list[str]:
    """The ``assist run`` command line of one trial (values as JSON, which is YAML)."""
    cmd = [sys.executable, '-m', 'assist_bringup.cli', 'run', task, '--scenario', trial.scenario]
    for k, v in trial.overrides.items():
        cmd += ['--set', f'{k}={json.dumps(v)}']
    return cmd + ['--json']


def _last_json(stdout: str) -> Optional[dict[str, Any]]:
    for line in reversed(stdout.strip().splitlines()):
        try:
            obj = json.loads(line)
        except ValueError:
            continue
        if isinstance(obj, dict):
            return obj
    return None


def run_graph(task: str, trial: Trial, time_limit_s: float) -> dict[str, Any]:
    """One trial through the graph: its exit code and metrics (None when it crashed)."""
    t0 = time.perf_counter()
    try:
        p = subprocess.run(command(task, trial), capture_output=True, text=True,
                           timeout=time_limit_s + RUN_MARGIN_S)
        rc, metrics, err = p.returncode, _last_json(p.stdout), p.stderr.strip().splitlines()[-3:]
    except subprocess.TimeoutExpired:
        rc, metrics, err = None, None, ['timed out']
    return {'trial': trial.index, 'exit': rc, 'metrics': metrics if rc in (0, 1) else None,
            'stderr_tail': ' | '.join(err) if rc not in (0, 1) else '', 'wall_s': time.perf_counter() - t0}


def compare(task: str, trials: Sequence[Trial], sim_rows: Sequence[dict[str, Any]], time_limit_s: float,
            log=None) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Rows (sim beside graph, per trial) and the summary of the subset."""
    by_index = {r['trial']: r for r in sim_rows}
    ev = EVENT.get(task)
    rows = []
    for i, trial in enumerate(trials):
        g = run_graph(task, trial, time_limit_s)
        s = by_index[trial.index]
        m = g['metrics'] or {}
        row = {'trial': trial.index, 'scene': trial.scene, 'option': trial.option or '',
               'sim_success': s['success'], 'graph_exit': g['exit'],
               'graph_success': m.get('success') if g['metrics'] is not None else None,
               'sim_completion_time_s': s['completion_time_s'],
               'graph_completion_time_s': m.get('completion_time_s'),
               'graph_min_arm_clearance_m': m.get('min_arm_clearance_m'),
               'graph_controller_holding_s': m.get('controller_holding_s'),
               'graph_wall_s': round(g['wall_s'], 1), 'graph_error': g['stderr_tail']}
        if ev:
            row[f'sim_{ev[0]}'] = s.get(ev[0])
            row[f'graph_{ev[0]}'] = m.get(ev[0]) if g['metrics'] is not None else None
        if task in ('feeding', 'dressing'):
            row['sim_clearance_m'] = s.get('clearance_m')
        rows.append(row)
        if log:
            log(f'graph {i + 1}/{len(trials)}: trial {trial.index} ({trial.option or "-"}): sim '
                f'{"ok" if s["success"] else "fail"}, graph exit {g["exit"]} in {g["wall_s"]:.0f} s')
    ran_rows = [r for r in rows if r['graph_success'] is not None]
    sim_r = rate(r['sim_success'] for r in ran_rows)
    gr_r = rate(r['graph_success'] for r in ran_rows)
    summary: dict[str, Any] = {
        'trials': len(rows), 'ran': len(ran_rows), 'crashed': len(rows) - len(ran_rows),
        'sim_success_rate': sim_r.rate, 'sim_success_ci95': list(sim_r.ci95),
        'graph_success_rate': gr_r.rate, 'graph_success_ci95': list(gr_r.ci95),
        'agree': sum(1 for r in ran_rows if bool(r['sim_success']) == bool(r['graph_success'])),
        'differ': [r['trial'] for r in ran_rows if bool(r['sim_success']) != bool(r['graph_success'])],
    }
    if ev:
        summary[f'sim_{ev[1]}'] = rate(r[f'sim_{ev[0]}'] for r in ran_rows).rate
        summary[f'graph_{ev[1]}'] = rate(r[f'graph_{ev[0]}'] for r in ran_rows).rate
    return rows, summary


def markdown(task: str, rows: Sequence[dict[str, Any]], summary: dict[str, Any]) -> str:
    ev = EVENT.get(task)
    f = (lambda x: '–' if x is None else f'{100 * x:.0f} %')
    lines = [f"Sim beside graph on {summary['ran']} trials ({summary['crashed']} graph runs crashed): "
             f"success {f(summary['sim_success_rate'])} in `assist sim` vs {f(summary['graph_success_rate'])} "
             f"in `assist run`; {summary['agree']} of {summary['ran']} agree.", '',
             '| trial | option | sim success | graph exit | graph success |'
             + (f' sim {ev[0]} | graph {ev[0]} |' if ev else '') + ' graph whole-arm clearance m | graph hold s |',
             '|---|---|---|---|---|' + ('---|---|' if ev else '') + '---|---|']
    g = (lambda x: '–' if x is None else (f'{x:.3f}' if isinstance(x, float) else str(x)))
    for r in rows:
        lines.append(f"| {r['trial']} | {r['option'] or '–'} | {r['sim_success']} | {g(r['graph_exit'])} | "
                     f"{g(r['graph_success'])} |" + (f" {g(r[f'sim_{ev[0]}'])} | {g(r[f'graph_{ev[0]}'])} |" if ev else '')
                     + f" {g(r['graph_min_arm_clearance_m'])} | {g(r['graph_controller_holding_s'])} |")
    return '\n'.join(lines) + '\n'
