"""Task time for a node: t = now − t0, where t0 is the task's start (ROS time of the node clock).

The start comes from the graph, whoever runs it: the latched ``/assist/start``
(``std_msgs/Header``, its stamp is t0) published by ``assist run``, a launch file or a
user, or a call of this node's ``~/start`` service (``std_srvs/Trigger``), which starts the
task now and publishes ``/assist/start`` so the rest of the graph follows. The first start
wins; later ones are ignored (the service answers ``success: false``). The start also tells the
process's control loops when task time 0 comes on the steady clock, so their diagnostics
keep the lateness of the task apart from start-up (:func:`~assist_common.control_loop.mark_task_start`).
"""
from __future__ import annotations

import time
from typing import Callable

from std_msgs.msg import Header
from std_srvs.srv import Trigger

from . import qos, topics
from .control_loop import mark_task_start
from .ros_msgs import WORLD, header, to_seconds


class TaskClock:
    def __init__(self, node, on_start: Callable[[float], None] | None = None, service: bool = True):
        self.node = node
        self.t0: float | None = None
        self._on_start = on_start
        node.create_subscription(Header, topics.START, self._from_topic, qos.LATCHED)
        self._pub = None
        if service:
            self._pub = node.create_publisher(Header, topics.START, qos.LATCHED)
            node.create_service(Trigger, '~/start', self._from_service)

    @property
    def started(self) -> bool:
        return self.t0 is not None

    def now(self) -> float:
        """The node clock's time [s] (ROS time; sim time under use_sim_time)."""
        return self.node.get_clock().now().nanoseconds * 1e-9

    def t(self, now: float | None = None) -> float | None:
        """Task time [s] at ``now`` (default: the clock's now); None before the start."""
        if self.t0 is None:
            return None
        return (self.now() if now is None else now) - self.t0

    def start(self, t0: float, source: str) -> bool:
        if self.t0 is not None:
            return False
        self.t0 = t0
        mark_task_start(time.monotonic() + (t0 - self.now()))   # the loops' task-phase timing
        self.node.get_logger().info(f'task start at stamp {t0:.3f} ({source})')
        if self._on_start is not None:
            self._on_start(t0)
        return True

    def _from_topic(self, msg: Header) -> None:
        self.start(to_seconds(msg.stamp), topics.START)

    def _from_service(self, request, response):
        now = self.now()
        response.success = self.start(now, '~/start')
        if response.success:
            self._pub.publish(header(now, WORLD))
            response.message = f'started at {now:.3f}'
        else:
            response.message = f'already started at {self.t0:.3f}'
        return response
