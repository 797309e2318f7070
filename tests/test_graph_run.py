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
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from assist_bringup.params.registry import load_scenario
from assist_bringup.results import finalize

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
    base = tmp_path_factory.mktemp('runs')
    results = {}
    pairs = [('feeding', 'dressing'), ('transport', 'glass')]
    for pair in pairs:  # two graphs at once, each on a domain of its own
        with ThreadPoolExecutor(2) as ex:
            futs = {t: ex.submit(_run, t, CASES[t], base / t) for t in pair}
            for t, f in futs.items():
                results[t] = f.result()
    return base, results


@pytest.mark.parametrize('task', list(CASES))
def test_run_succeeds_and_agrees_with_sim(runs, task):
    base, results = runs
    out = results[task]
    assert out.returncode in (0, 1), out.stderr[-4000:]
    m = json.loads(out.stdout.strip().splitlines()[-1])
    s = _sim(task, CASES[task])
    assert m['task'] == task and m['scenario'] == CASES[task]
    assert m['success'] == s['success'], (m, s)
    for key in ('collision', 'spilled'):
        if key in s:
            assert m[key] == s[key], (key, m, s)
    if s['completion_time_s'] is not None:
        assert m['completion_time_s'] == pytest.approx(s['completion_time_s'], rel=0.10), (m, s)


def test_two_runs_did_not_hear_each_other(runs):
    base, results = runs
    domains = {t: json.loads(results[t].stdout.strip().splitlines()[-1])['domain_id'] for t in CASES}
    assert domains['feeding'] != domains['dressing'] and domains['transport'] != domains['glass']
    for task in CASES:
        counts = _bag_topics_and_counts(base / task)
        assert counts.get(OWN_TOPIC[task], 0) > 0, (task, counts)
        for other, topic in OWN_TOPIC.items():
            if other != task and topic != OWN_TOPIC[task]:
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


def test_killed_node_ends_run_with_exit_2_and_no_leftovers(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    proc = subprocess.Popen([sys.executable, '-m', 'assist_bringup.cli', 'run', 'feeding', '--scenario',
                             'no_obstacles', '--json'], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, start_new_session=True)
    victim = None
    end = time.monotonic() + 120
    while time.monotonic() < end and victim is None:
        ps = subprocess.run(['pgrep', '-f', 'assist_bringup.cli node assist_planner feeding_planner'],
                            capture_output=True, text=True).stdout.split()
        kids = [int(p) for p in ps if int(p) != proc.pid]
        if kids:
            time.sleep(3.0)  # let the task start
            victim = kids[0]
            os.kill(victim, signal.SIGKILL)
        time.sleep(0.2)
    assert victim is not None, 'feeding_planner never started'
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, (out, err)
    assert 'feeding_planner' in err
    did = re.search(r'ROS_DOMAIN_ID=(\d+)', err).group(1)
    time.sleep(1.0)
    assert not _processes_on_domain(did)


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
