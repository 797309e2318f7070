"""Recorder node: every topic (or a list) to a rosbag2 MCAP folder, like ``ros2 bag record``.

Parameters (``NodeProcess('assist_bringup', 'recorder', {...})`` or ``-p k:=v``; ranges
enforced by :func:`assist_common.param_ranges.declare`, a refused value exits 2):

- ``bag_dir`` (string, required): output folder; must not exist or be empty.
- ``topics`` (string, default ``''`` = all): topic names separated by commas or
  spaces (a string because ``NodeProcess`` passes lists as floats). With a list,
  discovery stops once every listed topic is subscribed.
- ``exclude`` (string regex, default ``''``): topics whose name matches are skipped.
- ``compression`` (``zstd`` | ``lz4`` | ``none``, default ``zstd``): chunk compression.
- ``chunk_size`` (int bytes, default 262144): uncompressed chunk size.
- ``max_bag_size`` (int bytes, 0 = no split), ``max_bag_duration_s`` (s, 0 = no split).
- ``discovery_period_s`` (default 0.5): how often new topics are looked for.
- ``flush_interval_s`` (default 1.0): longest time a message waits in memory
  before its chunk is written (bounds what a SIGKILL loses).
- ``qos_depth`` (default 1000): subscription history depth (what the DDS reader holds
  between two takes).
- ``poll_period_s`` (default 0.02): how often the receive thread takes what every
  subscription holds.
- ``max_queued`` (default 100000): messages waiting for the writer thread at most;
  beyond it a batch is dropped and counted as not written.
- ``qos_reliability`` (``adaptive`` | ``best_effort``, default ``adaptive``): ``best_effort``
  reads streams best-effort even from reliable publishers (latched topics stay reliable):
  the recorder then costs the publishing control nodes less (no acknowledgements, no
  resends), at the risk of a message lost in the bag on an overloaded machine.

Off the control nodes' critical path: the executor never sees the subscriptions. They are
raw (CDR bytes, no deserialization) and belong to a callback group the executor never
runs; a receive thread takes every queued message of every subscription each
``poll_period_s`` and hands them, in receive-time order
(:mod:`assist_bags.bag.receive_order`), as one batch to a
:class:`~assist_bags.bag.background_writer.BackgroundWriter`, whose thread builds the
MCAP records, compresses and writes. So no wait set is rebuilt per message (rebuilding it took
~85 % of the CPU of a recorder whose executor ran the subscriptions) and no write or
compression runs in the receiving thread. Log time = the DDS receive timestamp of each message (not the take time), so
batching does not blur it; with ``use_sim_time`` it is the node clock's now minus the
message's age. The executor only runs discovery, the 1 Hz status and the parameter
services. QoS event callbacks of the subscriptions (e.g. incompatible-QoS warnings) are
not run.

QoS adapted to the offered QoS of the topic's publishers (reliable only if all are
reliable, transient local only if all are), as rosbag2 does (see ``qos_reliability``).
SIGINT/SIGTERM: receiving stops, what the readers still hold is taken, the writer thread
writes the backlog and closes the bag (summary, footer, ``metadata.yaml``), per-topic counts are printed; exit 1
if any message could not be written. Status on ``/diagnostics`` at 1 Hz: messages,
failed, backlog (``queued``, ``queued_max``), ``rate_msgs_s`` and the process's own
``cpu_pct`` (percent of one core, over the last second).
"""
from __future__ import annotations

import re
import signal
import sys
import threading
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from assist_common.diagnostics import StatusPublisher
from assist_common.param_ranges import declare
from assist_common.task_status import ERROR, OK
from assist_common.polled_subscriptions import NotInExecutor
from assist_bags.bag.background_writer import BackgroundWriter
from assist_bags.bag.decode import message_class
from assist_bags.bag.metadata import TopicInfo
from assist_bags.bag.receive_order import ReceiveOrder
from assist_bags.bag.msgdefs import UnknownMessageType
from assist_bags.bag.reader import BagError
from assist_bags.bag.writer import BagWriteError, BagWriter

