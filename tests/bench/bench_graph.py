"""What a whole task graph costs, and what a loop costs: timer under the executor vs loop thread.

- ``graph.cpu[TASK]``: CPU time of all the task graph's node processes (not ``assist run``, no
  recorder) divided by the wall time they ran, in % of one core (goal: < 50 %), sampled with
  psutil from ``assist run TASK --scenario S --json``; beside it the node loops' own figures
  (rate, period p99, late ticks) from the run's ``loops``.
- ``loop.timer_vs_thread``: one process publishing a prebuilt ``JointState`` at 500 Hz for a few
  seconds, once from an rclpy timer under ``rclpy.spin``, once from
  :class:`assist_common.control_loop.ControlLoop`: achieved rate, CPU per tick, period p99,
  as a ratio from one run.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time

import psutil

CASES = [('feeding', 'no_obstacles'), ('dressing', 'static_45'), ('transport', 'kf_ideal_dropout'),
         ('glass', 'slow')]


def _graph_cpu(task: str, scenario: str) -> tuple[float, dict]:
    proc = subprocess.Popen([sys.executable, '-m', 'assist_bringup.cli', 'run', task, '--scenario', scenario,
                             '--json'], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    runner = psutil.Process(proc.pid)
    seen: dict[int, tuple[float, float, float]] = {}   # pid -> (first seen, last seen, cpu seconds)
    while proc.poll() is None:
        try:
            kids = runner.children(recursive=True)
        except psutil.NoSuchProcess:
            break
        now = time.monotonic()
        for k in kids:
            try:
                if ' node ' not in ' '.join(k.cmdline()):
                    continue
                t = k.cpu_times()
                first = seen.get(k.pid, (now, now, 0.0))[0]
                seen[k.pid] = (first, now, t.user + t.system)
            except psutil.Error:
                continue
        time.sleep(0.2)
    out = proc.stdout.read().strip().splitlines()
    metrics = json.loads(out[-1]) if out else {}
    if not seen:
        return float('nan'), metrics
    wall = max(v[1] for v in seen.values()) - min(v[0] for v in seen.values())
    cpu = sum(v[2] for v in seen.values())
    return 100.0 * cpu / max(wall, 1e-9), metrics


_LOOP = textwrap.dedent('''
    import sys, time, resource, json
    import numpy as np
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from assist_common import qos
    from assist_common.control_loop import ControlLoop
    mode, seconds = sys.argv[1], float(sys.argv[2])
    rclpy.init()
    node = Node('bench_loop')
    pub = node.create_publisher(JointState, '/bench_joint_states', qos.JOINT_STATES)
    msg = JointState(name=['a', 'b', 'c', 'd', 'e', 'f'], position=[0.0] * 6)
    stamps = []
    def tick(*_):
        stamps.append(time.monotonic())
        pub.publish(msg)
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.monotonic()
    if mode == 'timer':
        node.create_timer(0.002, tick)
        while time.monotonic() - t0 < seconds:
            rclpy.spin_once(node, timeout_sec=0.05)
    else:
        loop = ControlLoop(500.0, tick, 'bench')
        time.sleep(seconds)
        loop.stop()
    wall = time.monotonic() - t0
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    p = np.diff(stamps)
    print(json.dumps({'rate_hz': len(stamps) / wall, 'cpu_us_per_tick': 1e6 * cpu / max(len(stamps), 1),
                      'period_p99_ms': float(np.percentile(p, 99)) * 1e3 if len(p) else None}))
''')


def _loop(mode: str, seconds: float = 4.0) -> dict:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.setdefault('ROS_DOMAIN_ID', '97')
    out = subprocess.run([sys.executable, '-c', _LOOP, mode, str(seconds)], capture_output=True, text=True,
                         env=env, timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


def run():
    out = []
    timer, thread = _loop('timer'), _loop('thread')
    for key, unit in (('rate_hz', 'Hz'), ('cpu_us_per_tick', 'us'), ('period_p99_ms', 'ms')):
        ratio = thread[key] / timer[key] if timer[key] else float('nan')
        out.append({'name': f'loop.timer.{key}', 'value': timer[key], 'unit': unit,
                    'compared_with': 'rclpy timer at 500 Hz under the executor (baseline)'})
        out.append({'name': f'loop.thread.{key}', 'value': thread[key], 'unit': unit,
                    'compared_with': f'ControlLoop thread at 500 Hz; thread/timer = {ratio:.2f}'})
    for task, scenario in CASES:
        pct, metrics = _graph_cpu(task, scenario)
        out.append({'name': f'graph.cpu[{task}/{scenario}]', 'value': pct, 'unit': '% core',
                    'compared_with': 'goal < 50 % of one core (all node processes, no recorder)'})
        for node, loop in sorted((metrics.get('loops') or {}).items()):
            if not isinstance(loop, dict) or 'rate_hz' not in loop:
                continue
            out.append({'name': f'graph.loop[{task}/{node}].rate_hz', 'value': float(loop['rate_hz']),
                        'unit': 'Hz', 'compared_with': f"nominal {loop.get('nominal_hz')} Hz; "
                        f"period p99 {loop.get('period_p99_ms')} ms, late ticks {loop.get('late_ticks')}"})
    return out
