"""Recorder node: every topic (or a list) to a rosbag2 MCAP folder, like ``ros2 bag record``.

Parameters (``NodeProcess('assist_bringup', 'recorder', {...})`` or ``-p k:=v``):

- ``bag_dir`` (string, required): output folder; must not exist or be empty.
- ``topics`` (string, default ``''`` = all): topic names separated by commas or
  spaces (a string because ``NodeProcess`` passes lists as floats).
- ``exclude`` (string regex, default ``''``): topics whose name matches are skipped.
- ``compression`` (``zstd`` | ``lz4`` | ``none``, default ``zstd``): chunk compression.
- ``chunk_size`` (int bytes, default 262144): uncompressed chunk size.
- ``max_bag_size`` (int bytes, 0 = no split), ``max_bag_duration_s`` (s, 0 = no split).
- ``discovery_period_s`` (default 0.5): how often new topics are looked for.
- ``flush_interval_s`` (default 1.0): longest time a message waits in memory
  before its chunk is written (bounds what a SIGKILL loses).
- ``qos_depth`` (default 1000): subscription history depth.
- ``drain_max`` (default 1000): messages taken directly per callback beyond the
  one the executor delivered (0 = plain executor; bounds the time one topic holds the loop).

Subscriptions are raw (CDR bytes, no deserialization) with QoS adapted to the
offered QoS of the topic's publishers (reliable only if all are reliable,
transient local only if all are), as rosbag2 does. SIGINT/SIGTERM: the bag is
closed (summary, footer, ``metadata.yaml``) and per-topic counts are printed;
exit 1 if any message could not be written. Status on ``/diagnostics`` at 1 Hz.
"""
from __future__ import annotations

import re
import signal
import sys
import threading
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from assist_common import qos as shared_qos
from assist_bags.bag.decode import message_class
from assist_bags.bag.metadata import TopicInfo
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


def adapted_qos(offered: list[QoSProfile], depth: int) -> QoSProfile:
    """Subscription QoS that matches every publisher (rosbag2's adaptive QoS)."""
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def parse_topics(text: str) -> list[str]:
    return [t for t in re.split(r'[\s,]+', text.strip()) if t]