_HIST = {HistoryPolicy.KEEP_LAST: 'keep_last', HistoryPolicy.KEEP_ALL: 'keep_all'}
_REL = {ReliabilityPolicy.RELIABLE: 'reliable', ReliabilityPolicy.BEST_EFFORT: 'best_effort'}
_DUR = {DurabilityPolicy.VOLATILE: 'volatile', DurabilityPolicy.TRANSIENT_LOCAL: 'transient_local'}


def _dur(d) -> dict:
    ns = d.nanoseconds
    return {'sec': ns // 10**9, 'nsec': ns % 10**9}


def offered_qos_dict(q: QoSProfile) -> dict:
    """An rclpy QoSProfile as a rosbag2 v9 offered-QoS entry."""
    return {'history': _HIST.get(q.history, 'unknown'), 'depth': int(q.depth),
            'reliability': _REL.get(q.reliability, 'unknown'), 'durability': _DUR.get(q.durability, 'unknown'),
            'deadline': _dur(q.deadline), 'lifespan': _dur(q.lifespan),
            'liveliness': q.liveliness.name.lower(), 'liveliness_lease_duration': _dur(q.liveliness_lease_duration),
            'avoid_ros_namespace_conventions': bool(q.avoid_ros_namespace_conventions)}


def adapted_qos(offered: list[QoSProfile], depth: int, reliability: str = 'adaptive') -> QoSProfile:
    """Subscription QoS that matches every publisher (rosbag2's adaptive QoS). With
    ``reliability='best_effort'`` only latched topics (every publisher transient local) are
    read reliably: the publishers of streams then neither keep samples for the recorder nor
    exchange acknowledgements with it."""
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered) and (
        reliability == 'adaptive' or latched)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def parse_topics(text: str) -> list[str]:
    return [t for t in re.split(r'[\s,]+', text.strip()) if t]


def _never_called(*_) -> None:  # the executor never runs a NotInExecutor subscription
    raise AssertionError('recorder subscription callback run by an executor')


