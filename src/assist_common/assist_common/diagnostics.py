"""``/diagnostics`` publishing and reading, the same way in every node.

:class:`StatusPublisher` sends one ``DiagnosticArray`` whose first status is the node's
:class:`~assist_common.task_status.TaskStatus` (named after the node) and, optionally,
more statuses (loop timing, inputs). :func:`task_status_of` reads a status back.
QoS is :data:`assist_common.qos.DIAGNOSTICS`, as ``diagnostic_updater`` publishes.
"""
from __future__ import annotations

from typing import Iterable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from . import qos, topics
from .task_status import TaskStatus, format_value


def diagnostic_status(name: str, hardware_id: str, status: TaskStatus) -> DiagnosticStatus:
    return DiagnosticStatus(level=bytes([status.level]), name=name, message=status.message,
                            hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=v) for k, v in status.key_values()])


def plain_status(name: str, hardware_id: str, level: int, message: str, values: dict) -> DiagnosticStatus:
    """A status that is not a task status (e.g. loop timing)."""
    return DiagnosticStatus(level=bytes([level]), name=name, message=message, hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=format_value(v)) for k, v in values.items()])


def task_status_of(st: DiagnosticStatus) -> TaskStatus | None:
    return TaskStatus.from_key_values({kv.key: kv.value for kv in st.values})


class StatusPublisher:
    def __init__(self, node, hardware_id: str):
        self.node, self.hw = node, hardware_id
        self.pub = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.DIAGNOSTICS)

    def publish(self, status: TaskStatus, more: Iterable[DiagnosticStatus] = ()) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = self.node.get_clock().now().to_msg()
        arr.status = [diagnostic_status(self.node.get_name(), self.hw, status), *more]
        self.pub.publish(arr)
