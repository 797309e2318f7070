"""An rclpy node, in its own context and executor thread, that records topics.

Used by ``assist run`` to measure a graph from its own topics, and by tests.
"""
from __future__ import annotations

import threading
import time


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

        from assist_common.qos import LATCHED
        reliable_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                                  reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.messages: dict[str, list] = {t: [] for t in topics}
        self._lock = threading.Lock()
        for topic, kind in topics.items():
            q = LATCHED if topic in latched else reliable_qos if topic in reliable else qos_profile_sensor_data
            self.node.create_subscription(kind, topic, self._cb(topic), q)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _cb(self, topic):
        def cb(msg):
            with self._lock:
                self.messages[topic].append((time.monotonic(), msg))
        return cb

    def _spin(self):
        while self._running and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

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
