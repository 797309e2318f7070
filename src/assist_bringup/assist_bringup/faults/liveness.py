"""Is the node under test running and moving? (read from the recorder).

A node is *armed* when its main output (``MOVING_SERIES``) arrived in the last 0.25 s,
changed, and its task status (where it has one) is ``running``; *terminal* when its task
ended (``done`` or ``failed``).
"""
from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from .checks import MOVE_EPS
from .recorder import Recorder
from .windows import now_s

if TYPE_CHECKING:
    from .node_under_test import NodeUnderTest


MOVING_SERIES = {'target': 'target', 'ik': 'command', 'mock': 'joints', 'estimate': 'estimate',
                 'glass': 'force', 'plant': 'plant', 'person': 'measured:head'}


def armed(rec: Recorder, judge: str, since: float, window: float = 0.25) -> bool:
    """The node's main output arrived in the last ``window`` s and changed, and its task
    status (if it has one) is running."""
    t = now_s()
    rows = rec.since(MOVING_SERIES[judge], t - window)
    if len(rows) < 2 or t - rows[-1][0] > 0.15:
        return False
    if judge in ('target', 'ik', 'mock', 'glass'):
        v = np.array([r[2] for r in rows if len(r[2])], float)
        if len(v) < 2 or not np.all(np.isfinite(v)) or np.max(np.abs(v - v[0])) <= MOVE_EPS:
            return False
    if judge not in ('target', 'glass'):
        return True
    state = rec.last_state(since)
    return state is None or state == 'running'


def terminal(rec: Recorder, since: float) -> bool:
    return rec.last_state(since) in ('done', 'failed')


def wait_armed(rec: Recorder, judge: str, timeout: float, node: NodeUnderTest) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if not node.alive() or terminal(rec, node.started_at):
            return False
        if armed(rec, judge, node.started_at):
            return True
        time.sleep(0.05)
    return False
