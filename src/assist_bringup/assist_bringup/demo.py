"""`make demo`: one representative scenario of each task as a ROS 2 graph.

Runs ``assist run TASK --scenario NAME --bag bags/TASK_NAME --json`` for each
task, showing progress, then writes the report and prints a summary table.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

DEMO = [('feeding', 'moving_hand_f2'), ('dressing', 'dynamic_a1'),
        ('transport', 'tremor_q0.1_r10'), ('glass', 'fast')]


def _assist(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'assist_bringup.cli', *args], capture_output=True,
                          text=True, timeout=timeout)


def main() -> int:
    root = Path.cwd()
    rows, t_start = [], time.monotonic()
    for i, (task, scenario) in enumerate(DEMO, 1):
        print(f'[{i}/{len(DEMO)}] {task} / {scenario} ... ', end='', flush=True)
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
        rows.append(metrics)
        print(f"{'ok' if metrics.get('success') else 'FAILED'} in {time.monotonic() - t0:.1f} s "
              f"(total {time.monotonic() - t_start:.0f} s)", flush=True)
    print('[report] assist report --out report ... ', end='', flush=True)
    rep = _assist('report', '--out', 'report', timeout=1200)
    print('ok' if rep.returncode == 0 else f'failed\n{rep.stderr[-2000:]}')
    print('\n| task | scenario | success | completion_time_s | bag |\n|---|---|---|---|---|')
    for r in rows:
        print(f"| {r['task']} | {r['scenario']} | {r.get('success')} | {r.get('completion_time_s', '-')} "
              f"| {r.get('bag', '-')} |")
    print(f"\nreport: {root / 'report' / 'README.md'}   bags: {root / 'bags'}   "
          f"total {time.monotonic() - t_start:.0f} s")
    return 0 if all(r.get('success') is not None for r in rows) and rep.returncode == 0 else 2


if __name__ == '__main__':
    sys.exit(main())
