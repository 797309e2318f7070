"""``assist sweep``: every scenario through ``assist sim`` and ``assist run``, side by side.

For each scenario of the selected tasks (default: all 28) and each of ``repeat`` sweeps, the
scenario runs once in the simulation (``assist sim TASK --scenario NAME --json``) and once as
its ROS 2 graph (``assist run ... --json``, optionally with ``--bag``), and once more in the
simulation at ``GRAPH_DT`` (0.01 s: the graph's controllers tick at 100 Hz, where the thesis
steps at its Δt). Two results *agree* when they have the same ``success`` and the same outcome
flag of the task (``collision`` for feeding and dressing, ``spilled`` for glass; transport has
none); a graph run that differs from the simulation at the thesis Δt but agrees with the one at
``GRAPH_DT`` is marked so (the step size explains the difference). Beside the outcome the
table keeps what the graph alone measures: the whole-arm clearance, and the loops' rates
(the slowest ik_node / ur_mock / slosh_mpc / glass_plant tick rate against nominal, the
largest lateness in periods), and below the table every loop of the graph (planners and
human_sim too) that had a tick more than two periods late (:func:`very_late_loops`).

Writes ``OUT/sweep.json`` (every run's metrics) and ``OUT/sweep.md`` (one row per scenario
and sweep). Exit 0 when every pair agrees, 1 otherwise.
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from assist_common.params.registry import SCENARIOS

#: The outcome flag compared besides ``success``, per task.
OUTCOME_FLAG = {'feeding': 'collision', 'dressing': 'collision', 'glass': 'spilled'}
#: Loops whose rate the table shows, with the figure it is held to (fraction of nominal).
RATE_GOALS = {'ik_node': 0.99, 'ur_mock': 0.99, 'slosh_mpc': 0.99, 'glass_plant': 0.99}
#: The step of the graph's controllers (100 Hz), for the second simulation.
GRAPH_DT = 0.01


def outcome(task: str, metrics: dict) -> dict:
    """What must agree: ``success`` and the task's outcome flag (None when not reported)."""
    out = {'success': metrics.get('success')}
    flag = OUTCOME_FLAG.get(task)
    if flag is not None:
        out[flag] = metrics.get(flag)
    return out


def differences(task: str, sim: dict, run: dict) -> list[str]:
    """Keys of :func:`outcome` on which the graph run and the simulation differ, as words."""
    a, b = outcome(task, sim), outcome(task, run)
    return [f'{k}: sim {a[k]}, graph {b[k]}' for k in a if a[k] != b[k]]


def loop_figures(metrics: dict) -> dict[str, dict]:
    """Per loop of :data:`RATE_GOALS` in the run: rate, nominal, share of nominal and the
    largest lateness in periods (from the run's ``loops``)."""
    out = {}
    for name, loop in (metrics.get('loops') or {}).items():
        if name not in RATE_GOALS or not loop.get('nominal_hz'):
            continue
        nominal = float(loop['nominal_hz'])
        rate = float(loop.get('rate_hz') or 0.0)
        out[name] = {'rate_hz': rate, 'nominal_hz': nominal, 'share': rate / nominal,
                     'late_periods_max': float(loop.get('lateness_max_ms', 0.0)) * 1e-3 * nominal,
                     'ok': rate >= RATE_GOALS[name] * nominal}
    return out


def very_late_loops(metrics: dict) -> dict[str, tuple[int, float, float, int | None]]:
    """Every loop of the run with ticks more than two periods late: {node: (how many, the
    largest lateness in periods, when it came in s after the loop's first tick, how many of
    them from task time 0 on (None: the node has no task clock, e.g. ur_mock))}."""
    out = {}
    for name, loop in (metrics.get('loops') or {}).items():
        if not isinstance(loop, dict) or not loop.get('nominal_hz') or not loop.get('late_ticks_2p'):
            continue
        task = loop.get('task_late_ticks_2p')
        out[name] = (int(loop['late_ticks_2p']),
                     float(loop.get('lateness_max_ms', 0.0)) * 1e-3 * float(loop['nominal_hz']),
                     float(loop.get('lateness_max_at_s', float('nan'))),
                     None if task is None else int(task))
    return out


@dataclass
class Row:
    task: str
    scenario: str
    sweep: int
    sim: dict
    run: dict
    run_exit: int
    seconds: float
    diffs: list[str] = field(default_factory=list)
    sim_graph_dt: dict = field(default_factory=dict)

    @property
    def agree(self) -> bool:
        return not self.diffs

    @property
    def agree_at_graph_dt(self) -> bool:
        return bool(self.sim_graph_dt) and not differences(self.task, self.sim_graph_dt, self.run)


