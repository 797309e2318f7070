"""One session of the fault suite: a node alone, every input played, every case judged.

:func:`run_session` starts the node (:mod:`.node_under_test`), starts the task with a
latched ``/assist/start`` where the node has one, and plays every input of the session
from the test process (:mod:`.player`; the session's :mod:`world <.worlds>` gives the good
data and closes the loops). For each case: wait until the node runs and moves
(:mod:`.liveness`; restart it if it has ended, died or is stuck), play good data for
``GOOD_S``, then the fault for its window, then good data again for the recovery window
(:mod:`.windows`). The recorder (:mod:`.recorder`) keeps every output and the node's task
status. At the end the node is stopped by SIGTERM (a case of its own) and every case is
judged (:mod:`.judging`).
"""
from __future__ import annotations

import math
import time
from pathlib import Path

from .case_data import Verdict
from .catalog import Case, Session, stream_cases
from .judging import CaseRun, judge_run, node_result
from .liveness import terminal, wait_armed
from .node_under_test import TRACEBACK, NodeUnderTest
from .player import Player
from .recorder import Recorder
from .windows import fault_duration, now_s, recovery

GOOD_S = 0.25
ARM_TIMEOUT_S = 5.0
FIRST_START_S = 60.0
CONFIRM_MAX = 20
#: Node parameters read besides the stream timeouts (output limits the predicates check).
LIMIT_PARAMETERS = {'slosh_mpc': ('force_limit_n',)}


def make_world(session: Session):
    from assist_common.params.registry import load_scenario
    from . import worlds as W
    params = load_scenario(session.task, session.scenario).params
    return {
        'feeding': lambda: W.FeedingWorld(params),
        'dressing': lambda: W.DressingWorld(params),
        'hand_circle': lambda: W.HandCircleWorld(),
        'glass_mpc': lambda: W.GlassMpcWorld(params),
        'glass_force': lambda: W.GlassForceWorld(params),
        'arm': lambda: W.ArmWorld(session.task, params),
        'mock_command': lambda: W.MockCommandWorld(session.task, params),
        'person_source': lambda: W.PersonSourceWorld(params),
    }[session.world]()


def _failed(v: dict) -> bool:
    return bool(v['unsafe']) or v['unreported'] or v['held'] is False or v['resumed'] is False


