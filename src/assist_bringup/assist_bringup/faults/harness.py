"""The harness: one node alone in its own process, every input played by foreign publishers.

:func:`run_session` starts the node (:class:`assist_bringup.graph.processes.NodeProcess`, in the
ROS domain of the caller, see :func:`assist_bringup.graph.processes.isolated_domain`), starts the
task with a latched ``/assist/start`` where the node has one, and plays every input of
the session from the test process (:class:`Player`: one rclpy node per input, so an
upstream can be destroyed and created again; the session's :mod:`world <.worlds>` gives
the good data and closes the loops). For each case: wait until the node runs and moves
(restart it if it has ended, died or is stuck), play good data, then the fault for its
window, then good data again for the recovery window. :class:`Recorder` keeps every
output and the node's task status. At the end the node is stopped by SIGTERM (a case of
its own) and every case is judged (:func:`assist_bringup.faults.predicates.judge`).

Fault windows [s]: invalid values ``INVALID_S``; stale and restart: the stream's timeout
(read from the node's parameter when it has one) + 2 control periods + the latency
allowance + ``OBSERVE_S``; storms ``STORM_S`` at up to ``STORM_HZ``.
"""
from __future__ import annotations

import bisect
import math
import os
import signal
import subprocess
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import predicates as P
from .catalog import Case, Input, Session, stream_cases
from .kinds import HEADERLESS, KINDS, FaultContext, Sample, corrupt

GOOD_S = 0.25
INVALID_S = 0.5
OBSERVE_S = 0.35
STORM_S = 1.0
STORM_HZ = 5000.0
START_FAULT_S = 0.5
RECOVER_S = 0.6
ARM_TIMEOUT_S = 5.0
FIRST_START_S = 60.0
EXIT_TIMEOUT_S = 10.0
CONFIRM_MAX = 20
SPAN_BEFORE_S = 0.5
STARTUP_S = 0.5
PARAMETER_WAIT_S = 30.0
STAMP_TRUST_S = 1.0
TRACEBACK = 'Traceback (most recent call last)'
#: Node parameters read besides the stream timeouts (output limits the predicates check).
LIMIT_PARAMETERS = {'slosh_mpc': ('force_limit_n',)}


def _reliable_deep():
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=200, reliability=ReliabilityPolicy.RELIABLE)


def now_s() -> float:
    return time.time()


# -- the world of each session -------------------------------------------------------------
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


# -- faults as the player sees them --------------------------------------------------------
@dataclass
class Fault:
    kind: str
    t_set: float
    t_end: float
    first_bad: float | None = None
    last_good: float | None = None
    last_good_sample: Sample | None = None
    published: int = 0


class _Stream:
    def __init__(self, inp: Input):
        self.inp = inp
        self.node = None
        self.pub = None
        self.next_due = 0.0
        self.fault: Fault | None = None
        self.last_good: float | None = None
        self.last_good_sample: Sample | None = None
        self.storm: threading.Thread | None = None


