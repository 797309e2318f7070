"""`assist eval` against a hand-started cluster: a `dask scheduler` and two `dask worker`
processes on localhost give exactly the rows of a local run with the same seed."""
from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from assist_bringup.eval.table import read_csv

BIN = Path(sys.executable).parent
TRIALS, SEED = 40, 7


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


@pytest.fixture
def cluster(tmp_path):
    port = _free_port()
    address = f'tcp://127.0.0.1:{port}'
    logs = [open(tmp_path / f'{n}.log', 'w') for n in ('scheduler', 'worker1', 'worker2')]
    procs = [subprocess.Popen([str(BIN / 'dask'), 'scheduler', '--host', '127.0.0.1', '--port', str(port),
                               '--dashboard-address', '127.0.0.1:0'], stdout=logs[0], stderr=subprocess.STDOUT)]
    try:
        for i in (1, 2):
            procs.append(subprocess.Popen([str(BIN / 'dask'), 'worker', address, '--nworkers', '1',
                                           '--nthreads', '1', '--name', f'w{i}', '--no-dashboard'],
                                          stdout=logs[i], stderr=subprocess.STDOUT))
        from distributed import Client
        deadline = time.monotonic() + 120
        while True:
            try:
                with Client(address, timeout=10) as c:
                    c.wait_for_workers(2, timeout=120)
                break
            except (OSError, TimeoutError):
                if time.monotonic() > deadline or procs[0].poll() is not None:
                    raise
                time.sleep(1)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for f in logs:
            f.close()


def _eval(out: Path, *extra: str) -> dict:
    p = subprocess.run([str(BIN / 'assist'), 'eval', 'feeding', '--trials', str(TRIALS), '--seed', str(SEED),
                        '--out', str(out), '--json', *extra], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def _rows(summary: dict) -> list[dict]:
    rows = read_csv(Path(summary['table']))
    for r in rows:
        r.pop('cpu_s')              # the trial's measured CPU time, the only column allowed to differ
    return rows


def test_scheduler_run_gives_the_rows_of_a_local_run(cluster, tmp_path):
    remote = _eval(tmp_path / 'remote', '--scheduler', cluster)
    local = _eval(tmp_path / 'local', '--workers', '2')
    assert remote['run']['engine'].startswith('scheduler') and remote['run']['workers'] == 2
    assert local['run']['engine'].startswith('LocalCluster')
    for s in (remote, local):
        assert s['task'] == 'feeding' and s['trials'] == TRIALS and s['seed'] == SEED
        assert 0.0 <= s['success_ci95'][0] <= s['success_rate'] <= s['success_ci95'][1] <= 1.0
        assert 'collision_rate' in s and Path(s['table']).exists()
        assert (Path(s['table']).parent / 'success_vs_hands-speed_mps.png').exists()
    a, b = _rows(remote), _rows(local)
    assert len(a) == TRIALS and [r['trial'] for r in a] == list(range(TRIALS))
    assert a == b
    for key in ('success_rate', 'success_ci95', 'collision_rate', 'bins', 'by_option', 'paired'):
        assert remote[key] == local[key], key


def test_report_section_has_curves_for_all_four_tasks(tmp_path, monkeypatch):
    from assist_bringup.eval import report
    from assist_bringup.eval.distributions import load_distribution
    from assist_common.params.registry import SCENARIOS

    def small(task, path=None):
        return load_distribution(task, path).model_copy(update={'report_trials': 4})
    monkeypatch.setattr(report, 'load_distribution', small)
    (tmp_path / 'eval' / 'glass').mkdir(parents=True)
    (tmp_path / 'eval' / 'glass' / 'graph.md').write_text('GRAPH TABLE\n')
    md = report.write_section(tmp_path)
    for task in SCENARIOS:
        assert f'### {task}: 4 trials' in md
        d = load_distribution(task)
        for name in d.curves:
            png = tmp_path / 'eval' / 'report' / task / f"success_vs_{name.replace('.', '-')}.png"
            assert png.exists() and f'](eval/report/{task}/{png.name})' in md
    assert 'GRAPH TABLE' in md and 'assist eval feeding --trials N --graph' in md


def test_unreachable_scheduler_exits_2(tmp_path, capsys):
    from assist_bringup.cli import main
    rc = main(['eval', 'feeding', '--trials', '2', '--scheduler', 'tcp://127.0.0.1:9', '--out', str(tmp_path)])
    assert rc == 2
    assert 'cluster' in capsys.readouterr().err
