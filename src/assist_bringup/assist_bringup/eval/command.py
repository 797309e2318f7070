"""``assist eval TASK --trials N [--seed S] [--set K=V]... [--vary K=LO:HI]... [--graph]
[--scheduler ADDRESS] [--workers W] [--distribution FILE] [--out DIR] [--json]``.

Draws N trials of the task's scene distribution (``config/distributions/<task>.yaml``, or
``--distribution``; ``--set``/``--vary`` change it, checked against the task's schema), runs
them on Dask (:mod:`.runner`), and writes into ``DIR/<task>/`` (default ``report/eval``):
``results.csv`` (one row per trial), ``summary.json``, ``README.md`` (tables) and the curves
(PNG). ``--graph`` also runs the first ``--graph-trials`` trials (default: the
distribution's ``graph_trials``) through ``assist run``, one at a time, and sets the sim's
rates beside the graph's (``graph.csv``, ``graph.md``).

Exit: 0 every trial ran (the success rate is the measurement, not a verdict), 1 some trial
raised inside the simulator (its row has ``error``), 2 bad arguments (unknown key: named) or
the cluster could not be used. With ``--json`` the last stdout line is the summary: ``task,
trials, seed, success_rate, success_ci95`` (Wilson), ``collision_rate`` (feeding, dressing:
any contact of the arm or tool, whole arm included) or ``spill_rate`` (glass), for feeding and
dressing ``robot_contact_rate``, ``failure_causes`` ({cause: count}) and
``solvable_success_rate``, ``by_option`` (the same keys per compared option), ``table`` (the
CSV's path), then the rest.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

from assist_common.params.registry import ParamError, check_task, load_scenario, parse_set

from . import curves, graph_check, runner, table
from .distributions import load_distribution
from .trials import make_trials
from .vary import parse_vary, with_command_line


def _log(msg: str) -> None:
    print(f'[assist eval] {msg}', file=sys.stderr, flush=True)


def build(task: str, distribution: str | None, sets: list[str] | None, varies: list[str] | None):
    """The distribution with the command line applied; raises ParamError."""
    check_task(task)
    dist = load_distribution(task, distribution)
    s, v = parse_set(sets or []), parse_vary(varies or [])
    if s or v:
        dist = with_command_line(task, dist, s, v, source=str(distribution or f'distribution {task}'))
    return dist


def evaluate(task: str, dist, *, trials: int, seed: int, out: Path, scheduler: str | None = None,
             workers: int | None = None, progress: bool = True, graph: bool = False,
             graph_trials: int | None = None, names=None, client=None, log=_log) -> dict[str, Any]:
    """Run, write the table, summary and curves into ``out``; the summary. ``client``: an
    open Dask client to use instead of a new cluster."""
    trial_list = make_trials(task, dist, trials, seed)
    rows, info = runner.run(task, trial_list, scheduler=scheduler, workers=workers, progress=progress,
                            client=client)
    out.mkdir(parents=True, exist_ok=True)
    for old in [*out.glob('*.png'), out / 'graph.csv', out / 'graph.md']:   # the folder holds one run
        old.unlink(missing_ok=True)
    path = table.write_csv(out / 'results.csv', table.columns(task, dist), rows)
    summary = table.summarize(task, dist, rows, seed=seed, table=str(path))
    summary.update(run=info.as_dict, trials_per_s=len(rows) / info.wall_s if info.wall_s > 0 else None)
    curves.write_all(task, dist, summary, rows, out, names)
    md = [f'# `assist eval {task}`: {len(rows)} trials, seed {seed}', '',
          f"{info.engine}, {info.wall_s:.1f} s ({summary['trials_per_s']:.1f} trials/s, "
          f"{(summary['cpu_s_per_trial'] or 0):.3f} CPU s per trial).", '',
          table.markdown(task, dist, summary), curves.markdown(task, dist, summary, '.', names)]
    if graph:
        n = min(graph_trials or dist.graph_trials, len(trial_list))
        sample = trial_list[:n]
        limit = load_scenario(task, dist.scenario, sample[0].overrides).params.time_limit_s
        log(f'--graph: {n} trials through `assist run`, one at a time')
        g_rows, g_sum = graph_check.compare(task, sample, rows, limit, log=log)
        g_cols = list(g_rows[0]) if g_rows else []
        g_sum['table'] = str(table.write_csv(out / 'graph.csv', g_cols, g_rows))
        g_md = graph_check.markdown(task, g_rows, g_sum)
        (out / 'graph.md').write_text(g_md)
        summary['graph'] = g_sum
        md += ['## Through the graph (`--graph`)', '', g_md]
    (out / 'summary.json').write_text(json.dumps(summary, indent=1))
    (out / 'README.md').write_text('\n'.join(md))
    return summary


def main(args) -> int:
    if args.trials < 1:
        raise ParamError('--trials', '', f'must be >= 1, got {args.trials}')
    if args.seed < 0:
        raise ParamError('--seed', '', f'must be >= 0, got {args.seed}')
    if args.workers is not None and args.workers < 1:
        raise ParamError('--workers', '', f'must be >= 1, got {args.workers}')
    if getattr(args, 'graph_trials', None) is not None and args.graph_trials < 1:
        raise ParamError('--graph-trials', '', f'must be >= 1, got {args.graph_trials}')
    dist = build(args.task, args.distribution, args.set, args.vary)
    out = Path(args.out) / args.task
    t0 = time.perf_counter()
    try:
        summary = evaluate(args.task, dist, trials=args.trials, seed=args.seed, out=out,
                           scheduler=args.scheduler, workers=args.workers, progress=True,
                           graph=args.graph, graph_trials=args.graph_trials)
    except (OSError, TimeoutError) as exc:
        print(f'assist: eval: cannot use the cluster'
              f'{" at " + args.scheduler if args.scheduler else ""}: {exc}', file=sys.stderr)
        return 2
    except Exception as exc:
        from distributed import KilledWorker
        if not isinstance(exc, KilledWorker):
            raise
        print(f'assist: eval: a worker died running trials (out of memory, or killed): {exc}', file=sys.stderr)
        return 2
    summary['wall_s_total'] = time.perf_counter() - t0
    if args.json:
        print(json.dumps(summary))
    else:
        _print(args.task, summary)
    return 1 if summary['errors'] else 0


def _print(task: str, s: dict[str, Any]) -> None:
    f = (lambda x: '–' if x is None else f'{100 * x:.1f} %')
    ci = s['success_ci95']
    print(f"{task}: {s['ran']} of {s['trials']} trials ran (seed {s['seed']}): success {f(s['success_rate'])} "
          f"(95 % Wilson [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}] %)")
    keys = ('collision_rate', 'robot_contact_rate', 'spill_rate', 'solvable_success_rate')
    for key in keys:
        if key in s:
            print(f"  {key.replace('_', ' ')}: {f(s[key])}")
    if s.get('failure_causes'):
        print('  failure causes: ' + ', '.join(f'{c} {k}' for c, k in s['failure_causes'].items() if k))
    for o, r in s.get('by_option', {}).items():
        extra = ''.join(f", {k.replace('_', ' ')} {f(r[k])}" for k in keys if k in r)
        causes = ', '.join(f'{c} {k}' for c, k in r.get('failure_causes', {}).items() if k)
        print(f"  {s['compare']} = {o}: success {f(r['success_rate'])} of {r['n']}{extra}"
              + (f'; causes: {causes}' if causes else ''))
    if 'graph' in s:
        g = s['graph']
        print(f"  graph sample: sim {f(g['sim_success_rate'])} vs graph {f(g['graph_success_rate'])} "
              f"on {g['ran']} trials ({g['agree']} agree)")
    print(f"  {s['run']['engine']}: {s['run']['wall_s']:.1f} s, {s['trials_per_s']:.1f} trials/s")
    print(f"  table: {s['table']}")