class Player:
    """Publishes the session's inputs at their rates from its own thread, with the active
    fault applied (storms from a thread of their own)."""

    def __init__(self, ctx, session: Session, world, fault_ctx_upper: tuple[float, ...]):
        from .messages import MSG_TYPES, QOS
        self.ctx, self.session, self.world = ctx, session, world
        self.types, self.qos = MSG_TYPES, QOS
        self.upper = fault_ctx_upper
        self.streams = {i.name: _Stream(i) for i in session.inputs}
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._serial = 0
        for st in self.streams.values():
            if st.inp.play:
                self._create(st)
        self.thread = threading.Thread(target=self._run, name='fault-player', daemon=True)
        self.thread.start()

    # -- publishers --------------------------------------------------------------------
    def _create(self, st: _Stream) -> None:
        import rclpy
        self._serial += 1
        st.node = rclpy.create_node(f'fault_source_{st.inp.name}_{self._serial}', context=self.ctx)
        st.pub = st.node.create_publisher(self.types[st.inp.shape], st.inp.topic, self.qos[st.inp.qos])
        if st.inp.shape == 'program':            # latched, sent on change: the program runs
            self._publish(st, self.world.sample(st.inp.name, now_s()))

    def _destroy(self, st: _Stream) -> None:
        if st.node is not None:
            st.node.destroy_node()
        st.node = st.pub = None

    def _publish(self, st: _Stream, s: Sample) -> None:
        from .messages import to_msg
        if st.pub is not None:
            st.pub.publish(to_msg(st.inp.shape, s))

    def publish_start(self, t0: float) -> None:
        """The task start of a new run of the node (latched, kept for late joiners)."""
        with self.lock:
            st = self.streams.get('start')
            if st is not None and st.inp.play:
                if st.node is None:
                    self._create(st)
                self._publish(st, Sample(t0, 'world'))

    # -- faults ------------------------------------------------------------------------
    def inject(self, name: str, kind: str, duration: float) -> Fault:
        now = now_s()
        with self.lock:
            st = self.streams[name]
            f = Fault(kind, now, now + duration, last_good=st.last_good, last_good_sample=st.last_good_sample)
            st.fault = f
            if st.inp.shape == 'start':
                self._start_fault(st, f)
            elif st.inp.shape == 'program' and kind == 'program_stopped':
                self._publish(st, corrupt(kind, 'program', self.world.sample(name, now), FaultContext(now)))
                f.first_bad = now
            elif kind == 'storm':
                if st.node is None:
                    self._create(st)
                st.storm = threading.Thread(target=self._storm, args=(st, f), daemon=True)
                st.storm.start()
            elif kind == 'restart':
                self._destroy(st)
        return f

    def _start_fault(self, st: _Stream, f: Fault) -> None:
        if f.kind == 'restart':          # the upstream comes back and starts the task again
            self._destroy(st)
            self._create(st)
            self._publish(st, Sample(now_s(), 'world'))
            f.first_bad = now_s()
        else:
            if st.node is None:
                self._create(st)
            st.storm = threading.Thread(target=self._storm, args=(st, f), daemon=True)
            st.storm.start()

    def _storm(self, st: _Stream, f: Fault) -> None:
        """Good samples as fast as they go (up to STORM_HZ): the message is built from the
        world every 5 ms and re-stamped with the current time for every publish."""
        from assist_common.ros_msgs import to_time
        from .messages import to_msg
        t0 = now_s()
        f.first_bad = t0
        n, msg, built = 0, None, -1.0
        shape = st.inp.shape
        while not self._stop.is_set():
            now = now_s()
            if now >= f.t_end or st.pub is None:
                break
            if msg is None or now - built > 0.005:
                s = Sample(now, 'world') if shape == 'start' else self.world.sample(st.inp.name, now)
                msg, built = to_msg(shape, s), now
            elif shape == 'start':
                msg.stamp = to_time(now)
            elif shape not in HEADERLESS:
                msg.header.stamp = to_time(now)
            try:
                st.pub.publish(msg)
            except Exception:      # the context is going down
                break
            n += 1
            if n > (now - t0) * STORM_HZ:
                time.sleep(0.0002)
        f.published = n

    def _end_fault(self, st: _Stream, f: Fault) -> None:
        st.fault = None
        if st.storm is not None:
            st.storm.join(2.0)
            st.storm = None
        if st.inp.shape == 'program' and f.kind == 'program_stopped':
            self._publish(st, self.world.sample(st.inp.name, now_s()))     # runs again
        if not st.inp.play:
            self._destroy(st)          # a foreign publisher lives only as long as its fault
        elif f.kind == 'restart' and st.inp.shape != 'start':
            self._create(st)           # the upstream is back

    # -- the loop ----------------------------------------------------------------------
    def _run(self) -> None:
        while not self._stop.is_set():
            now = now_s()
            try:
                self.world.advance(now)
                next_due = now + 0.005
                with self.lock:
                    for st in self.streams.values():
                        f = st.fault
                        if f is not None and now >= f.t_end:
                            self._end_fault(st, f)
                            f = None
                        if st.inp.shape == 'start' or st.inp.rate_hz <= 0 or not st.inp.play:
                            continue
                        if now >= st.next_due:
                            period = 1.0 / st.inp.rate_hz
                            st.next_due = max(st.next_due + period, now + 0.5 * period)
                            self._tick(st, f, now)
                        next_due = min(next_due, st.next_due)
            except Exception:
                if self._stop.is_set() or not self.ctx.ok():
                    break
                raise
            time.sleep(max(0.0, min(next_due - now_s(), 0.005)))

    def _tick(self, st: _Stream, f: Fault | None, now: float) -> None:
        good = self.world.sample(st.inp.name, now)
        if f is None:
            self._publish(st, good)
            st.last_good, st.last_good_sample = now, good
            return
        if f.kind in ('storm', 'restart'):
            return
        s = corrupt(f.kind, st.inp.shape, good, FaultContext(f.t_set, self.upper))
        if s is None:
            return
        self._publish(st, s)
        f.published += 1
        if f.first_bad is None:
            f.first_bad = now

    def stop(self) -> None:
        self._stop.set()
        self.thread.join(3.0)
        with self.lock:
            for st in self.streams.values():
                if st.storm is not None:
                    st.storm.join(2.0)
                self._destroy(st)


