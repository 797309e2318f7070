"""Every contract node ends cleanly on the signals a terminal, a launch file or a script sends.

For each node (``assist node PACKAGE EXE``, its own process) and each way of stopping it:

- ``sigint``: one SIGINT (Ctrl-C);
- ``double_sigint``: two SIGINTs 50 ms apart (Ctrl-C reaches the node, then ``ros2 launch``
  forwards another);
- ``sigterm``: SIGTERM (``kill``, systemd, docker stop);
- ``sigint_ignored``: SIGINT to a process started with SIGINT ignored (``cmd &`` in a script);

the node must exit with code 0, print no ``Traceback`` and no error line on stderr, and exit
within 2 s of the (first) signal — the bound a launch shutdown allows, measured from the signal to the
exit, after the node is up (it has published: ``/diagnostics``, or for the player a message
of its bag).

Cost: the four instances of one node start together, each in a ROS domain of its own (one
domain per way of stopping, shared by the nodes one after the other), so a node never hears
another; the 11 nodes run one after the other. While one instance is stopped and timed, its
three siblings are paused (SIGSTOP/SIGCONT), so the test does not load the machine it measures.
"""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Header

from assist_bringup.testing import Listener, isolated_domain

PLAYER_TOPIC = '/test/player_bag'     # the root conftest's player_bag fixture
EXIT_BOUND_S = 2.0                     # a node is gone within 2 s of the signal
UP_TIMEOUT_S = 120.0                   # four nodes starting at once on a loaded 2-core machine
EXIT_TIMEOUT_S = 30.0                  # how long we wait before calling it hung

#: exe -> (package, parameters); recorder/player parameters need paths (see _params).
NODES = {
    'human_sim': ('human_sim', {}),
    'feeding_planner': ('assist_planner', {}),
    'dressing_planner': ('assist_planner', {}),
    'hand_tracker': ('assist_estimator', {}),
    'imitation_controller': ('assist_estimator', {}),
    'slosh_mpc': ('assist_mpc', {}),
    'glass_plant': ('assist_mpc', {}),
    'ik_node': ('assist_robot', {}),
    'ur_mock': ('assist_robot', {}),
    'recorder': ('assist_bringup', {}),
    'player': ('assist_bringup', {}),
}
KINDS = ('sigint', 'double_sigint', 'sigterm', 'sigint_ignored')
ERROR_LINE = re.compile(r'Traceback|Error|\[ERROR\]|Exception ignored|Segmentation fault|core dumped')


def _params(exe: str, run_dir: Path, bag: Path) -> dict:
    if exe == 'recorder':
        return {'bag_dir': str(run_dir / 'bag')}
    if exe == 'player':
        return {'bag_path': str(bag), 'loop': True, 'delay_s': 0.0}
    return {}


def _arg(v) -> str:
    return ('true' if v else 'false') if isinstance(v, bool) else str(v)


@dataclass
class _Run:
    kind: str
    proc: subprocess.Popen
    stdout: Path
    stderr: Path
    listener: Listener
    baseline: int
    up_topic: str

    def published(self) -> bool:
        return self.listener.count(self.up_topic) > self.baseline

    def log(self) -> str:
        return (f'--- stderr ({self.stderr}):\n{self.stderr.read_text(errors="replace")[-4000:]}\n'
                f'--- stdout:\n{self.stdout.read_text(errors="replace")[-2000:]}')


@pytest.fixture(scope='module')
def domains():
    """One (domain id, Listener) per way of stopping, for the whole module."""
    out = {}
    try:
        for kind in KINDS:
            with isolated_domain() as did:
                out[kind] = (did, Listener({'/diagnostics': DiagnosticArray, PLAYER_TOPIC: Header},
                                           name=f'shutdown_{kind}'))
        yield out
    finally:
        for _, lis in out.values():
            lis.close()


def _start(exe: str, kind: str, did: int, lis: Listener, run_dir: Path, bag: Path) -> _Run:
    pkg, params = NODES[exe]
    params = {**params, **_params(exe, run_dir, bag)}
    args = [sys.executable, '-m', 'assist_bringup.cli', 'node', pkg, exe, '--ros-args']
    for k, v in params.items():
        args += ['-p', f'{k}:={_arg(v)}']
    env = {**os.environ, 'ROS_DOMAIN_ID': str(did), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
           'PYTHONUNBUFFERED': '1'}
    env.pop('ASSIST_NICE', None)
    ignore = kind == 'sigint_ignored'

    def preexec():
        if ignore:
            signal.signal(signal.SIGINT, signal.SIG_IGN)   # what `cmd &` in a script does
    out, err = run_dir / 'stdout.txt', run_dir / 'stderr.txt'
    up_topic = PLAYER_TOPIC if exe == 'player' else '/diagnostics'
    baseline = lis.count(up_topic)
    with open(out, 'w') as fo, open(err, 'w') as fe:
        proc = subprocess.Popen(args, stdout=fo, stderr=fe, stdin=subprocess.DEVNULL, env=env,
                                start_new_session=True, preexec_fn=preexec)
    return _Run(kind, proc, out, err, lis, baseline, up_topic)