def _assist(args: list[str], timeout: float) -> tuple[int, dict, str]:
    try:
        p = subprocess.run([sys.executable, '-m', 'assist_bringup.cli', *args], capture_output=True,
                           text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return 2, {}, f'timed out after {timeout:.0f} s'
    lines = p.stdout.strip().splitlines()
    try:
        return p.returncode, json.loads(lines[-1]), p.stderr[-1500:]
    except (IndexError, json.JSONDecodeError):
        return p.returncode, {}, p.stderr[-1500:]


def _fmt_time(m: dict) -> str:
    v = m.get('completion_time_s')
    return '–' if v is None or not m.get('success') else f'{v:.2f}'


def _fmt_clearance(m: dict) -> str:
    v = m.get('min_arm_clearance_m')
    return '–' if v is None else f'{v:.3f}'


def _fmt_loops(m: dict) -> str:
    figs = loop_figures(m)
    return ', '.join(f"{n} {f['rate_hz']:.0f}/{f['nominal_hz']:.0f} Hz (late ≤ {f['late_periods_max']:.1f} T)"
                     for n, f in sorted(figs.items())) or '–'


def markdown(rows: list[Row]) -> str:
    lines = ['| task | scenario | sweep | `assist sim` (thesis Δt) success / time s '
             f'| `assist sim --dt {GRAPH_DT:g}` | `assist run` success / time s '
             '| agree | whole-arm clearance m | loops: rate / nominal (largest lateness) |',
             '|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        if r.agree:
            verdict = 'yes'
        elif r.agree_at_graph_dt:
            verdict = f'with Δt {GRAPH_DT:g} (thesis Δt: ' + '; '.join(r.diffs) + ')'
        else:
            verdict = '**no**: ' + '; '.join(r.diffs)
        lines.append(f'| {r.task} | {r.scenario} | {r.sweep} | {r.sim.get("success")} / {_fmt_time(r.sim)} '
                     f'| {r.sim_graph_dt.get("success")} / {_fmt_time(r.sim_graph_dt)} '
                     f'| {r.run.get("success")} / {_fmt_time(r.run)} '
                     f'| {verdict} | {_fmt_clearance(r.run)} | {_fmt_loops(r.run)} |')
    n_agree = sum(r.agree for r in rows)
    n_dt = sum(r.agree_at_graph_dt and not r.agree for r in rows)
    slow = sorted({f'{r.task}/{r.scenario}: {n} {f["rate_hz"]:.0f} Hz' for r in rows
                   for n, f in loop_figures(r.run).items() if not f['ok']})
    n_loops = sum(len([v for v in (r.run.get('loops') or {}).values() if isinstance(v, dict) and 'rate_hz' in v])
                  for r in rows)
    very_late = [(r, n, v) for r in rows for n, v in sorted(very_late_loops(r.run).items())]
    late = [f'{r.task}/{r.scenario}: {n} {k}× (≤ {worst:.1f} T, at {at:.1f} s; '
            f'in the task {"?" if in_task is None else in_task})' for r, n, (k, worst, at, in_task) in very_late]
    in_task_loops = sum(1 for _, _, v in very_late if v[3])
    lines += ['', f'{n_agree} of {len(rows)} runs agree with the simulation at the thesis Δt, '
                  f'{n_dt} more with the simulation at Δt {GRAPH_DT:g}.',
              f'Loops below 99 % of nominal: {len(slow)}' + (' (' + '; '.join(slow) + ')' if slow else '') + '.',
              f'Loops (of {n_loops}, every node\'s) with a tick more than two periods late: {len(late)}'
              + (' (' + '; '.join(late) + ')' if late else '') + '.',
              f'Of those, with such a tick after task time 0: {in_task_loops} (ur_mock, the driver, '
              'has no task clock: "?").']
    return '\n'.join(lines) + '\n'


def sweep(tasks: list[str], repeat: int, out: Path, bag_dir: Path | None = None,
          scenarios: list[str] | None = None, timeout: float = 300.0) -> list[Row]:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
    jobs = [(k, t, s) for k in range(1, repeat + 1) for t in tasks for s in SCENARIOS[t]
            if not scenarios or s in scenarios]
    rows: list[Row] = []
    out.mkdir(parents=True, exist_ok=True)
    sims: dict[tuple[str, str], dict] = {}
    sims_dt: dict[tuple[str, str], dict] = {}
    with Progress(TextColumn('{task.description}'), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  transient=False) as bar:
        job = bar.add_task('sweep', total=len(jobs))
        for k, task, name in jobs:
            bar.update(job, description=f'sweep {k}/{repeat} {task}/{name}')
            if (task, name) not in sims:     # the simulation is deterministic: once is enough
                _, sims[(task, name)], _ = _assist(['sim', task, '--scenario', name, '--json'], timeout)
                _, sims_dt[(task, name)], _ = _assist(['sim', task, '--scenario', name, '--dt', str(GRAPH_DT),
                                                       '--json'], timeout)
            args = ['run', task, '--scenario', name, '--json']
            if bag_dir is not None:
                args += ['--bag', str(bag_dir / f'{task}_{name}_{k}')]
            t0 = time.monotonic()
            rc, run, err = _assist(args, timeout)
            if not run:
                run = {'success': None, 'error': err}
            row = Row(task, name, k, sims[(task, name)], run, rc, time.monotonic() - t0,
                      sim_graph_dt=sims_dt[(task, name)])
            row.diffs = differences(task, row.sim, row.run)
            rows.append(row)
            bar.console.print(f'{task}/{name} #{k}: ' + ('agree' if row.agree else 'DIFFER ' + '; '.join(row.diffs))
                              + f'  ({_fmt_loops(run)})', markup=False, highlight=False)
            (out / 'sweep.json').write_text(json.dumps([r.__dict__ | {'agree': r.agree,
                                                                   'agree_at_graph_dt': r.agree_at_graph_dt}
                                                        for r in rows], indent=1))
            (out / 'sweep.md').write_text(markdown(rows))
            bar.advance(job)
    return rows


def main(args) -> int:
    tasks = args.tasks or list(SCENARIOS)
    for t in tasks:
        if t not in SCENARIOS:
            print(f'assist: unknown task {t!r} (one of {", ".join(SCENARIOS)})', file=sys.stderr)
            return 2
    out = Path(args.out)
    rows = sweep(tasks, args.repeat, out, Path(args.bag) if args.bag else None, args.scenario)
    print(f'{sum(r.agree for r in rows)} of {len(rows)} agree; table in {out / "sweep.md"}')
    if args.json:
        print(json.dumps({'runs': len(rows), 'agree': sum(r.agree for r in rows),
                          'differ': [f'{r.task}/{r.scenario}#{r.sweep}' for r in rows if not r.agree]}))
    return 0 if all(r.agree for r in rows) else 1
