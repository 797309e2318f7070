"""What a whole task graph costs, and what a loop and a subscription cost, each beside its baseline.

- ``graph.cpu[TASK]``: CPU time of all the task graph's node processes (not ``assist run``, no
  recorder) divided by the wall time they ran, in % of one core, sampled with psutil from
  ``assist run TASK --scenario S --json``: over the whole run (with each node's start-up:
  imports, URDF, IK of the start pose) and ``graph.cpu_steady[TASK]`` over the last
  ``STEADY_SHARE`` of each node's life, when the task runs (goal: < 50 %); per node beside it,
  and the node loops' own figures (rate, period p99, late ticks) from the run's ``loops``;
  ``graph.ik_node_cpu_per_tick``: ik_node's steady CPU per control tick. Each graph also at
  the rate of its arm (``robot.control_rate_hz`` null: the UR driver's rate of the model's
  generation, :mod:`assist_common.ur_models`), ``graph.cpu_steady[TASK/S@125Hz]``.
- ``loop.timer`` vs ``loop.thread``: one process publishing a prebuilt ``JointState`` at 500 Hz
  for a few seconds, once from an rclpy timer under ``rclpy.spin``, once from
  :class:`assist_common.control_loop.ControlLoop`: achieved rate, CPU per tick, period p99,
  as a ratio from one run.
- ``subscription.executor`` vs ``subscription.polled``: a 500 Hz ``JointState`` stream from
  another process, received by a process with a 500 Hz ``ControlLoop``, once through an
  executor callback (the baseline), once taken by the loop
  (:mod:`assist_common.polled_subscriptions`): CPU of the receiving process per message.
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


STEADY_SHARE = 0.6   # the steady figure: the last 60 % of each node's life (start-up excluded)


def _graph_cpu(task: str, scenario: str, sets: tuple[str, ...] = ()) -> tuple[float, float, dict[str, float], dict]:
    """(whole-run %, steady %, {node: steady %}, the run's metrics); ``sets``: ``--set K=V``."""
    extra = [a for kv in sets for a in ('--set', kv)]
    proc = subprocess.Popen([sys.executable, '-m', 'assist_bringup.cli', 'run', task, '--scenario', scenario,
                             '--json', *extra], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    runner = psutil.Process(proc.pid)
    series: dict[int, tuple[str, list[tuple[float, float]]]] = {}   # pid -> (node, [(t, cpu s)])
    while proc.poll() is None:
        try:
            kids = runner.children(recursive=True)
        except psutil.NoSuchProcess:
            break
        now = time.monotonic()
        for k in kids:
            try:
                cmd = ' '.join(k.cmdline())
                if ' node ' not in cmd:
                    continue
                t = k.cpu_times()
                name = cmd.split(' node ', 1)[1].split(' --ros-args')[0].split()[-1]
                series.setdefault(k.pid, (name, []))[1].append((now, t.user + t.system))
            except psutil.Error:
                continue
        time.sleep(0.2)
    out = proc.stdout.read().strip().splitlines()
    metrics = json.loads(out[-1]) if out else {}
    if not series:
        return float('nan'), float('nan'), {}, metrics
    first = min(s[0][0] for _, s in series.values())
    last = max(s[-1][0] for _, s in series.values())
    whole = 100.0 * sum(s[-1][1] for _, s in series.values()) / max(last - first, 1e-9)
    steady: dict[str, float] = {}
    for name, s in series.values():
        t0 = s[0][0] + (1.0 - STEADY_SHARE) * (s[-1][0] - s[0][0])
        a = next(x for x in s if x[0] >= t0)
        b = s[-1]
        steady[name] = 100.0 * (b[1] - a[1]) / max(b[0] - a[0], 1e-9)
    return whole, sum(steady.values()), steady, metrics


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


_PUBLISH = textwrap.dedent('''
    import sys, time
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from assist_common import qos
    from assist_common.control_loop import ControlLoop
    rclpy.init()
    node = Node('bench_publisher')
    pub = node.create_publisher(JointState, '/bench_stream', qos.JOINT_STATES)
    msg = JointState(name=['a', 'b', 'c', 'd', 'e', 'f'], position=[0.0] * 6)
    loop = ControlLoop(500.0, lambda dt: pub.publish(msg), 'bench_pub')
    time.sleep(float(sys.argv[1]))
    loop.stop()
''')

_RECEIVE = textwrap.dedent('''
    import sys, time, resource, json
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from assist_common import qos
    from assist_common.control_loop import ControlLoop
    from assist_common.polled_subscriptions import PolledSubscriptions
    mode, seconds = sys.argv[1], float(sys.argv[2])
    rclpy.init()
    node = Node('bench_receiver')
    got = [0]
    def cb(msg):
        got[0] += 1
    if mode == 'executor':
        node.create_subscription(JointState, '/bench_stream', cb, qos.INPUT)
        loop = ControlLoop(500.0, lambda dt: None, 'bench_rx')
    else:
        polled = PolledSubscriptions(node)
        polled.create(JointState, '/bench_stream', cb, qos.INPUT)
        loop = ControlLoop(500.0, lambda dt: polled.take_all(), 'bench_rx')
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    end = time.monotonic() + 3.0
    while got[0] == 0 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    got[0] = 0
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        ex.spin_once(timeout_sec=0.1)
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    loop.stop()
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    print(json.dumps({'messages_per_s': got[0] / seconds, 'cpu_us_per_message': 1e6 * cpu / max(got[0], 1),
                      'cpu_percent': 100.0 * cpu / seconds}))
''')


_WAKEUP = textwrap.dedent('''
    import os, sys, time, json
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(60))
        fifo = 60
    except OSError:
        fifo = 0
    seconds, period = float(sys.argv[1]), 0.002
    begin = t0 = time.monotonic()
    k, late = 1, []
    while True:
        deadline = t0 + k * period
        d = deadline - time.monotonic()
        if d > 0:
            time.sleep(d)
        now = time.monotonic()
        late.append(now - deadline)
        if now - begin > seconds:
            break
        k += 1
        if now - deadline > period:      # as ControlLoop: restart the schedule, no burst
            t0, k = now, 1
    late.sort()
    print(json.dumps({'fifo': fifo, 'wakeups': len(late), 'max_ms': late[-1] * 1e3,
                      'p999_ms': late[int(0.999 * (len(late) - 1))] * 1e3,
                      'over_4ms': sum(x > 0.004 for x in late)}))
''')


def _wakeup_start(seconds: float) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, '-c', _WAKEUP, str(seconds)], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)


