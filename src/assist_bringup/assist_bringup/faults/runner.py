"""Run the fault suite: one worker process per node, a few at a time.

:func:`run` starts ``python -m assist_bringup.faults.runner NODE --out FILE`` per node
(at most ``jobs`` at once, the longest first); each worker takes a ROS domain of its own
(:func:`assist_bringup.graph.processes.isolated_domain`), plays the node's sessions
(:func:`assist_bringup.faults.session.run_session`) and its bad-parameter cases, and
writes its results as JSON. A worker that fails leaves one ``harness_error`` result per
case of its node (the harness failed, not the node).
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import catalog

#: Rough share of the run time per node (number of cases), to start the longest first.
_WEIGHT = {n: len([c for c in catalog.cases((n,))]) for n in catalog.NODES}


def run(nodes=catalog.NODES, jobs: int = 2, log_dir: Path | None = None, progress=None) -> list[dict]:
    nodes = catalog.check_nodes(nodes)
    log_dir = Path(log_dir or tempfile.mkdtemp(prefix='assist-faults-'))
    log_dir.mkdir(parents=True, exist_ok=True)
    todo = sorted(nodes, key=lambda n: -_WEIGHT[n])
    running: dict[str, tuple[subprocess.Popen, Path, object]] = {}
    results: dict[str, list[dict]] = {}
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    try:
        while todo or running:
            while todo and len(running) < max(1, jobs):
                n = todo.pop(0)
                out = log_dir / f'{n}.json'
                log = open(log_dir / f'{n}.log', 'w')
                p = subprocess.Popen([sys.executable, '-m', 'assist_bringup.faults.runner', n, '--out', str(out),
                                      '--log-dir', str(log_dir / n)], stdout=log, stderr=subprocess.STDOUT, env=env)
                running[n] = (p, out, log)
                if progress:
                    progress(f'{n}: started')
            time.sleep(0.5)
            for n, (p, out, log) in list(running.items()):
                if p.poll() is None:
                    continue
                log.close()
                del running[n]
                try:
                    results[n] = json.loads(out.read_text())
                except (OSError, ValueError):
                    tail = (log_dir / f'{n}.log').read_text(errors='replace')[-2000:]
                    results[n] = [_error(c, f'worker exited {p.returncode}: {tail}') for c in catalog.cases((n,))]
                if progress:
                    bad = sum(1 for r in results[n] if r['verdict']['unsafe'] or r['verdict']['crash'])
                    progress(f'{n}: {len(results[n])} cases, {bad} unsafe or crashed')
    finally:
        for p, _, log in running.values():      # interrupted: the workers stop their nodes
            p.terminate()
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                p.kill()
            log.close()
    return [r for n in nodes for r in results[n]]


def _error(case: catalog.Case, text: str) -> dict:
    from dataclasses import asdict
    verdict = {'unsafe': [], 'crash': False, 'reported': None, 'held': None, 'resumed': None,
               'reaction_hold_s': None, 'reaction_diag_s': None, 'resume_s': None, 'figures': {},
               'unreported': False}
    return {'case': asdict(case), 'id': case.id, 'klass': case.klass, 'verdict': verdict,
            'harness_error': text}


def run_node(node: str, log_dir: Path, progress=None) -> list[dict]:
    """Every case of one node, in this process (the caller provides the ROS domain)."""
    from . import parameter_case, session as sessions
    out: list[dict] = []
    for s in catalog.sessions_of(node):
        out += sessions.run_session(s, log_dir=log_dir, progress=progress)
    first = catalog.sessions_of(node)[0]
    for case in catalog.parameter_cases(node):
        out.append(parameter_case.run_parameter_case(first, case, log_dir / 'parameters'))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='python -m assist_bringup.faults.runner',
                                 description='the fault cases of one node (a worker of `assist faults`)')
    ap.add_argument('node', choices=catalog.NODES)
    ap.add_argument('--out', required=True)
    ap.add_argument('--log-dir', default=None)
    args = ap.parse_args(argv)
    from ..graph.processes import isolated_domain
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))   # run the finally blocks: stop the node
    log_dir = Path(args.log_dir or tempfile.mkdtemp(prefix=f'assist-faults-{args.node}-'))
    with isolated_domain():
        results = run_node(args.node, log_dir, progress=lambda c: print(c.id, flush=True))
    Path(args.out).write_text(json.dumps(results, default=float))
    return 0


if __name__ == '__main__':
    sys.exit(main())