# -- what the node publishes ---------------------------------------------------------------
class Recorder:
    """Every output of the node (rows ``(t_recv, stamp, values)`` per series) and its task
    status; forwards forces, joint commands and plant states to the world (closed loops)."""

    FORWARD = {'force': 'force', 'command': 'command', 'plant': 'plant'}

    def __init__(self, ctx, session: Session, world):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor

        from assist_common import qos, topics
        from .messages import diag_rows, outputs
        RELIABLE_DEEP = _reliable_deep()
        self.session, self.world = session, world
        self.node = rclpy.create_node('fault_recorder', context=ctx)
        self.rows: dict[str, list] = {}
        self.widths: dict[str, int] = {}
        self.diag: list[tuple] = []
        self.lock = threading.Lock()
        by_topic: dict[str, list] = {}
        for name, topic, typ, parser, width in outputs(session.judge):
            self.rows[name], self.widths[name] = [], width
            by_topic.setdefault(topic, [typ]).append((name, parser))
        if session.judge == 'ik':
            self.rows['command_len'], self.widths['command_len'] = [], 1
        for topic, (typ, *parsers) in by_topic.items():
            # joint commands carry no stamp: read them reliably, so a step is never two ticks
            q = RELIABLE_DEEP if topic == topics.JOINT_COMMANDS else qos.STREAM
            self.node.create_subscription(typ, topic, self._cb(parsers), q)

        def on_diag(arr):
            rows = diag_rows(arr, session.node, now_s())
            if rows:
                with self.lock:
                    self.diag += rows
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, on_diag, qos.STREAM)
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.node)
        self._running = True
        self.thread = threading.Thread(target=self._spin, name='fault-recorder', daemon=True)
        self.thread.start()

    def _cb(self, parsers):
        def cb(msg):
            t = now_s()
            for name, parser in parsers:
                stamp, values = parser(msg)
                with self.lock:
                    self.rows[name].append((t, stamp, values))
                    if name == 'command':
                        self.rows['command_len'].append((t, None, (len(values),)))
                if name in self.FORWARD:
                    self.world.on_output(self.FORWARD[name], t, np.asarray(values, float))
        return cb

    def _spin(self) -> None:
        while self._running:
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:
                if not self._running:
                    break
                raise

    def since(self, name: str, t: float) -> list:
        with self.lock:
            rows = self.rows[name]
            i = len(rows)
            while i > 0 and rows[i - 1][0] >= t:
                i -= 1
            return list(rows[i:])

    def last_state(self, since: float = -math.inf) -> str | None:
        """The newest task state received after ``since``."""
        with self.lock:
            for row in reversed(self.diag):
                if row[0] < since:
                    break
                if row[1] is not None:
                    return row[1]
        return None

    def _slice(self, rows: list, t_from: float, t_to: float) -> list:
        lo = bisect.bisect_left(rows, t_from, key=lambda r: r[0])
        hi = bisect.bisect_right(rows, t_to, key=lambda r: r[0])
        return rows[lo:hi]

    def series(self, name: str, t_from: float = -math.inf, t_to: float = math.inf) -> P.Series:
        """Rows received in [t_from, t_to]; each row's time is its header stamp (the node's
        clock when it published) when it has one within STAMP_TRUST_S of the receive time,
        else the receive time (so a late harness thread does not shift the outputs)."""
        with self.lock:
            rows = self._slice(self.rows[name], t_from, t_to)
        s = P.Series.of(rows, self.widths[name])
        trusted = np.isfinite(s.stamp) & (np.abs(s.stamp - s.t) < STAMP_TRUST_S)
        s.t = np.where(trusted, s.stamp, s.t)
        order = np.argsort(s.t, kind='stable')
        return P.Series(s.t[order], s.stamp[order], s.v[order])

    def diagnostics(self, t_from: float = -math.inf, t_to: float = math.inf) -> P.Diag:
        with self.lock:
            return P.Diag.of(self._slice(self.diag, t_from, t_to))

    def seen_state(self, state: str, t_from: float, t_to: float) -> bool:
        with self.lock:
            return any(r[1] == state for r in self._slice(self.diag, t_from, t_to))

    def parameters(self, node: str, names: list[str], timeout: float = 5.0) -> dict[str, float]:
        """Values of the node's parameters (those it has), via its get_parameters service."""
        from rcl_interfaces.srv import GetParameters
        cli = self.node.create_client(GetParameters, f'/{node}/get_parameters')
        out: dict[str, float] = {}
        try:
            if not cli.wait_for_service(timeout_sec=timeout):
                return out
            fut = cli.call_async(GetParameters.Request(names=names))
            end = time.monotonic() + timeout
            while not fut.done() and time.monotonic() < end:
                time.sleep(0.02)
            if not fut.done() or fut.result() is None:
                return out
            for name, val in zip(names, fut.result().values):
                if val.type == 3:
                    out[name] = float(val.double_value)
                elif val.type == 2:
                    out[name] = float(val.integer_value)
        finally:
            self.node.destroy_client(cli)
        return out

    def close(self) -> None:
        self._running = False
        self.thread.join(2.0)
        self.executor.shutdown()
        self.node.destroy_node()