def run_session(session: Session, cases: list[Case] | None = None, log_dir: Path | None = None,
                progress=None, confirm: int = CONFIRM_MAX) -> list[dict]:
    """Run the session's stream cases and its SIGTERM case; return one result per case.

    A case during which the task ended normally (state ``done``) is run again on a fresh
    node. A case that fails a predicate (not a crash) is played once more at the end, up
    to ``confirm`` cases a session: it counts only if it fails again; one that passes the
    second time is kept as ``flaky`` with the first verdict (a loaded shared machine can
    delay a node's executor by hundreds of milliseconds)."""
    import rclpy
    from rclpy.context import Context
    cases = stream_cases(session) if cases is None else cases
    log_dir = Path(log_dir or Path('/tmp') / 'assist-faults') / session.label.replace('/', '-')
    log_dir.mkdir(parents=True, exist_ok=True)
    world = make_world(session)
    upper = tuple(world.robot.limits.upper) if hasattr(world, 'robot') else (math.tau,) * 6
    ctx = Context()
    rclpy.init(context=ctx)
    rec = Recorder(ctx, session, world)
    player = Player(ctx, session, world, upper)
    world.start(now_s())
    node = NodeUnderTest(session, player, world, log_dir)
    results: dict[str, dict] = {}
    order = [c.id for c in cases]
    sig = Case(session.node, session.label, '', 'sigterm')
    results_sig = node_result(sig, Verdict(crash=True, figures={'not_run': True}))
    try:
        node.start()
        up = wait_armed(rec, session.judge, FIRST_START_S, node)
        names = sorted({i.timeout_param for i in session.inputs if i.timeout_param}
                       | set(LIMIT_PARAMETERS.get(session.node, ())))
        timeouts = rec.parameters(session.node, names) if up else {}
        state = {'restarted': False}

        def play(case: Case) -> dict:
            for _ in range(3):
                run = _play_case(session, case, node, rec, player, timeouts, state)
                done_meanwhile = run.fault is not None and rec.seen_state(
                    'done', max(node.started_at, run.fault.t_set - GOOD_S), run.window_end)
                if not done_meanwhile:
                    break
                node.restart()
                state['restarted'] = True
            return judge_run(session, run, rec, world)

        unread = _unread_inputs(session, rec) if up else set()
        for case in cases:
            if case.input in unread:
                results[case.id] = node_result(case, Verdict()) | {
                    'skipped': f'{session.node} does not subscribe to {session.input(case.input).topic}'}
                continue
            results[case.id] = play(case)
            if progress:
                progress(case)
        again = [c for c in cases if not results[c.id]['verdict']['crash'] and _failed(results[c.id]['verdict'])]
        for case in again[:confirm]:
            second = play(case)
            first = results[case.id]
            from .table import problems
            if second['verdict']['crash'] or _failed(second['verdict']):
                first['confirmed'] = True
            else:
                first['first_problems'] = problems(first)
                first['flaky'] = True
                first['second_attempt'] = second['verdict']
        rc, tail = node.sigterm()
        ok = rc == 0 and TRACEBACK not in tail
        results_sig = node_result(sig, Verdict(crash=not ok, figures={'exit_code': rc}), tail if not ok else '')
        results_sig['parameters_read'] = timeouts
    finally:
        player.stop()
        node.stop_quietly()
        rec.close()
        ctx.try_shutdown()
    return [results[i] for i in order if i in results] + [results_sig]


def _unread_inputs(session: Session, rec: Recorder) -> set[str]:
    """Inputs whose topic nobody but the harness itself subscribes to (the node does not
    read them in this configuration): their cases are skipped, not counted."""
    from .messages import outputs
    own = {topic for _, topic, *_ in outputs(session.judge)}
    return {i.name for i in session.inputs
            if i.topic not in own and i.play and rec.node.count_subscribers(i.topic) == 0}


def _play_case(session: Session, case: Case, node: NodeUnderTest, rec: Recorder, player: Player,
               timeouts: dict, state: dict) -> 'CaseRun':
    inp = session.input(case.input)
    run = CaseRun(case, restarted_before=state['restarted'])
    state['restarted'] = False
    if not (node.alive() and not terminal(rec, node.started_at)
            and wait_armed(rec, session.judge, ARM_TIMEOUT_S, node)):
        if state.get('never_runs'):
            run.alive = False
            run.node_figures['not_running'] = True
            return run
        node.restart()
        run.restarted_before = True
        if not wait_armed(rec, session.judge, FIRST_START_S, node):
            run.alive = False              # alive or not, it does not run on good data
            run.log_tail = node.proc.log_tail(40)
            run.node_figures['not_running'] = True
            state['failed_starts'] = state.get('failed_starts', 0) + 1
            state['never_runs'] = state['failed_starts'] >= 2
            return run
    state['failed_starts'] = 0
    run.node_started_at = node.started_at
    run.limits = timeouts
    time.sleep(GOOD_S)
    timeout = timeouts.get(inp.timeout_param, inp.timeout_s) if inp.timeout_param else inp.timeout_s
    run.timeout_s = timeout
    dur = fault_duration(inp, case.kind, timeout, session.period_s)
    run.fault = player.inject(case.input, case.kind, dur)
    time.sleep(dur + recovery(inp, case.kind))
    run.window_end = now_s()
    run.alive = node.alive()
    if not run.alive:
        run.log_tail = node.proc.log_tail(40)
        state['restarted'] = True
    return run
