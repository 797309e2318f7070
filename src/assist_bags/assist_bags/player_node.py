"""Player node: publish a rosbag2 MCAP folder on its original topics and timing.

Parameters (``-p k:=v``; the same as ``assist bag play`` flags):

- ``bag_path`` (string, required): a bag folder or one ``.mcap`` file.
- ``rate`` (default 1.0): playback speed factor (> 0).
- ``loop`` (bool): start again at the end, until stopped.
- ``topics`` (string, ``''`` = all): topics to play, separated by commas or spaces.
- ``start_offset_s`` (default 0.0): skip the first seconds of the bag.
- ``remap`` (string): ``FROM:=TO`` pairs separated by commas or spaces.
- ``clock`` (bool): publish ``/clock`` (rosgraph_msgs/Clock, bag time) for
  ``use_sim_time`` nodes, at ``clock_rate_hz`` (default 100) and before each message.
- ``delay_s`` (default 1.0): wait before the first message so DDS discovery
  can match the subscribers (a late subscriber misses the first messages).

Messages are re-published as the recorded CDR bytes (``Publisher.publish(bytes)``),
never deserialized, with QoS from the recorded offered QoS (reliable if any
publisher was, transient local if any was). A damaged tail is reported and what
is intact is played; not a bag, an unknown type or a topic filter that matches
nothing: a message on stderr and exit 2.
"""
from __future__ import annotations

import sys
import threading
import time

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from assist_bags.bag.decode import message_class
from assist_bags.bag.reader import BagError, open_bag
from assist_bags.bag.schedule import bag_time_ns, check_playback, parse_remap, schedule
from assist_bags.recorder_node import parse_topics, run_until_signal


def recorded_qos(offered: list[dict]) -> QoSProfile:
    """Publisher QoS serving every kind of subscriber the recorded publishers served."""
    reliable = not offered or any(q.get('reliability') in ('reliable', 1) for q in offered)
    latched = any(q.get('durability') in ('transient_local', 1) for q in offered)
    depth = max([10] + [int(q.get('depth') or 0) for q in offered])
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Player(Node):
    def __init__(self, stop: threading.Event | None = None, **overrides):
        from rclpy.parameter import Parameter
        super().__init__('player', parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])

        def frange(lo, hi):
            return ParameterDescriptor(floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)])

        path = self.declare_parameter('bag_path', '').value
        self.rate = float(self.declare_parameter('rate', 1.0).value)
        self.loop = bool(self.declare_parameter('loop', False).value)
        wanted = parse_topics(self.declare_parameter('topics', '').value)
        self.offset = float(self.declare_parameter('start_offset_s', 0.0).value)
        remap = parse_remap(parse_topics(self.declare_parameter('remap', '').value))
        self.clock = bool(self.declare_parameter('clock', False).value)
        self.clock_period = 1.0 / self.declare_parameter('clock_rate_hz', 100.0, frange(1.0, 10000.0)).value
        self.delay = float(self.declare_parameter('delay_s', 1.0, frange(0.0, 3600.0)).value)
        self.stop = stop or threading.Event()
        if not path:
            raise BagError("parameter 'bag_path' is required")
        check_playback(self.rate, self.offset)
        self.bag = open_bag(path)
        self.summary = self.bag.summary()  # full scan: counts, and damage found before playing
        nonempty = {t: s for t, s in self.summary.items() if s.count}
        if wanted:
            missing = [t for t in wanted if t not in nonempty]
            if len(missing) == len(wanted):
                raise BagError(f"topic filter {' '.join(wanted)} matches no recorded messages; "
                               f"bag has: {' '.join(sorted(nonempty)) or 'nothing'}")
            for t in missing:
                self.get_logger().warning(f'{t}: not in the bag (or no messages), ignored')
            self.topics = [t for t in wanted if t in nonempty]
        else:
            self.topics = sorted(nonempty)
        if not self.topics:
            raise BagError(f'{path}: no readable messages' + self._damage_text())
        for t in remap:
            if t not in self.summary:
                self.get_logger().warning(f'remap {t}: not a topic of the bag')
        self.pubs = {}
        for t in self.topics:
            kind = message_class(self.summary[t].type)
            out = remap.get(t, t)
            self.pubs[t] = self.create_publisher(kind, out, recorded_qos(self.summary[t].offered_qos_profiles))
        self.first_ns = min(self.summary[t].first_ns for t in self.topics)
        self.clock_pub = None
        if self.clock:
            from rosgraph_msgs.msg import Clock
            self._clock_msg = Clock
            self.clock_pub = self.create_publisher(Clock, '/clock', 10)
        if self.bag.damaged:
            self.get_logger().warning('playing what is intact:' + self._damage_text())
        self.published = {t: 0 for t in self.topics}

    def _damage_text(self) -> str:
        return ''.join(f'\n  {r.text()}' for r in self.bag.damaged)

    def _publish_clock(self, wall_offset: float) -> None:
        ns = bag_time_ns(wall_offset, self.first_ns, self.rate, self.offset)
        msg = self._clock_msg()
        msg.clock.sec, msg.clock.nanosec = divmod(ns, 10**9)
        self.clock_pub.publish(msg)

    def _wait_until(self, t0: float, due: float) -> bool:
        """Sleep until wall offset ``due`` (publishing /clock meanwhile); False if stopped."""
        while True:
            now = time.monotonic() - t0
            if self.stop.is_set():
                return False
            if now >= due:
                return True
            step = due - now
            if self.clock_pub is not None:
                self._publish_clock(now)
                step = min(step, self.clock_period)
            time.sleep(min(step, 0.1))

    def play(self) -> int:
        """Publish the bag (looping if asked) until it ends or ``stop`` is set."""
        if self.delay and self.stop.wait(self.delay):
            return 0
        sel = set(self.topics)
        while True:
            t0 = time.monotonic()
            msgs = ((m.log_time_ns, m) for m in self.bag.messages(sel))
            for due, _, m in schedule(msgs, self.first_ns, self.rate, self.offset):
                if not self._wait_until(t0, due):
                    return 0
                if self.clock_pub is not None:
                    self._publish_clock(due)
                self.pubs[m.topic].publish(m.data)
                self.published[m.topic] += 1
            if not self.loop or self.stop.is_set():
                return 0

    def report(self) -> str:
        lines = [f'played {sum(self.published.values())} messages from {self.bag.path}']
        w = max(len(t) for t in self.published)
        lines += [f'  {t:<{w}}  {n}' for t, n in self.published.items()]
        if self.bag.damaged:
            lines.append('skipped (damaged or unclosed files):' + self._damage_text())
        return '\n'.join(lines)


def play_until_done(args: list[str] | None = None, **overrides) -> int:
    """Run a Player with the given parameters until the bag ends or SIGINT/SIGTERM (exit code)."""
    stop = threading.Event()
    holder: dict = {}

    def playback(node: Player) -> None:
        try:
            holder['rc'] = node.play()
        finally:
            stop.set()  # ends the spin loop

    def make() -> Player:
        node = Player(stop=stop, **overrides)
        holder['thread'] = threading.Thread(target=playback, args=(node,), daemon=True)
        holder['thread'].start()
        return node
    make.label = 'player'

    def done(node: Player) -> int:
        stop.set()
        holder['thread'].join(5.0)
        print(node.report(), flush=True)
        return holder.get('rc', 1)

    return run_until_signal(make, done, stop=stop, args=args)


def main(args: list[str] | None = None) -> int:
    return play_until_done(args)


if __name__ == '__main__':
    sys.exit(main())
