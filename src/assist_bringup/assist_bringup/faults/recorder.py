"""The recorder: every output of the node under test and its task status, with receive times.

Rows ``(t_recv, stamp, values)`` per output series (:func:`.messages.outputs`), the node's
``/diagnostics`` task status (:func:`.messages.diag_rows`); forces, joint commands and plant
states go on to the world (the loops the harness closes). Also reads the node's parameters
through its ``get_parameters`` service.
"""
from __future__ import annotations

import bisect
import math
import threading
import time

import numpy as np

from .case_data import Diag, Series
from .catalog import Session
from .windows import now_s

STAMP_TRUST_S = 1.0


def _reliable_deep():
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=200, reliability=ReliabilityPolicy.RELIABLE)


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

    def series(self, name: str, t_from: float = -math.inf, t_to: float = math.inf) -> Series:
        """Rows received in [t_from, t_to]; each row's time is its header stamp (the node's
        clock when it published) when it has one within STAMP_TRUST_S of the receive time,
        else the receive time (so a late harness thread does not shift the outputs)."""
        with self.lock:
            rows = self._slice(self.rows[name], t_from, t_to)
        s = Series.of(rows, self.widths[name])
        trusted = np.isfinite(s.stamp) & (np.abs(s.stamp - s.t) < STAMP_TRUST_S)
        s.t = np.where(trusted, s.stamp, s.t)
        order = np.argsort(s.t, kind='stable')
        return Series(s.t[order], s.stamp[order], s.v[order])

    def diagnostics(self, t_from: float = -math.inf, t_to: float = math.inf) -> Diag:
        with self.lock:
            return Diag.of(self._slice(self.diag, t_from, t_to))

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
