"""The ``assist view`` process: one rclpy node that is never spun, and a Foxglove server.

``serve(port, host, topics, throttle_hz)`` joins the caller's ``ROS_DOMAIN_ID`` (and
``ROS_AUTOMATIC_DISCOVERY_RANGE``; unset, localhost, as ``assist run`` does), starts a
Foxglove WebSocket server (``foxglove-sdk``, subprotocol ``foxglove.sdk.v1``, the
``foxglove.websocket.v1`` protocol under its new name) and prints the URL
(:mod:`.recipe`). One thread, a :class:`~assist_common.control_loop.ControlLoop` at
``throttle_hz`` H, does all the ROS work; each tick:

1. every :data:`DISCOVERY_PERIOD_S`: the graph's topics with publishers, through
   :class:`.channel_book.ChannelBook`; a new topic becomes a channel (``ros2msg`` schema
   from :func:`assist_bags.bag.msgdefs.message_definition`, ``cdr`` messages), a topic
   gone for two rounds is unadvertised;
2. the channels some client subscribes to (``Channel.has_sinks()``) get a raw ROS reader
   (keep-last 1; latched or best effort, :func:`.channel_book.reads_latched`), the others
   lose theirs;
3. each reader's newest sample, if a new one came, is taken (CDR bytes, never decoded)
   and logged on its channel with the DDS receive time as log time. A latched topic's
   last sample is kept and sent again when another client subscribes (its reader saw it
   only once).

Nothing is subscribed while no client is, so the graph's writers send the view nothing;
the view's own cost is then the tick (H per second, a ``has_sinks()`` per channel) and a
graph query per second. The node never spins: it has no timers, services or callbacks
(``enable_rosout=False``, no parameter services); readers are polled with
``take_message``.

SIGINT / SIGTERM: the server and node are closed, the number of forwarded messages is
printed, exit 0. Exit 2: bad arguments, the port cannot be bound, or the loop failed.
``ASSIST_NICE`` (``assist run --view`` sets 10) lowers the process's priority first.
"""
from __future__ import annotations

import math
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Iterable

import foxglove
import rclpy
from foxglove.websocket import ServerListener
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from assist_bags.bag.decode import message_class
from assist_common.middleware import discovery_label, transport_env
from assist_bags.bag.msgdefs import message_definition
from assist_common.control_loop import ControlLoop

from .channel_book import ChannelBook, TopicFilter, readers_to_change, reads_latched
from .recipe import banner, ws_url

DEFAULT_PORT = 8765          # the Foxglove app's default WebSocket port
DEFAULT_THROTTLE_HZ = 30.0
MAX_THROTTLE_HZ = 1000.0
DISCOVERY_PERIOD_S = 1.0
MAX_TAKES = 4                # per reader per tick: a keep-last-1 reader holds one sample
NODE_NAME = 'assist_view'


class ViewError(Exception):
    """Bad arguments or environment: one line on stderr, exit 2."""


@dataclass
class Served:
    """One served topic: its Foxglove channel and, while a client subscribes, its reader."""
    channel: Any
    type_name: str
    msg_type: type
    reader: Any = None
    latched: bool = False
    last: tuple[bytes, int] | None = None   # a latched topic's last (payload, log time)
    forwarded: int = 0


class _Subscriptions(ServerListener):
    """Foxglove ``ServerListener``: notes channels a client just subscribed to (called on
    the server's thread; the tick reads and clears the set)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._new: set[int] = set()

    def on_subscribe(self, client, channel) -> None:
        with self._lock:
            self._new.add(channel.id)

    def take(self) -> set[int]:
        with self._lock:
            out, self._new = self._new, set()
        return out


class LiveView:
    """The graph's topics as Foxglove channels on ``context`` (see the module doc)."""

    def __init__(self, node, context, topic_filter: TopicFilter, subscriptions: _Subscriptions,
                 say: Callable[[str], None] = lambda s: None):
        self.node = node
        self.context = context
        self.book = ChannelBook(topic_filter)
        self.served: dict[str, Served] = {}
        self.by_channel: dict[int, str] = {}
        self.subscriptions = subscriptions
        self.say = say
        self.forwarded_closed = 0
        self._next_discovery = 0.0

    # -- discovery -----------------------------------------------------------------
    def graph(self) -> dict[str, str]:
        """Topic → type (the first, as ``ros2 bag`` takes it) of every topic with a publisher."""
        out = {}
        for name, types in self.node.get_topic_names_and_types():
            if types and self.node.count_publishers(name) > 0:
                out[name] = types[0]
        return out

    def discover(self) -> None:
        changes = self.book.update(self.graph())
        for name in changes.removed:
            self._close(name)
            self.say(f'  - {name}')
        for name, type_name in changes.added:
            try:
                kind = message_class(type_name)
                text = message_definition(type_name)
            except (LookupError, ValueError) as exc:   # BagError, UnknownMessageType
                self.book.refuse(name, str(exc))
                print(f'assist view: not serving {name}: {exc}', file=sys.stderr, flush=True)
                continue
            schema = foxglove.Schema(name=type_name, encoding='ros2msg', data=text.encode())
            channel = foxglove.Channel(name, schema=schema, message_encoding='cdr', context=self.context)
            self.served[name] = Served(channel, type_name, kind)
            self.by_channel[channel.id()] = name
            self.say(f'  + {name} [{type_name}]')

    def _close(self, name: str) -> None:
        s = self.served.pop(name, None)
        if s is None:
            return
        self._close_reader(s)
        self.by_channel.pop(s.channel.id(), None)
        self.forwarded_closed += s.forwarded
        s.channel.close()

    # -- readers -------------------------------------------------------------------
    def _open_reader(self, name: str, s: Served) -> None:
        offered = [(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE,
                    i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL)
                   for i in self.node.get_publishers_info_by_topic(name)]
        s.latched = reads_latched(offered)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=1,
            reliability=ReliabilityPolicy.RELIABLE if s.latched else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if s.latched else DurabilityPolicy.VOLATILE)
        s.reader = self.node.create_subscription(s.msg_type, name, _never_called, qos, raw=True)

    def _close_reader(self, s: Served) -> None:
        if s.reader is not None:
            self.node.destroy_subscription(s.reader)
            s.reader = None

    def _newest(self, s: Served) -> tuple[bytes, int] | None:
        got = None
        for _ in range(MAX_TAKES):
            with s.reader.handle:
                taken = s.reader.handle.take_message(s.msg_type, True)
            if taken is None:
                break
            got = taken
        if got is None:
            return None
        data, info = got
        return data, int(info.get('received_timestamp') or 0) or time.time_ns()

    # -- the tick ------------------------------------------------------------------
    def tick(self, dt: float = 0.0) -> None:
        now = time.monotonic()
        if now >= self._next_discovery:
            self._next_discovery = now + DISCOVERY_PERIOD_S
            self.discover()
        demanded = [n for n, s in self.served.items() if s.channel.has_sinks()]
        to_open, to_close = readers_to_change(demanded, [n for n, s in self.served.items() if s.reader])
        for name in to_close:
            self._close_reader(self.served[name])
        for name in to_open:
            self._open_reader(name, self.served[name])
        for s in self.served.values():
            if s.reader is None:
                continue
            newest = self._newest(s)
            if newest is not None:
                s.channel.log(newest[0], log_time=newest[1])
                s.forwarded += 1
                if s.latched:
                    s.last = newest
        for cid in self.subscriptions.take():   # a latched topic's last sample for a new subscriber
            s = self.served.get(self.by_channel.get(cid, ''))
            if s is not None and s.latched and s.last is not None and s.reader is not None:
                s.channel.log(s.last[0], log_time=s.last[1])

    @property
    def forwarded(self) -> int:
        return self.forwarded_closed + sum(s.forwarded for s in self.served.values())

    def close(self) -> None:
        for name in list(self.served):
            self._close(name)


