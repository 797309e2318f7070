"""A node-level fault: the node started with one parameter out of range.

It must exit 2 within ``PARAMETER_WAIT_S`` with one line on stderr naming the key and no
traceback; still running means it accepted the value (unreported), another exit code or a
traceback is a crash.
"""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

from .case_data import Verdict
from .catalog import Case, Session
from .judging import node_result
from .node_under_test import TRACEBACK

PARAMETER_WAIT_S = 30.0


def run_parameter_case(session: Session, case: Case, log_dir: Path) -> dict:
    """Start the node with one parameter out of range: it must exit 2 with one line on
    stderr naming the key, no traceback."""
    from ..graph.processes import NodeProcess
    key, value = case.param
    d = log_dir / f'param-{key}'
    d.mkdir(parents=True, exist_ok=True)
    params = {'scenario': session.scenario, **session.params, key: value}
    if key == 'scenario':
        params['scenario'] = value
    proc = NodeProcess(session.package, session.executable, params,
                       domain_id=int(os.environ.get('ROS_DOMAIN_ID', '0')), log_dir=d)
    try:
        try:
            proc.proc.wait(PARAMETER_WAIT_S)
        except subprocess.TimeoutExpired:
            pass
        rc = proc.proc.poll()
        tail = proc.log_tail(40)
    finally:
        proc.stop(timeout=3.0)
    names_key = key.split('.')[-1] in tail or key in tail
    v = Verdict(figures={'exit_code': rc})
    if rc is None:
        v.reported = False                     # it runs with the bad value
        v.figures['accepted'] = True
    elif rc != 2 or TRACEBACK in tail:
        v.crash = True
    else:
        v.reported = names_key
    return node_result(case, v, tail if (v.crash or v.reported is False) else '')