class Recorder(Node):
    def __init__(self, context=None, **overrides):
        """``overrides`` set parameters; ``context`` an rclpy context (default: the global one)."""
        from rclpy.parameter import Parameter
        super().__init__('recorder', context=context,
                         parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
        bag_dir = declare(self, 'bag_dir', '', description='output folder (must not exist or be empty)')
        self.wanted = parse_topics(declare(self, 'topics', '', description="topics to record ('' = all)"))
        exclude = declare(self, 'exclude', '', description='regex of topics not to record')
        compression = declare(self, 'compression', 'zstd', description='zstd | lz4 | none')
        chunk = declare(self, 'chunk_size', 256 * 1024, 1024, 1 << 30, 'uncompressed chunk size [bytes]')
        max_size = declare(self, 'max_bag_size', 0, 0, 1 << 62, 'split at this file size [bytes], 0 = never')
        max_dur = declare(self, 'max_bag_duration_s', 0.0, 0.0, 1e9, 'split after this duration [s], 0 = never')
        period = declare(self, 'discovery_period_s', 0.5, 0.05, 60.0, 'topic discovery period [s]')
        flush = declare(self, 'flush_interval_s', 1.0, 0.0, 3600.0, 'longest wait of a message before disk [s]')
        self.depth = declare(self, 'qos_depth', 1000, 1, 100000, 'subscription history depth')
        self.poll_period = declare(self, 'poll_period_s', 0.02, 0.001, 1.0, 'receive thread period [s]')
        max_queued = declare(self, 'max_queued', 100_000, 1, 10**8, 'messages waiting for the writer at most')
        self.reliability = declare(self, 'qos_reliability', 'adaptive',
                                   description='adaptive (as rosbag2) | best_effort (latched topics still reliable)')
        if self.reliability not in ('adaptive', 'best_effort'):
            raise ValueError(f"parameter 'qos_reliability' must be adaptive or best_effort, not '{self.reliability}'")
        if not bag_dir:
            raise ValueError("parameter 'bag_dir' is required (the output folder)")
        try:
            self.exclude = re.compile(exclude) if exclude else None
        except re.error as exc:
            raise ValueError(f"parameter 'exclude' is not a regex: {exc}") from None
        writer = BagWriter(bag_dir, compression=compression, chunk_size=chunk,
                           max_file_size=max_size, max_file_duration_ns=int(max_dur * 1e9))
        self.bag_dir = writer.bag_dir
        self.out = BackgroundWriter(writer, flush_interval_s=flush, max_queued=max_queued, on_error=self._report)
        self.use_sim_time = self.get_parameter('use_sim_time').value
        self.subs: dict = {}
        self.skipped: dict[str, str] = {}
        self._last_error_log = 0.0
        self._polled = NotInExecutor()
        self._order = ReceiveOrder()   # used by the receive thread only
        self._cpu_mark = (time.monotonic(), time.process_time(), 0)
        self.status = StatusPublisher(self, 'bag')
        self._discovery = self.create_timer(period, self.discover)
        self.create_timer(1.0, self._status)
        self.discover()
        self._stop_rx = threading.Event()
        self._rx = threading.Thread(target=self._receive_loop, name='recorder-receive', daemon=True)
        self._rx.start()
        what = ', '.join(self.wanted) if self.wanted else 'all topics'
        self.get_logger().info(f'recording {what} to {self.bag_dir}')

    def _selected(self, name: str) -> bool:
        if self.wanted:
            return name in self.wanted
        if self.exclude is not None and self.exclude.search(name):
            return False
        return not any(part.startswith('_') for part in name.split('/'))  # hidden topics

    def discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self.subs or name in self.skipped or not self._selected(name):
                continue
            infos = self.get_publishers_info_by_topic(name)
            if not infos:
                continue  # only subscribers so far: wait for a publisher to learn its QoS
            type_name = types[0]
            if len(types) > 1:
                self.get_logger().warning(f'{name} has several types {types}; recording {type_name}')
            try:
                kind = message_class(type_name)
                self.out.add_topic(TopicInfo(name, type_name, 'cdr',
                                             [offered_qos_dict(i.qos_profile) for i in infos],
                                             str(infos[0].topic_type_hash or '')))
            except (BagError, UnknownMessageType) as exc:
                self.skipped[name] = str(exc)
                self.get_logger().error(f'cannot record {name}: {exc}')
                continue
            except BagWriteError as exc:
                self._report(exc)
                continue
            qos = adapted_qos([i.qos_profile for i in infos], self.depth, self.reliability)
            self.subs[name] = self.create_subscription(kind, name, _never_called, qos, raw=True,
                                                       callback_group=self._polled)
            self.get_logger().info(f'subscribed to {name} [{type_name}]')
        if self.wanted and all(t in self.subs or t in self.skipped for t in self.wanted):
            self._discovery.cancel()   # the list is complete: no more graph queries

    # -- receive thread ------------------------------------------------------
    def _receive_loop(self) -> None:
        period = self.poll_period
        due = time.monotonic()
        while not self._stop_rx.is_set():
            self.receive_once()
            due += period
            delay = due - time.monotonic()
            if delay < 0:          # behind (a large batch, a loaded machine): no catch-up burst
                due, delay = time.monotonic(), 0.0
            self._stop_rx.wait(delay)

    def receive_once(self, final: bool = False) -> int:
        """Take every message the subscriptions hold (at most ``qos_depth`` per topic), hand
        those that :class:`ReceiveOrder` releases to the writer as one batch in receive-time
        order (``final``: all of them); returns how many were handed over."""
        began = time.time_ns()
        taken = []
        add = taken.append
        for topic, sub in list(self.subs.items()):
            handle, kind = sub.handle, sub.msg_type
            try:
                with handle:
                    take = handle.take_message
                    for _ in range(self.depth):
                        got = take(kind, True)
                        if got is None:
                            break
                        data, info = got
                        recv = info['received_timestamp'] or time.time_ns()
                        add((topic, data, recv, info['source_timestamp'] or recv))
            except Exception as exc:  # noqa: BLE001 - a destroyed handle at shutdown, an rmw error
                self._report(exc)
        batch = self._order.release(taken, began, final)
        if not batch:
            return 0
        if self.use_sim_time:     # node-clock receive time: now minus the message's age
            age_base = self.get_clock().now().nanoseconds - time.time_ns()
            batch = [(t, d, r + age_base, p) for t, d, r, p in batch]
        self.out.put(batch)
        return len(batch)

    # -- status --------------------------------------------------------------
    def _report(self, exc: Exception) -> None:
        now = time.monotonic()
        if now - self._last_error_log > 1.0:
            self._last_error_log = now
            self.get_logger().error(f'{exc} ({self.out.failed + self.out.dropped} messages not written so far)')

    def _status(self) -> None:
        out = self.out
        failed = out.failed + out.dropped
        t, cpu, n = time.monotonic(), time.process_time(), out.written
        t0, cpu0, n0 = self._cpu_mark
        self._cpu_mark = (t, cpu, n)
        dt = max(t - t0, 1e-9)
        self.status.publish_plain(ERROR if failed else OK,
                                  f'{failed} messages not written' if failed else 'recording',
                                  {'bag_dir': self.bag_dir, 'topics': len(self.subs), 'messages': n,
                                   'failed': failed, 'queued': out.queued, 'queued_max': out.queued_max,
                                   'rate_msgs_s': round((n - n0) / dt, 1),
                                   'cpu_pct': round(100.0 * (cpu - cpu0) / dt, 1)})

    def stop(self) -> None:
        """Stop the receive thread (idempotent)."""
        self._stop_rx.set()
        if self._rx.is_alive():
            self._rx.join()

    def close(self):
        """Stop receiving, take what the readers still hold, write the backlog, close the bag."""
        self.stop()
        self.receive_once(final=True)
        for sub in self.subs.values():
            self.destroy_subscription(sub)
        self.subs.clear()
        return self.out.close()


def run_until_signal(make_node, on_done=None, stop: threading.Event | None = None,
                     args: list[str] | None = None) -> int:
    """Init rclpy with our own SIGINT/SIGTERM handling, spin ``make_node()`` until a signal
    (or until ``stop`` is set); ``on_done(node)`` gives the exit code. Construction errors
    (bad parameters, not a bag, existing folder) print one line and give 2."""
    stop = stop or threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    rclpy.init(args=sys.argv if args is None else args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = make_node()
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - bad parameters / folder: say so, exit 2
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        # a ParameterRefused (SystemExit) already names the node
        print(text if isinstance(exc, SystemExit) else f'{getattr(make_node, "label", "recorder")}: {text}',
              file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        from rclpy.executors import SingleThreadedExecutor
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        while not stop.is_set() and rclpy.ok():
            ex.spin_once(timeout_sec=0.1)
        # A second Ctrl-C (a terminal's reaches every process, then ros2 launch forwards
        # one more) must not cut the bag's closing short: ignore signals from here on.
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
        return on_done(node) if on_done else 0
    finally:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
        if isinstance(node, Recorder):
            node.stop()       # its receive thread, before the node's handles go
        node.destroy_node()
        rclpy.try_shutdown()


def _finish(node: Recorder) -> int:
    try:
        summary = node.close()
    except BagWriteError as exc:
        print(f'recorder: {exc}', file=sys.stderr)
        return 1
    print(summary.text(), flush=True)
    for name, why in node.skipped.items():
        print(f'  {name}: not recorded ({why})', flush=True)
    if sum(summary.failed.values()):
        print(f'recorder: {sum(summary.failed.values())} messages could not be written', file=sys.stderr)
        return 1
    return 0


def main(args: list[str] | None = None, **overrides) -> int:
    """Entry point (``args`` = ROS arguments, default ``sys.argv``); ``overrides`` set parameters."""
    return run_until_signal(lambda: Recorder(**overrides), _finish, args=args)


if __name__ == '__main__':
    sys.exit(main())