def _never_called(*_args) -> None:   # the node is never spun: readers are polled
    return None


def _apply_nice() -> None:
    raw = os.environ.get('ASSIST_NICE', '').strip()
    if raw:
        try:
            os.nice(int(raw))
        except (ValueError, OSError):
            print(f'assist view: ASSIST_NICE={raw!r} not applied', file=sys.stderr, flush=True)


def _check(port: int, throttle_hz: float) -> None:
    if not 0 <= int(port) <= 65535:
        raise ViewError(f'--port {port}: not in [0, 65535] (0: any free port)')
    if not (math.isfinite(throttle_hz) and 0 < throttle_hz <= MAX_THROTTLE_HZ):
        raise ViewError(f'--throttle-hz {throttle_hz}: not in (0, {MAX_THROTTLE_HZ:g}] Hz')


def _domain_id() -> int:
    raw = os.environ.get('ROS_DOMAIN_ID', '').strip() or '0'
    try:
        did = int(raw)
    except ValueError:
        raise ViewError(f'ROS_DOMAIN_ID={raw!r} is not an integer') from None
    if not 0 <= did <= 232:
        raise ViewError(f'ROS_DOMAIN_ID={did}: not in [0, 232]')
    return did


def serve(port: int = DEFAULT_PORT, host: str = '127.0.0.1', topics: Iterable[str] | None = None,
          throttle_hz: float = DEFAULT_THROTTLE_HZ, quiet: bool = False) -> int:
    """Serve until SIGINT/SIGTERM; 0 then, 2 on bad arguments or a failure."""
    try:
        _check(port, throttle_hz)
        did = _domain_id()
    except ViewError as exc:
        print(f'assist view: {exc}', file=sys.stderr, flush=True)
        return 2
    _apply_nice()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.update(transport_env(os.environ))
    stop = threading.Event()
    old = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = server = view = loop = None
    failure: list[BaseException] = []
    try:
        node = rclpy.create_node(NODE_NAME, enable_rosout=False, start_parameter_services=False)
        context = foxglove.Context()
        subscriptions = _Subscriptions()
        try:
            server = foxglove.start_server(name=f'assist view (ROS_DOMAIN_ID={did})', host=host, port=int(port),
                                           context=context, server_listener=subscriptions)
        except Exception as exc:  # noqa: BLE001 - the SDK raises RuntimeError and others on bind failures
            print(f'assist view: cannot serve on {host}:{port}: {exc}', file=sys.stderr, flush=True)
            return 2
        url = ws_url(host, server.port)
        print(banner(url, did, discovery_label(os.environ), throttle_hz), flush=True)
        say = (lambda s: None) if quiet else (lambda s: print(s, flush=True))
        view = LiveView(node, context, TopicFilter(topics), subscriptions, say)

        def on_error(exc: BaseException) -> None:
            failure.append(exc)
            stop.set()

        loop = ControlLoop(throttle_hz, view.tick, NODE_NAME, on_error=on_error)
        while not stop.wait(0.2):
            pass
    finally:
        for s in old:
            signal.signal(s, signal.SIG_IGN)
        if loop is not None:
            loop.stop(timeout=2.0)
        if view is not None:
            view.close()
            print(f'assist view: stopped; {view.forwarded} messages forwarded', flush=True)
        if server is not None:
            server.stop()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for s, h in old.items():
            signal.signal(s, h)
    if failure:
        print(f'assist view: {type(failure[0]).__name__}: {failure[0]}', file=sys.stderr, flush=True)
        return 2
    return 0