@pytest.fixture(scope='module', params=list(NODES))
def node_runs(request, domains, tmp_path_factory, player_bag):
    """The four instances of one node, started together, each waited for until it published."""
    exe = request.param
    runs = {}
    try:
        for kind in KINDS:
            did, lis = domains[kind]
            run_dir = tmp_path_factory.mktemp(f'{exe}-{kind}')
            runs[kind] = _start(exe, kind, did, lis, run_dir, player_bag)
        end = time.monotonic() + UP_TIMEOUT_S
        while time.monotonic() < end and not all(r.published() or r.proc.poll() is not None
                                                 for r in runs.values()):
            time.sleep(0.1)
        yield exe, runs
    finally:
        for r in runs.values():
            if r.proc.poll() is None:
                r.proc.kill()
            r.proc.wait()


def _stop(run: _Run, kind: str) -> float:
    """Send the signal(s); seconds from the first signal to the exit (inf if it hung)."""
    t0 = time.monotonic()
    if kind == 'sigterm':
        run.proc.send_signal(signal.SIGTERM)
    else:
        run.proc.send_signal(signal.SIGINT)
        if kind == 'double_sigint':
            time.sleep(0.05)
            run.proc.send_signal(signal.SIGINT)      # a no-op if it already exited
    try:
        run.proc.wait(EXIT_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return float('inf')
    return time.monotonic() - t0


@pytest.mark.parametrize('kind', KINDS)
def test_clean_exit_on_signal(node_runs, kind):
    exe, runs = node_runs
    run = runs[kind]
    assert run.proc.poll() is None, f'{exe} exited before the signal (rc {run.proc.returncode})\n{run.log()}'
    assert run.published(), f'{exe} never published {run.up_topic} within {UP_TIMEOUT_S} s\n{run.log()}'
    siblings = [r.proc for k, r in runs.items() if k != kind and r.proc.poll() is None]
    for p in siblings:                      # paused while we measure: they do not load the machine
        p.send_signal(signal.SIGSTOP)
    try:
        elapsed = _stop(run, kind)
    finally:
        for p in siblings:
            p.send_signal(signal.SIGCONT)
    print(f'{exe} {kind}: exited {elapsed:.3f} s after the signal')   # shown with -s / on failure
    assert elapsed != float('inf'), f'{exe} still running {EXIT_TIMEOUT_S} s after {kind}\n{run.log()}'
    assert run.proc.returncode == 0, f'{exe} exit code {run.proc.returncode} after {kind}\n{run.log()}'
    bad = [ln for ln in run.stderr.read_text(errors='replace').splitlines() if ERROR_LINE.search(ln)]
    assert not bad, f'{exe} after {kind}: error lines on stderr:\n' + '\n'.join(bad[:20]) + f'\n{run.log()}'
    assert elapsed <= EXIT_BOUND_S, f'{exe} took {elapsed:.2f} s after {kind} (bound {EXIT_BOUND_S} s)\n{run.log()}'


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGKILL], ids=['sigterm', 'sigkill'])
def test_a_killed_assist_run_leaves_no_node_running(sig):
    """`assist run` stopped by SIGTERM unwinds and stops its nodes; killed by SIGKILL (what
    subprocess.run does to its child on Ctrl-C) its nodes get SIGTERM from the kernel
    (PR_SET_PDEATHSIG) and end on their own. Either way, none is left running."""
    import psutil
    run = subprocess.Popen([sys.executable, '-m', 'assist_bringup.cli', 'run', 'feeding', '--scenario',
                            'no_obstacles', '--json'], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    parent = psutil.Process(run.pid)
    nodes = []
    end = time.monotonic() + UP_TIMEOUT_S
    while time.monotonic() < end and len(nodes) < 4 and run.poll() is None:
        nodes = [p for p in parent.children(recursive=True) if ' node ' in ' '.join(p.cmdline())]
        time.sleep(0.2)
    assert len(nodes) == 4, f'the graph did not come up: {run.poll()}, {run.stderr.read().decode()[-500:] if run.poll() is not None else ""}'
    run.send_signal(sig)
    run.wait(EXIT_TIMEOUT_S)
    gone, alive = psutil.wait_procs(nodes, timeout=EXIT_TIMEOUT_S)
    for p in alive:
        p.kill()
    assert not alive, f'{len(alive)} node(s) still running after {sig.name} to assist run'
    if sig == signal.SIGTERM:
        assert run.returncode == 130
