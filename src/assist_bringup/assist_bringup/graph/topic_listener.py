"""An rclpy node, in its own context and thread, that records topics.

Used by ``assist run`` to measure a graph from its own topics, and by tests. The recorded
topics are taken in batches every ``POLL_S`` by the listener's thread
(:mod:`assist_common.polled_subscriptions`), each stamped with its middleware receive time, so
a 500 Hz ``/joint_states`` does not cost an executor wake-up per message (``assist run``
took about 37 % of a core that way, on the cores the graph it measures needs); the executor
only serves :meth:`TopicListener.subscribe` callbacks.
"""
from __future__ import annotations

import threading
import time

POLL_S = 0.01       # recorded topics are taken this often
RECORD_DEPTH = 200  # per topic: 0.4 s of a 500 Hz stream between two takes


class TopicListener:
    """Records messages of ``{topic: type}`` in a background executor.

    ``messages[topic]`` is a list of ``(receive_time_s, msg)``. QoS defaults to
    best effort (matches sensor-data and reliable publishers alike); pass
    ``latched`` topics to subscribe transient-local reliable, and ``reliable`` topics
    to subscribe reliable, volatile, keep last 100 (such a reader hears only reliable
    writers: a test that a topic is published reliably, as ``/diagnostics`` must be).
    ``subscribe`` adds a subscription with a callback of the caller's, ``publisher``
    a publisher, both on this listener's node.
    """

    def __init__(self, topics: dict[str, type], latched: tuple[str, ...] = (), name: str = 'test_listener',
                 reliable: tuple[str, ...] = ()):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                               qos_profile_sensor_data)

        from assist_common.polled_subscriptions import PolledSubscriptions
        from assist_common.qos import LATCHED
        reliable_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                                  reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
        record_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
                                reliability=qos_profile_sensor_data.reliability,
                                durability=qos_profile_sensor_data.durability)

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.messages: dict[str, list] = {t: [] for t in topics}
        self._lock = threading.Lock()
        self.polled = PolledSubscriptions(self.node, max_per_take=RECORD_DEPTH)
        for topic, kind in topics.items():
            q = LATCHED if topic in latched else reliable_qos if topic in reliable else record_qos
            self.polled.create(kind, topic, self._cb(topic), q, with_info=True)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _cb(self, topic):
        def cb(msg, info):
            # the receive time on the steady clock: now, less how long ago the middleware got it
            ago = (time.time_ns() - info.get('received_timestamp', 0)) * 1e-9
            t = time.monotonic() - (ago if 0.0 <= ago < 1.0 else 0.0)
            with self._lock:
                self.messages[topic].append((t, msg))
        return cb

    def _spin(self):
        next_take = time.monotonic()
        while self._running and self.context.ok():
            self.executor.spin_once(timeout_sec=max(0.0, min(POLL_S, next_take - time.monotonic())))
            if time.monotonic() >= next_take:
                self.polled.take_all()
                next_take = time.monotonic() + POLL_S

    def count(self, topic: str) -> int:
        with self._lock:
            return len(self.messages[topic])

    def wait_for(self, topic: str, n: int = 1, timeout: float = 20.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.count(topic) >= n:
                return True
            time.sleep(0.05)
        return False

    def publisher(self, kind, topic: str, qos=None):
        from assist_common.qos import COMMAND
        return self.node.create_publisher(kind, topic, qos or COMMAND)

    def subscribe(self, kind, topic: str, callback, qos):
        """A subscription of the caller's (``callback(msg)`` runs in the listener's thread)."""
        return self.node.create_subscription(kind, topic, callback, qos)

    def close(self) -> None:
        self._running = False
        self._thread.join(2.0)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()

    def __enter__(self) -> 'TopicListener':
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def node_names(self) -> list[str]:
        """Names of the nodes currently discovered on this domain."""
        return list(self.node.get_node_names())

    def snapshot(self, topic: str) -> list:
        with self._lock:
            return list(self.messages[topic])
