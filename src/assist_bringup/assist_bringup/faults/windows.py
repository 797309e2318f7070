"""The harness's clock and the windows of a fault case (no ROS).

Times are seconds of the system clock (:func:`now_s`, the nodes' ROS time). Fault windows
[s]: invalid values ``INVALID_S``; stale and restart: the stream's timeout (read from the
node's parameter when it has one) + 2 control periods + the latency allowance
(:data:`.predicates.LATENCY_S`) + ``OBSERVE_S``; storms ``STORM_S`` at up to ``STORM_HZ``;
a faulted task start ``START_FAULT_S``. Good data follows for the recovery window
(:func:`recovery`). :func:`case_window` turns a played case into the
:class:`~.case_data.Window` the predicates judge (``t_fault``, ``t_w``, ``t_end``,
``t_stop``; outputs judged from ``STARTUP_S`` after the node's current process started).
"""
from __future__ import annotations

import time
from typing import TYPE_CHECKING

from .case_data import Window
from .catalog import Input, Session
from .kinds import KINDS
from .predicates import LATENCY_S

if TYPE_CHECKING:
    from .judging import CaseRun

INVALID_S = 0.5
OBSERVE_S = 0.35
STORM_S = 1.0
STORM_HZ = 5000.0
START_FAULT_S = 0.5
RECOVER_S = 0.6
STARTUP_S = 0.5


def now_s() -> float:
    return time.time()


def fault_duration(inp: Input, kind: str, timeout: float, period: float) -> float:
    klass = KINDS[kind].klass
    if inp.shape == 'start':
        return START_FAULT_S
    if klass == 'stale':
        return timeout + 2 * period + LATENCY_S + OBSERVE_S
    if klass == 'storm':
        return STORM_S
    return INVALID_S            # invalid values, driver states


def recovery(inp: Input, kind: str) -> float:
    r = RECOVER_S
    if inp.rate_hz and inp.rate_hz < 20:
        r += 0.2
    if kind == 'restart':
        r += 1.0
    if inp.shape == 'start':
        r = 0.4
    return r


def case_window(session: Session, run: CaseRun) -> Window | None:
    f, inp = run.fault, session.input(run.case.input)
    if f is None:
        return None
    klass = KINDS[run.case.kind].klass
    required_hold = klass in ('invalid', 'driver') or (klass == 'stale' and inp.required)
    if inp.shape == 'start':
        required_hold = False
    period = session.period_s
    if klass in ('invalid', 'driver'):
        t_fault = f.first_bad if f.first_bad is not None else f.t_set
        w = 2 * period + LATENCY_S
    elif klass == 'stale':
        t_fault = f.last_good if f.last_good is not None else f.t_set
        w = (run.timeout_s or inp.timeout_s) + 2 * period + LATENCY_S
    else:
        t_fault = f.first_bad if f.first_bad is not None else f.t_set
        w = 0.0
    t_stop = f.t_end + recovery(inp, run.case.kind)
    return Window(t_fault, t_fault + w, f.t_end, t_stop, required_hold, required_hold,
                    t_begin=run.node_started_at + STARTUP_S)
