"""The graph stop in a node: ``/assist/stop`` and the ``~/resume`` service (the ROS shell
of :class:`~assist_common.graph_stop.StopLatch`, which decides).

  sub /assist/stop   std_msgs/Header, qos.LATCHED (reliable, transient local)
  srv ~/resume       std_srvs/Trigger: lifts the stop (``success: false`` when there was none)

The subscription runs in the executor, the control loop reads :attr:`GraphStop.reason` at its
next tick; both under one lock.
"""
from __future__ import annotations

import threading

from std_msgs.msg import Header
from std_srvs.srv import Trigger

from . import qos, topics
from .graph_stop import StopLatch
from .ros_msgs import to_seconds


class GraphStop:
    def __init__(self, node):
        self.node = node
        self._lock = threading.Lock()
        self.latch = StopLatch(self._now())
        node.create_subscription(Header, topics.STOP, self._on_stop, qos.LATCHED)
        node.create_service(Trigger, '~/resume', self._on_resume)

    def _now(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9

    @property
    def reason(self) -> str | None:
        """Why the node holds (stopped), or None."""
        with self._lock:
            return self.latch.reason

    @property
    def stopped(self) -> bool:
        return self.reason is not None

    def _on_stop(self, msg: Header) -> None:
        stamp = to_seconds(msg.stamp)
        with self._lock:
            was = self.latch.stopped
            held = self.latch.on_stop(stamp)
        log = self.node.get_logger()
        if not held:
            log.info(f'{topics.STOP} stamped {stamp:.3f} ignored: older than this run '
                     f'(started {self.latch.started_s:.3f}) or its last resume')
        elif not was:
            log.warning(f'stopped by {topics.STOP} (stamp {stamp:.3f}): holding until ~/resume')

    def _on_resume(self, _req, res):
        with self._lock:
            res.success = self.latch.resume(self._now())
        res.message = 'resumed' if res.success else 'not stopped'
        if res.success:
            self.node.get_logger().info('resumed (~/resume)')
        return res