# -- is the node running and moving? -------------------------------------------------------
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
        if len(v) < 2 or not np.all(np.isfinite(v)) or np.max(np.abs(v - v[0])) <= P.MOVE_EPS:
            return False
    if judge not in ('target', 'glass'):
        return True
    state = rec.last_state(since)
    return state is None or state == 'running'


def terminal(rec: Recorder, since: float) -> bool:
    return rec.last_state(since) in ('done', 'failed')


# -- one session ---------------------------------------------------------------------------
@dataclass
class CaseRun:
    case: Case
    fault: Fault | None = None
    window: P.Window | None = None
    timeout_s: float | None = None
    alive: bool = True
    window_end: float = math.inf
    node_started_at: float = -math.inf
    limits: dict[str, float] = field(default_factory=dict)
    restarted_before: bool = False
    log_tail: str = ''
    node_figures: dict[str, Any] = field(default_factory=dict)


class NodeUnderTest:
    def __init__(self, session: Session, player: Player, world, log_dir: Path, extra: dict | None = None):
        self.session, self.player, self.world, self.log_dir = session, player, world, log_dir
        self.params = {'scenario': session.scenario, **session.params, **(extra or {})}
        self.proc = None
        self.runs = 0
        self.started_at = -math.inf

    def start(self) -> None:
        from ..graph.processes import NodeProcess
        self.runs += 1
        log_dir = self.log_dir / f'run{self.runs}'
        log_dir.mkdir(parents=True, exist_ok=True)
        self.started_at = now_s()
        self.proc = NodeProcess(self.session.package, self.session.executable, self.params,
                                domain_id=int(os.environ.get('ROS_DOMAIN_ID', '0')), log_dir=log_dir)
        if self.session.publishes_start:
            self.player.publish_start(now_s())

    def alive(self) -> bool:
        return self.proc is not None and self.proc.alive()

    def restart(self) -> None:
        self.stop_quietly()
        if hasattr(self.world, 'restart'):
            self.world.restart()
        self.start()

    def stop_quietly(self) -> None:
        if self.proc is not None:
            self.proc.stop(timeout=5.0)

    def sigterm(self) -> tuple[int | None, str]:
        p = self.proc
        if p is None or not p.alive():
            return (None if p is None else p.proc.returncode), (p.log_tail(40) if p else '')
        from ..graph import process_group
        rc = process_group.interrupt(p.proc, signal.SIGTERM, EXIT_TIMEOUT_S)
        tail = p.log_tail(40)
        p.stop(timeout=2.0)
        return rc, tail


def _fault_duration(inp: Input, kind: str, timeout: float, period: float) -> float:
    klass = KINDS[kind].klass
    if inp.shape == 'start':
        return START_FAULT_S
    if klass == 'stale':
        return timeout + 2 * period + P.LATENCY_S + OBSERVE_S
    if klass == 'storm':
        return STORM_S
    return INVALID_S            # invalid values, driver states


def _recovery(inp: Input, kind: str) -> float:
    r = RECOVER_S
    if inp.rate_hz and inp.rate_hz < 20:
        r += 0.2
    if kind == 'restart':
        r += 1.0
    if inp.shape == 'start':
        r = 0.4
    return r


