"""`make demo`: one representative scenario of each task as a ROS 2 graph.

Runs ``assist run TASK --scenario NAME --bag bags/TASK_NAME --json`` for each
task, showing progress, then writes the report and prints a summary table.
Until the graph runner is built it runs human_sim alone for each task and
counts what it publishes.
"""
from __future__ import annotations

import importlib.util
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


def _human_sim_only(task: str, scenario: str) -> dict:
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg

    from assist_bringup.testing import Listener, NodeProcess, isolated_domain
    topic, kind = ('/human/truth/arm_axis/path', PathMsg) if task == 'dressing' else \
        ('/human/truth/right_hand/pose', PoseStamped)
    with isolated_domain() as did, Listener({topic: kind}) as lis, \
            NodeProcess('human_sim', 'human_sim', {'scenario': scenario, 'start_delay_s': 0.0},
                        domain_id=did):
        lis.wait_for(topic, 1, 20)
        time.sleep(2.0)
        n = lis.count(topic)
    return {'task': task, 'scenario': scenario, 'success': n > 0, 'messages': n, 'topic': topic}


def main() -> int:
    root = Path.cwd()
    have_graph = importlib.util.find_spec('assist_bringup.graph_run') is not None
    rows, t_start = [], time.monotonic()
    for i, (task, scenario) in enumerate(DEMO, 1):
        print(f'[{i}/{len(DEMO)}] {task} / {scenario} ... ', end='', flush=True)
        t0 = time.monotonic()
        if have_graph:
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
        else:
            metrics = _human_sim_only(task, scenario)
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