def _wakeup_result(proc: subprocess.Popen) -> dict:
    out, _ = proc.communicate(timeout=300)
    return json.loads(out.strip().splitlines()[-1])


def _wakeup_figures(label: str, w: dict, beside: str) -> list[dict]:
    fifo = f"SCHED_FIFO {w['fifo']}" if w['fifo'] else 'normal priority (SCHED_FIFO refused)'
    return [{'name': f'machine.wakeup[{label}].max_ms', 'value': w['max_ms'], 'unit': 'ms',
             'compared_with': f"one thread sleeping to 2 ms deadlines on {fifo}, {w['wakeups']} wake-ups, "
                              f"{beside}; p99.9 {w['p999_ms']:.2f} ms"},
            {'name': f'machine.wakeup[{label}].over_4ms', 'value': float(w['over_4ms']), 'unit': 'count',
             'compared_with': 'wake-ups more than two 500 Hz periods late: the floor under the graph loops'}]


def _receive(mode: str, seconds: float = 4.0) -> dict:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.setdefault('ROS_DOMAIN_ID', '97')
    pub = subprocess.Popen([sys.executable, '-c', _PUBLISH, str(seconds + 8.0)], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        out = subprocess.run([sys.executable, '-c', _RECEIVE, mode, str(seconds)], capture_output=True,
                             text=True, env=env, timeout=120)
    finally:
        pub.terminate()
        pub.wait(10)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _loop(mode: str, seconds: float = 4.0) -> dict:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.setdefault('ROS_DOMAIN_ID', '97')
    out = subprocess.run([sys.executable, '-c', _LOOP, mode, str(seconds)], capture_output=True, text=True,
                         env=env, timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


def run():
    out = []
    out += _wakeup_figures('idle', _wakeup_result(_wakeup_start(20.0)), 'nothing else of ours running')
    timer, thread = _loop('timer'), _loop('thread')
    for key, unit in (('rate_hz', 'Hz'), ('cpu_us_per_tick', 'us'), ('period_p99_ms', 'ms')):
        ratio = thread[key] / timer[key] if timer[key] else float('nan')
        out.append({'name': f'loop.timer.{key}', 'value': timer[key], 'unit': unit,
                    'compared_with': 'rclpy timer at 500 Hz under the executor (baseline)'})
        out.append({'name': f'loop.thread.{key}', 'value': thread[key], 'unit': unit,
                    'compared_with': f'ControlLoop thread at 500 Hz; thread/timer = {ratio:.2f}'})
    executor, polled = _receive('executor'), _receive('polled')
    for key, unit in (('messages_per_s', '1/s'), ('cpu_us_per_message', 'us'), ('cpu_percent', '% core')):
        ratio = polled[key] / executor[key] if executor[key] else float('nan')
        out.append({'name': f'subscription.executor.{key}', 'value': executor[key], 'unit': unit,
                    'compared_with': '500 Hz JointState through an executor callback (baseline)'})
        out.append({'name': f'subscription.polled.{key}', 'value': polled[key], 'unit': unit,
                    'compared_with': f'taken by the 500 Hz loop; polled/executor = {ratio:.2f}'})
    out += [row for task, scenario in CASES for row in _model_rate_case(task, scenario)]
    for task, scenario in CASES:
        probe = _wakeup_start(20.0)      # beside the graph's first 20 s (start-up and task)
        whole, steady, per_node, metrics = _graph_cpu(task, scenario)
        out += _wakeup_figures(task, _wakeup_result(probe), f'beside the {task}/{scenario} graph')
        out.append({'name': f'graph.cpu[{task}/{scenario}]', 'value': whole, 'unit': '% core',
                    'compared_with': 'whole run incl. each node\'s start-up (all node processes, no recorder)'})
        out.append({'name': f'graph.cpu_steady[{task}/{scenario}]', 'value': steady, 'unit': '% core',
                    'compared_with': 'goal < 50 % of one core; while the task runs (last 60 % of each node\'s life)'})
        out += _ik_tick_figure(task, scenario, per_node, 500.0)
        for node, pct in sorted(per_node.items()):
            out.append({'name': f'graph.cpu_steady[{task}/{node}]', 'value': pct, 'unit': '% core',
                        'compared_with': 'one node of the graph, while the task runs'})
        for node, loop in sorted((metrics.get('loops') or {}).items()):
            if not isinstance(loop, dict) or 'rate_hz' not in loop:
                continue
            out.append({'name': f'graph.loop[{task}/{node}].rate_hz', 'value': float(loop['rate_hz']),
                        'unit': 'Hz', 'compared_with': f"nominal {loop.get('nominal_hz')} Hz; "
                        f"period p99 {loop.get('period_p99_ms')} ms, late ticks {loop.get('late_ticks')}"})
            out.append({'name': f'graph.loop[{task}/{node}].lateness_max_ms',
                        'value': float(loop.get('lateness_max_ms', float('nan'))), 'unit': 'ms',
                        'compared_with': f"whole life; ticks > 2 periods late {loop.get('late_ticks_2p')}, "
                        f"from task time 0 {loop.get('task_late_ticks_2p', 'n/a')} "
                        f"(largest {loop.get('task_lateness_max_ms', 'n/a')} ms); machine.wakeup[{task}] beside it"})
    return out


def _ik_tick_figure(task: str, scenario: str, per_node: dict[str, float], rate_hz: float) -> list[dict]:
    """ik_node's steady CPU per control tick [ms] (paced by its loop, in the graph)."""
    if 'ik_node' not in per_node:
        return []
    return [{'name': f'graph.ik_node_cpu_per_tick[{task}/{scenario}@{rate_hz:g}Hz]',
             'value': per_node['ik_node'] / 100.0 / rate_hz * 1e3, 'unit': 'ms',
             'compared_with': 'ik_node\'s steady CPU over its ticks (paced, in the graph); goal <= 0.35 ms at 500 Hz'}]


def _model_rate_case(task: str, scenario: str) -> list[dict]:
    """The same graph with ``robot.control_rate_hz`` left to the model (null): ik_node and the
    mock driver at the rate the UR driver runs that arm at (CB3 125 Hz, e-Series 500 Hz)."""
    from assist_common.params.registry import load_scenario
    from assist_common.ur_models import driver_rate_hz, generation
    model = load_scenario(task, scenario).params.robot.model
    rate = driver_rate_hz(model)
    whole, steady, per_node, _ = _graph_cpu(task, scenario, ('robot.control_rate_hz=null',))
    label = f'{task}/{scenario}@{rate:g}Hz'
    return [{'name': f'graph.cpu_steady[{label}]', 'value': steady, 'unit': '% core',
             'compared_with': f'at the rate of the task\'s arm, {model} ({generation(model)}); the 500 Hz '
                              f'figure of the same graph below'},
            *_ik_tick_figure(task, scenario, per_node, rate)]
