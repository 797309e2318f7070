"""``assist report`` section: success rates over randomized scenes, with curves, for every task.

Each task's default distribution runs ``report_trials`` trials (seed 0) on one LocalCluster
shared by the four tasks, written like ``assist eval`` into ``<out>/eval/report/<task>/``;
the section shows the headline rates, the paired comparison and the distribution's
``curves``. When ``<out>/eval/<task>/graph.md`` exists (from ``assist eval TASK ... --graph
--out <out>/eval``), its sim-beside-graph table is included, with where it came from.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from assist_common.params.registry import SCENARIOS

from . import command, curves, runner, table
from .distributions import load_distribution

SEED = 0


def _headline(task: str, dist, s: dict) -> str:
    f = (lambda x: '–' if x is None else f'{100 * x:.1f} %')
    ev = table.EVENT.get(task)
    lines = ['| | n | success | 95 % (Wilson) |' + (f' {ev[1].replace("_", " ")} |' if ev else ''),
             '|---|---|---|---|' + ('---|' if ev else '')]

    def row(label, r, n):
        ci = r['success_ci95']
        return (f"| {label} | {n} | {f(r['success_rate'])} | [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}] % |"
                + (f" {f(r[ev[1]])} |" if ev else ''))
    lines.append(row('all', s, s['ran']))
    for o, r in s.get('by_option', {}).items():
        lines.append(row(f"{s['compare']} = `{o}`", r, r['n']))
    for name, p in s.get('paired', {}).items():
        only = ', '.join(f"{k.removeprefix('only_')} alone {v}" for k, v in p.items() if k.startswith('only_'))
        delta = ''.join(f"; mean Δ`{k.removeprefix('mean_delta_')}` = {v:+.4g}"
                        for k, v in p.items() if k.startswith('mean_delta_') and v is not None)
        lines += ['', f"Paired on the same {p['scenes']} scenes ({name.replace('_vs_', ' vs ')}): both succeed "
                  f"in {p['both_succeed']}, {only}{delta}."]
    if 'failure_causes' in s and 'robot_contact_rate' not in s:
        lines += ['', table.causes_markdown(task, s)]
    elif 'failure_causes' in s:
        opts = s.get('by_option', {})
        lines += ['', f"Robot-caused contacts: {f(s['robot_contact_rate'])}"
                  + ''.join(f"; `{o}` {f(r['robot_contact_rate'])}" for o, r in opts.items())
                  + f"; success of the solvable scenes: {f(s['solvable_success_rate'])} of {s['solvable_n']}"
                  + ''.join(f"; `{o}` {f(r['solvable_success_rate'])}" for o, r in opts.items()) + '.',
                  '', table.causes_markdown(task, s)]
    return '\n'.join(lines) + '\n'


def write_section(out_dir: Path) -> str:
    out_dir = Path(out_dir)
    parts = ['\n## Success rates over randomized scenes (`assist eval`)\n',
             'Each task below is a sweep of randomized scenes from its distribution '
             '(`assist_common/config/distributions/<task>.yaml`): the person, the motion and the '
             'sensing model (measurement rate, latency, noise, losses) drawn per trial; the trials '
             'run through the same cores as `assist sim`, with the planner seeing the sampled, '
             'delayed, noisy measurements where the task has them. Options are compared on the '
             'same scenes (paired). Rates carry 95 % Wilson intervals (bands in the curves); a '
             'bin with few trials is wide. Reproduce or enlarge one with '
             f'`assist eval TASK --trials N --seed {SEED}` (the tables land in `report/eval/TASK/`).\n']
    client = runner.local_client()
    try:
        for task in SCENARIOS:
            dist = load_distribution(task)
            folder = out_dir / 'eval' / 'report' / task
            s = command.evaluate(task, dist, trials=dist.report_trials, seed=SEED, out=folder,
                                 progress=True, names=dist.curves,
                                 client=client, log=lambda m: None)
            rel = os.path.relpath(folder, out_dir)
            parts += [f'\n### {task}: {s["trials"]} trials from `{dist.scenario}`\n',
                      (dist.description.strip() + '\n') if dist.description else '',
                      _headline(task, dist, s), '',
                      f"{s['run']['engine']}: {s['run']['wall_s']:.0f} s, "
                      f"{(s['cpu_s_per_trial'] or 0):.3f} CPU s per trial; per-bin tables in "
                      f"[{rel}/README.md]({rel}/README.md), rows in `{rel}/results.csv`.\n",
                      curves.markdown(task, dist, s, rel, dist.curves)]
            graph_md = out_dir / 'eval' / task / 'graph.md'
            if graph_md.exists():
                meta = out_dir / 'eval' / task / 'summary.json'
                seed = json.loads(meta.read_text()).get('seed') if meta.exists() else '?'
                parts += [f'\nSim beside graph, from the last `assist eval {task} --graph` '
                          f'(seed {seed}, `{os.path.relpath(graph_md, out_dir)}`):\n',
                          graph_md.read_text()]
            else:
                parts.append(f'\n_Sim beside graph: run `assist eval {task} --trials N --graph` '
                             f'(writes `report/eval/{task}/graph.md`, included here next time)._\n')
    finally:
        cluster = client.cluster
        client.close()
        if cluster is not None:
            cluster.close()
    return '\n'.join(parts)