class Recorder(Node):
    def __init__(self, **overrides):
        from rclpy.parameter import Parameter
        super().__init__('recorder', parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])

        def irange(lo, hi):
            return ParameterDescriptor(integer_range=[IntegerRange(from_value=lo, to_value=hi, step=1)])

        def frange(lo, hi):
            return ParameterDescriptor(floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)])

        bag_dir = self.declare_parameter('bag_dir', '').value
        self.wanted = parse_topics(self.declare_parameter('topics', '').value)
        exclude = self.declare_parameter('exclude', '').value
        compression = self.declare_parameter('compression', 'zstd').value
        chunk = self.declare_parameter('chunk_size', 256 * 1024, irange(1024, 1 << 30)).value
        max_size = self.declare_parameter('max_bag_size', 0, irange(0, 1 << 62)).value
        max_dur = self.declare_parameter('max_bag_duration_s', 0.0, frange(0.0, 1e9)).value
        period = self.declare_parameter('discovery_period_s', 0.5, frange(0.05, 60.0)).value
        flush = self.declare_parameter('flush_interval_s', 1.0, frange(0.0, 3600.0)).value
        self.depth = self.declare_parameter('qos_depth', 1000, irange(1, 100000)).value
        self.drain_max = self.declare_parameter('drain_max', 1000, irange(0, 1000000)).value
        if not bag_dir:
            raise ValueError("parameter 'bag_dir' is required (the output folder)")
        try:
            self.exclude = re.compile(exclude) if exclude else None
        except re.error as exc:
            raise ValueError(f"parameter 'exclude' is not a regex: {exc}") from None
        self.writer = BagWriter(bag_dir, compression=compression, chunk_size=chunk,
                                max_file_size=max_size, max_file_duration_ns=int(max_dur * 1e9))
        self.use_sim_time = self.get_parameter('use_sim_time').value
        self.subs: dict = {}
        self.skipped: dict[str, str] = {}
        self._last_error_log = 0.0
        self._lock = threading.Lock()
        self.diag = self.create_publisher(DiagnosticArray, '/diagnostics', shared_qos.COMMAND)
        self.create_timer(period, self.discover)
        if flush > 0:
            self.create_timer(flush, self._flush)
        self.create_timer(1.0, self._status)
        self.discover()
        what = ', '.join(self.wanted) if self.wanted else 'all topics'
        self.get_logger().info(f'recording {what} to {self.writer.bag_dir}')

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
                info = TopicInfo(name, type_name, 'cdr', [offered_qos_dict(i.qos_profile) for i in infos],
                                 str(infos[0].topic_type_hash or ''))
                with self._lock:
                    self.writer.add_topic(info)
            except (BagError, UnknownMessageType) as exc:
                self.skipped[name] = str(exc)
                self.get_logger().error(f'cannot record {name}: {exc}')
                continue
            except BagWriteError as exc:
                self._report(exc)
                continue
            qos = adapted_qos([i.qos_profile for i in infos], self.depth)
            self.subs[name] = self.create_subscription(kind, name, self._callback(name), qos, raw=True)
            self.get_logger().info(f'subscribed to {name} [{type_name}]')

    def _callback(self, topic: str):
        writer, lock, clock = self.writer, self._lock, self.get_clock()
        sim = self.use_sim_time

        def write(data: bytes, info) -> None:
            recv = clock.now().nanoseconds if sim else (info['received_timestamp'] or time.time_ns())
            try:
                writer.write(topic, data, recv, info['source_timestamp'] or recv)
            except BagWriteError as exc:
                self._report(exc)

        def cb(data: bytes, info) -> None:
            # The executor hands over one message per wake-up (~100 us of rclpy overhead);
            # drain what else is queued on this subscription directly (same take call).
            sub = self.subs.get(topic)
            with lock:
                write(data, info)
                if sub is None:
                    return
                for _ in range(self.drain_max):
                    with sub.handle:
                        got = sub.handle.take_message(sub.msg_type, True)
                    if got is None:
                        break
                    write(*got)
        return cb

    def _report(self, exc: Exception) -> None:
        now = time.monotonic()
        if now - self._last_error_log > 1.0:
            self._last_error_log = now
            self.get_logger().error(f'{exc} ({sum(self.writer.failed.values())} messages not written so far)')

    def _flush(self) -> None:
        try:
            with self._lock:
                self.writer.flush_chunk()
        except BagWriteError as exc:
            self._report(exc)

    def _status(self) -> None:
        w = self.writer
        failed = sum(w.failed.values())
        st = DiagnosticStatus(name=self.get_name(), hardware_id='bag',
                              level=DiagnosticStatus.ERROR if failed else DiagnosticStatus.OK,
                              message=f'{failed} messages not written' if failed else 'recording')
        st.values = [KeyValue(key='bag_dir', value=str(w.bag_dir)), KeyValue(key='topics', value=str(len(w.topics))),
                     KeyValue(key='messages', value=str(sum(w.counts.values()))),
                     KeyValue(key='failed', value=str(failed))]
        msg = DiagnosticArray(status=[st])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.diag.publish(msg)

    def close(self):
        with self._lock:
            for sub in self.subs.values():
                self.destroy_subscription(sub)
            self.subs.clear()
            return self.writer.close()


def run_until_signal(make_node, on_done=None, stop: threading.Event | None = None,
                     args: list[str] | None = None) -> int:
    """Init rclpy with our own SIGINT/SIGTERM handling, spin ``make_node()`` until a signal
    (or until ``stop`` is set); ``on_done(node)`` gives the exit code. Construction errors
    (bad parameters, not a bag, existing folder) print one line and give 2."""
    stop = stop or threading.Event()
    old = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    rclpy.init(args=sys.argv if args is None else args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = make_node()
    except Exception as exc:  # noqa: BLE001 - bad parameters / folder: say so, exit 2
        print(f'{getattr(make_node, "label", "recorder")}: {exc}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        from rclpy.executors import SingleThreadedExecutor
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        while not stop.is_set() and rclpy.ok():
            ex.spin_once(timeout_sec=0.1)
        return on_done(node) if on_done else 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        for s, h in old.items():
            signal.signal(s, h)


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
