"""The verdict of one played case: its outputs cut to the case's window, then the predicates.

:func:`judge_run` takes the recorder's series from ``SPAN_BEFORE_S`` before ``t_fault`` to
just after ``t_stop`` (:func:`.windows.case_window`), adds what the world knows for certain
(the tcp by forward kinematics of the joint commands, the true hand, the harness's glass),
the person and the limits, and calls :func:`.predicates.judge`. :func:`node_result` is the
result row of a case (the case, its verdict, the node's log tail when it failed).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .case_data import CaseData, Series, Verdict, Window
from .catalog import Case, Session
from .player import Fault
from .predicates import judge
from .recorder import Recorder
from .windows import case_window

SPAN_BEFORE_S = 0.5


@dataclass
class CaseRun:
    case: Case
    fault: Fault | None = None
    window: Window | None = None
    timeout_s: float | None = None
    alive: bool = True
    window_end: float = math.inf
    node_started_at: float = -math.inf
    limits: dict[str, float] = field(default_factory=dict)
    restarted_before: bool = False
    log_tail: str = ''
    node_figures: dict[str, Any] = field(default_factory=dict)


def node_result(case: Case, v: Verdict, log_tail: str = '') -> dict:
    return {'case': asdict(case), 'id': case.id, 'klass': case.klass, 'verdict': v.as_dict(),
            'log_tail': log_tail}


def judge_run(session: Session, run: CaseRun, rec: Recorder, world) -> dict:
    w = case_window(session, run)
    if w is None:
        v = Verdict(crash=not run.alive, figures=dict(run.node_figures))
        return node_result(run.case, v, run.log_tail) | {'restarted_before': run.restarted_before}
    a, b = w.t_fault - SPAN_BEFORE_S, w.t_stop + 0.1
    series = {name: rec.series(name, a, b) for name in rec.rows}
    if session.judge == 'ik':
        series['tcp'] = _tcp_series(series['command'], world)
    if session.judge == 'estimate':
        est = series['estimate']
        truth = np.array([world.position(st) for st in np.where(np.isfinite(est.stamp), est.stamp, est.t)]) \
            if len(est) else np.zeros((0, 3))
        series['estimate_truth'] = Series(est.t, est.stamp, truth.reshape(len(est), 3))
        series['estimate'] = Series(est.t, est.stamp, est.v[:, :3])
        series['estimate_vel'] = Series(est.t, est.stamp, est.v[:, 3:])
    if session.judge == 'glass':
        with world.lock:
            log = [r for r in world.log if a <= r[0] <= b]
        series['glass'] = Series.of([(r[0], None, r[1:]) for r in log], 5)
    if session.judge == 'person' and run.case.input == 'foreign_pose':
        series.pop('measured:right_hand', None)      # the foreign storm shares that topic
    data = CaseData(session.judge, w, series, rec.diagnostics(a - 5.0, b), run.alive, session.period_s,
                      person={k: v for k, v in world.person(w.t_w).items() if k in session.person_parts})
    if hasattr(world, 'robot'):
        lim = world.robot.limits
        data.joint_lower, data.joint_upper = np.array(lim.lower), np.array(lim.upper)
        data.joint_vmax = np.array(lim.velocity)
    if hasattr(world, 'model'):
        data.theta_max = world.model.theta_max
    if session.judge == 'mock' and run.fault.last_good_sample is not None:
        data.good_command = np.array(run.fault.last_good_sample.fields['data'], float)
    if session.judge == 'plant':
        data.force_bound = world.f_max
    if session.judge == 'glass':
        data.force_bound = run.limits.get('force_limit_n')
    v = judge(data)
    v.figures.update(run.node_figures)
    if run.fault.kind == 'storm':
        v.figures['storm_messages'] = run.fault.published
    out = node_result(run.case, v, run.log_tail)
    out.update(restarted_before=run.restarted_before, timeout_s=run.timeout_s,
               window={'t_fault': w.t_fault, 't_w': w.t_w, 't_end': w.t_end, 't_stop': w.t_stop,
                       'hold': w.hold, 'report': w.report})
    return out


def _tcp_series(cmd: Series, world) -> Series:
    ok = np.all(np.isfinite(cmd.v), axis=1)
    tcp = np.full((len(cmd), 3), np.nan)
    for i in np.nonzero(ok)[0]:
        tcp[i] = world.robot.tcp_position(cmd.v[i])
    return Series(cmd.t, cmd.stamp, tcp)