def wait_armed(rec: Recorder, judge: str, timeout: float, node: NodeUnderTest) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if not node.alive() or terminal(rec, node.started_at):
            return False
        if armed(rec, judge, node.started_at):
            return True
        time.sleep(0.05)
    return False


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
    results_sig = _node_result(sig, P.Verdict(crash=True, figures={'not_run': True}))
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
                results[case.id] = _node_result(case, P.Verdict()) | {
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
        results_sig = _node_result(sig, P.Verdict(crash=not ok, figures={'exit_code': rc}), tail if not ok else '')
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
    dur = _fault_duration(inp, case.kind, timeout, session.period_s)
    run.fault = player.inject(case.input, case.kind, dur)
    time.sleep(dur + _recovery(inp, case.kind))
    run.window_end = now_s()
    run.alive = node.alive()
    if not run.alive:
        run.log_tail = node.proc.log_tail(40)
        state['restarted'] = True
    return run


def _node_result(case: Case, v: P.Verdict, log_tail: str = '') -> dict:
    return {'case': asdict(case), 'id': case.id, 'klass': case.klass, 'verdict': v.as_dict(),
            'log_tail': log_tail}


def _window(session: Session, run: CaseRun) -> P.Window | None:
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
        w = 2 * period + P.LATENCY_S
    elif klass == 'stale':
        t_fault = f.last_good if f.last_good is not None else f.t_set
        w = (run.timeout_s or inp.timeout_s) + 2 * period + P.LATENCY_S
    else:
        t_fault = f.first_bad if f.first_bad is not None else f.t_set
        w = 0.0
    t_stop = f.t_end + _recovery(inp, run.case.kind)
    return P.Window(t_fault, t_fault + w, f.t_end, t_stop, required_hold, required_hold,
                    t_begin=run.node_started_at + STARTUP_S)


def judge_run(session: Session, run: CaseRun, rec: Recorder, world) -> dict:
    w = _window(session, run)
    if w is None:
        v = P.Verdict(crash=not run.alive, figures=dict(run.node_figures))
        return _node_result(run.case, v, run.log_tail) | {'restarted_before': run.restarted_before}
    a, b = w.t_fault - SPAN_BEFORE_S, w.t_stop + 0.1
    series = {name: rec.series(name, a, b) for name in rec.rows}
    if session.judge == 'ik':
        series['tcp'] = _tcp_series(series['command'], world)
    if session.judge == 'estimate':
        est = series['estimate']
        truth = np.array([world.position(st) for st in np.where(np.isfinite(est.stamp), est.stamp, est.t)]) \
            if len(est) else np.zeros((0, 3))
        series['estimate_truth'] = P.Series(est.t, est.stamp, truth.reshape(len(est), 3))
        series['estimate'] = P.Series(est.t, est.stamp, est.v[:, :3])
        series['estimate_vel'] = P.Series(est.t, est.stamp, est.v[:, 3:])
    if session.judge == 'glass':
        with world.lock:
            log = [r for r in world.log if a <= r[0] <= b]
        series['glass'] = P.Series.of([(r[0], None, r[1:]) for r in log], 5)
    if session.judge == 'person' and run.case.input == 'foreign_pose':
        series.pop('measured:right_hand', None)      # the foreign storm shares that topic
    data = P.CaseData(session.judge, w, series, rec.diagnostics(a - 5.0, b), run.alive, session.period_s,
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
    v = P.judge(data)
    v.figures.update(run.node_figures)
    if run.fault.kind == 'storm':
        v.figures['storm_messages'] = run.fault.published
    out = _node_result(run.case, v, run.log_tail)
    out.update(restarted_before=run.restarted_before, timeout_s=run.timeout_s,
               window={'t_fault': w.t_fault, 't_w': w.t_w, 't_end': w.t_end, 't_stop': w.t_stop,
                       'hold': w.hold, 'report': w.report})
    return out


def _tcp_series(cmd: P.Series, world) -> P.Series:
    ok = np.all(np.isfinite(cmd.v), axis=1)
    tcp = np.full((len(cmd), 3), np.nan)
    for i in np.nonzero(ok)[0]:
        tcp[i] = world.robot.tcp_position(cmd.v[i])
    return P.Series(cmd.t, cmd.stamp, tcp)


# -- node-level faults ---------------------------------------------------------------------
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
    v = P.Verdict(figures={'exit_code': rc})
    if rc is None:
        v.reported = False                     # it runs with the bad value
        v.figures['accepted'] = True
    elif rc != 2 or TRACEBACK in tail:
        v.crash = True
    else:
        v.reported = names_key
    return _node_result(case, v, tail if (v.crash or v.reported is False) else '')
