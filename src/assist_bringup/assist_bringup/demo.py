"""`make demo`: one representative scenario of each task as a ROS 2 graph.

Runs ``assist run TASK --scenario NAME --bag bags/TASK_NAME --json`` for each
task, showing progress, then writes the report and prints a summary table.

``python -m assist_bringup.demo --repeat N [--no-report]`` plays the four runs N times in a
row (each run's bag replaces the previous one) and ends with the success count per task, the
slowest loop rates seen, every loop's ticks more than two periods late (in all, and from
task time 0 on) and the largest gap of each arm stream in the bags (:data:`STREAMS`, by the
loop's own stamps and as recorded, ``assist bag gaps``) - how the live graph's repeatability
is measured; every run's metrics go to
``bags/demo_runs.json``. Exit 0 when
every run produced metrics (and the report was written), 2 otherwise; a task that ran but
failed is a row of the table, not an error.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

from .graph.sweep import very_late_loops

DEMO = [('feeding', 'moving_hand_f2'), ('dressing', 'dynamic_a1'),
        ('transport', 'tremor_q0.1_r10'), ('glass', 'fast')]
#: Loops whose slowest rate the repeat summary shows.
WATCHED = ('ik_node', 'ur_mock', 'slosh_mpc', 'glass_plant')
#: The 500 Hz streams a driver's watchdog and every plot of the arm see, whose gaps the repeat
#: summary shows (each run's bag, start-up included).
STREAMS = ('/joint_states', '/forward_position_controller/commands', '/glass/joint_states')


def _assist(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'assist_bringup.cli', *args], capture_output=True,
                          text=True, timeout=timeout)


def _one_pass(root: Path, k: int, n: int, t_start: float) -> list[dict]:
    rows = []
    for i, (task, scenario) in enumerate(DEMO, 1):
        prefix = f'[{i}/{len(DEMO)}]' if n == 1 else f'[run {k}/{n}, {i}/{len(DEMO)}]'
        print(f'{prefix} {task} / {scenario} ... ', end='', flush=True)
        t0 = time.monotonic()
        bag = root / 'bags' / f'{task}_{scenario}'
        shutil.rmtree(bag, ignore_errors=True)
        out = _assist('run', task, '--scenario', scenario, '--bag', str(bag), '--json')
        try:
            metrics = json.loads(out.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            print(f'error (exit {out.returncode})\n{out.stderr[-2000:]}')
            rows.append({'task': task, 'scenario': scenario, 'success': None})
            continue
        metrics['bag'] = str(bag)
        metrics['stream_gaps'] = _stream_gaps(bag)
        rows.append(metrics)
        print(f"{'ok' if metrics.get('success') else 'FAILED'} in {time.monotonic() - t0:.1f} s "
              f"(total {time.monotonic() - t_start:.0f} s)", flush=True)
    return rows


def _stream_gaps(bag: Path) -> dict:
    from assist_bags.bag import BagError
    from assist_bags.bag_commands import gaps_table
    try:
        return gaps_table(bag, STREAMS)
    except BagError:
        return {}


def _largest_gaps(rows: list[dict]) -> dict[str, tuple[float | None, float, int]]:
    """{stream: (largest stamp gap [s] or None without a header, largest recorded gap [s],
    runs with a gap over 5 periods in either)}."""
    out: dict[str, tuple[float | None, float, int]] = {}
    for r in rows:
        for topic, g in (r.get('stream_gaps') or {}).items():
            st, rec = g.get('stamp'), g['recorded']
            a, b, n = out.get(topic, (None, 0.0, 0))
            if st is not None:
                a = max(a or 0.0, st['max_gap_s'])
            over = rec['over_periods'] > 0 or (st is not None and st['over_periods'] > 0)
            out[topic] = (a, max(b, rec['max_gap_s']), n + int(over))
    return out


def _slowest(rows: list[dict]) -> dict[str, float]:
    worst: dict[str, float] = {}
    for r in rows:
        for name, loop in (r.get('loops') or {}).items():
            if name in WATCHED and loop.get('rate_hz') is not None:
                worst[name] = min(worst.get(name, float('inf')), float(loop['rate_hz']))
    return worst


def _very_late(rows: list[dict]) -> dict[str, tuple[int, int | None, float]]:
    """{loop: (ticks > 2 periods late, of them from task time 0 (None: the node has no task
    clock, as ur_mock), largest lateness in periods)}."""
    out: dict[str, tuple[int, int | None, float]] = {}
    for r in rows:
        for name, (k, worst, _, in_task) in very_late_loops(r).items():
            a, b, w = out.get(name, (0, None, 0.0))
            b = b if in_task is None else (b or 0) + in_task
            out[name] = (a + k, b, max(w, worst))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='python -m assist_bringup.demo')
    ap.add_argument('--repeat', type=int, default=1, metavar='N', help='play the four runs N times')
    ap.add_argument('--no-report', action='store_true', help='skip `assist report` at the end')
    args = ap.parse_args(argv)
    root = Path.cwd()
    t_start = time.monotonic()
    passes = [_one_pass(root, k, args.repeat, t_start) for k in range(1, args.repeat + 1)]
    rows = passes[-1]
    rep_ok = True
    if not args.no_report:
        print('[report] assist report --out report ... ', end='', flush=True)
        rep = _assist('report', '--out', 'report', timeout=1200)
        rep_ok = rep.returncode == 0
        print('ok' if rep_ok else f'failed\n{rep.stderr[-2000:]}')
    print('\n| task | scenario | success | completion_time_s | bag |\n|---|---|---|---|---|')
    for r in rows:
        print(f"| {r['task']} | {r['scenario']} | {r.get('success')} | {r.get('completion_time_s', '-')} "
              f"| {r.get('bag', '-')} |")
    if args.repeat > 1:
        print(f'\nOver {args.repeat} runs:')
        for i, (task, scenario) in enumerate(DEMO):
            ok = sum(bool(p[i].get('success')) for p in passes)
            print(f'  {task} / {scenario}: {ok} of {args.repeat} succeeded')
        worst = _slowest([r for p in passes for r in p])
        print('  slowest loop rates: ' + ', '.join(f'{k} {v:.1f} Hz' for k, v in sorted(worst.items())))
        late = _very_late([r for p in passes for r in p])
        print('  ticks more than two periods late: ' + (', '.join(
            f'{k} {a} ({"no task clock" if b is None else f"{b} after task time 0"}; largest {w:.1f} periods)'
            for k, (a, b, w) in sorted(late.items()))
            or 'none'))
        gaps = _largest_gaps([r for p in passes for r in p])
        print('  largest gaps (stamps / recorded; runs with one over 5 periods): ' + (', '.join(
            f'{t} {"-" if a is None else f"{a * 1e3:.1f}"} / {b * 1e3:.1f} ms ({n})'
            for t, (a, b, n) in sorted(gaps.items())) or 'no bags'))
        (root / 'bags').mkdir(exist_ok=True)
        (root / 'bags' / 'demo_runs.json').write_text(json.dumps(passes, indent=1))
        all_ok = sum(all(r.get('success') for r in p) for p in passes)
        print(f'  all four tasks succeeded in {all_ok} of {args.repeat} runs')
    print(f"\nreport: {root / 'report' / 'README.md'}   bags: {root / 'bags'}   "
          f"total {time.monotonic() - t_start:.0f} s")
    produced = all(r.get('success') is not None for p in passes for r in p)
    return 0 if produced and rep_ok else 2


if __name__ == '__main__':
    sys.exit(main())
