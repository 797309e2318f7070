"""assist run: each task's graph as separate processes, measured from its topics.

Two graphs run at once (on different domains) and must not hear each other; each
run's bag is decoded by an independent reader; run and sim agree on the scenario.
A node killed mid-run makes `assist run` exit 2 and leaves no process behind.
"""
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from assist_common.params.registry import load_scenario
from assist_common.results import finalize

CASES = {  # one scenario per task: static ones, so sim and run see the same person
    'feeding': 'no_obstacles',
    'dressing': 'static_45',
    'transport': 'kf_ideal_dropout',
    'glass': 'slow',
}
OWN_TOPIC = {'feeding': '/human/truth/head/pose', 'dressing': '/human/truth/arm_axis/path',
             'transport': '/assist/hand_estimate', 'glass': '/glass/joint_states'}


def _run(task, scenario, bag, env_extra=None):
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    env.update(env_extra or {})
    out = subprocess.run([sys.executable, '-m', 'assist_bringup.cli', 'run', task, '--scenario', scenario,
                          '--bag', str(bag), '--json'], capture_output=True, text=True, timeout=400, env=env)
    return out


def _sim(task, scenario):
    from assist_bringup.cli import SIMULATORS
    import importlib
    scen = load_scenario(task, scenario)
    res = importlib.import_module(SIMULATORS[task]).simulate(scen.params)
    return finalize(task, scenario, scen.params.dt, res.metrics)


def _bag_topics_and_counts(bag):
    from mcap_ros2.reader import read_ros2_messages
    counts = {}
    for f in sorted(Path(bag).glob('*.mcap')):
        for msg in read_ros2_messages(str(f)):
            counts[msg.channel.topic] = counts.get(msg.channel.topic, 0) + 1
    return counts


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    """One run per task, one at a time (so each has the machine to itself)."""
    base = tmp_path_factory.mktemp('runs')
    return base, {t: _run(t, CASES[t], base / t) for t in CASES}


@pytest.mark.parametrize('task', list(CASES))
def test_run_succeeds_and_agrees_with_sim(runs, task):
    base, results = runs
    out = results[task]
    assert out.returncode in (0, 1), out.stderr[-4000:]
    m = json.loads(out.stdout.strip().splitlines()[-1])
    s = _sim(task, CASES[task])
    assert m['task'] == task and m['scenario'] == CASES[task]
    assert m['success'] == s['success'], json.dumps({'run': m, 'sim': s})[:4000]
    for key in ('collision', 'spilled'):
        if key in s:
            assert m[key] == s[key], (key, m, s)
    if s['completion_time_s'] is not None:
        assert m['completion_time_s'] == pytest.approx(s['completion_time_s'], rel=0.10), (m, s)


def test_two_runs_at_once_do_not_hear_each_other(tmp_path):
    """Two graphs at the same time on one machine: each picks a domain of its own, and
    neither bag holds the other task's topics."""
    pair = ('feeding', 'dressing')
    with ThreadPoolExecutor(2) as ex:
        futs = {t: ex.submit(_run, t, CASES[t], tmp_path / t) for t in pair}
        results = {t: f.result() for t, f in futs.items()}
    for t, out in results.items():
        assert out.returncode in (0, 1), out.stderr[-3000:]
        assert out.stdout.strip(), (t, out.returncode, out.stderr[-3000:])   # the metrics line
    domains = {t: json.loads(results[t].stdout.strip().splitlines()[-1])['domain_id'] for t in pair}
    assert domains['feeding'] != domains['dressing']
    for task in pair:
        counts = _bag_topics_and_counts(tmp_path / task)
        assert counts.get(OWN_TOPIC[task], 0) > 0, (task, counts)
        for other, topic in OWN_TOPIC.items():
            if other != task:
                assert topic not in counts, f'{task} bag holds {topic} of {other}'


@pytest.mark.parametrize('task', list(CASES))
def test_bag_decodes_with_rosbags(runs, task):
    from rosbags.highlevel import AnyReader
    base, _ = runs
    with AnyReader([base / task]) as reader:
        n = 0
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            n += 1
    assert n > 100


def _until(condition, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.2)
    return bool(condition())


def test_killed_node_ends_run_with_exit_2_and_no_leftovers(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    proc = subprocess.Popen([sys.executable, '-m', 'assist_bringup.cli', 'run', 'feeding', '--scenario',
                             'no_obstacles', '--json'], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, start_new_session=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(iter(proc.stderr.readline, '')), daemon=True)
    reader.start()
    try:
        # "[assist run] feeding/no_obstacles on ROS_DOMAIN_ID=NN ..."
        assert _until(lambda: any('ROS_DOMAIN_ID=' in x for x in lines), 120), lines
        did = re.search(r'ROS_DOMAIN_ID=(\d+)', next(x for x in lines if 'ROS_DOMAIN_ID=' in x)).group(1)
        # the run watches its running graph once it has published /assist/start
        assert _until(lambda: any('/assist/start published' in x for x in lines), 120), ''.join(lines)
        planners = [int(pid) for pid, cmd in _processes_on_domain(did) if b'feeding_planner' in cmd]
        assert planners, 'feeding_planner never started'
        os.kill(planners[0], signal.SIGKILL)
        proc.wait(timeout=120)
        out = proc.stdout.read()
    finally:
        if proc.poll() is None:
            proc.kill()
    reader.join(5.0)
    err = ''.join(lines)
    assert proc.returncode == 2, (out, err)
    assert 'feeding_planner' in err
    # the run has ended: every node it started is gone (a short grace for the kernel to reap)
    assert _until(lambda: not _processes_on_domain(did), 10), _processes_on_domain(did)


def _processes_on_domain(did):
    """Our node processes (assist_bringup.cli) still alive with ROS_DOMAIN_ID=did."""
    found = []
    for pid in os.listdir('/proc'):
        if not pid.isdigit():
            continue
        try:
            cmd = open(f'/proc/{pid}/cmdline', 'rb').read().replace(b'\0', b' ')
            env = open(f'/proc/{pid}/environ', 'rb').read().split(b'\0')
        except OSError:
            continue
        if b'assist_bringup.cli' in cmd and f'ROS_DOMAIN_ID={did}'.encode() in env:
            found.append((pid, cmd))
    return found
