"""``/diagnostics`` publishing and reading, the same way in every node.

:class:`StatusPublisher` sends one ``DiagnosticArray`` per call. :meth:`StatusPublisher.publish`
puts the node's :class:`~assist_common.task_status.TaskStatus` first (named after the node);
given the node's :class:`~assist_common.control_loop.ControlLoop` it adds the loop's status
``<node>/loop`` second (:func:`loop_status`) and, once the loop has stopped on an exception,
reports the task ``failed`` with the reason ``loop stopped: <exception>`` (:func:`with_loop_error`),
whatever the node's own state was; more statuses (inputs, monitoring) follow. A node that runs
no task (the recorder) sends one plain status with :meth:`StatusPublisher.publish_plain`.
:func:`task_status_of` reads a task status back. QoS is :data:`assist_common.qos.DIAGNOSTICS`,
as ``diagnostic_updater`` publishes.

The loop status, in every node: level and message from :func:`loop_health` - ERROR
``loop stopped: <exception>`` once the loop has failed, else WARN
``rate <r> Hz below nominal <n> Hz`` when :meth:`~assist_common.loop_stats.LoopStats.rate_ok`
says the rate is more than 5 % low, else OK ``rate ok``; values: the loop's
:meth:`~assist_common.loop_stats.LoopStats.summary` (what ``assist run``'s graph metrics and
the tests read by key).
"""
from __future__ import annotations

import dataclasses
from typing import Callable, Iterable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from . import qos, topics
from .loop_stats import LoopStats
from .task_status import ERROR, OK, WARN, TaskState, TaskStatus, format_value

LOOP_SUFFIX = '/loop'      # a node's loop status is named '<node>/loop'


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


def loop_stopped_reason(error: BaseException) -> str:
    """The one wording of a loop that ended on ``error``."""
    return f'loop stopped: {error!r}'


def log_loop_stop(logger) -> Callable[[BaseException], None]:
    """A ControlLoop ``on_error`` that logs the loop's end at ERROR in the one wording
    (:func:`loop_stopped_reason`); ``logger`` is a node's ``get_logger()``."""
    def on_error(error: BaseException) -> None:
        logger.error(loop_stopped_reason(error))
    return on_error


def loop_health(stats: LoopStats, error: BaseException | None = None) -> tuple[int, str]:
    """(level, message) of a loop's status: ERROR once it stopped on ``error``; WARN when its
    rate is more than 5 % below nominal; OK otherwise."""
    if error is not None:
        return ERROR, loop_stopped_reason(error)
    if stats.rate_ok():
        return OK, 'rate ok'
    return WARN, f'rate {stats.rate_hz():.1f} Hz below nominal {stats.nominal_hz:g} Hz'


def loop_status(node_name: str, hardware_id: str, stats: LoopStats,
                error: BaseException | None = None) -> DiagnosticStatus:
    """``<node>/loop``: :func:`loop_health` and the stats' summary."""
    level, message = loop_health(stats, error)
    return plain_status(node_name + LOOP_SUFFIX, hardware_id, level, message, stats.summary())


def with_loop_error(status: TaskStatus, error: BaseException | None) -> TaskStatus:
    """``status``, or - once the loop stopped on ``error`` - the same status ``failed`` with
    the reason :func:`loop_stopped_reason` (task time, count and values kept)."""
    if error is None:
        return status
    return dataclasses.replace(status, state=TaskState.FAILED, reason=loop_stopped_reason(error))


class StatusPublisher:
    def __init__(self, node, hardware_id: str):
        self.node, self.hw = node, hardware_id
        self.pub = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.DIAGNOSTICS)

    def publish(self, status: TaskStatus, more: Iterable[DiagnosticStatus] = (), loop=None) -> None:
        """The task status, then (with ``loop``, a :class:`~assist_common.control_loop.ControlLoop`:
        its ``stats`` and ``error``) the loop status, then ``more``; with a loop
        that has stopped on an exception the task status says ``failed`` (:func:`with_loop_error`)."""
        name = self.node.get_name()
        if loop is None:
            statuses = [diagnostic_status(name, self.hw, status), *more]
        else:
            error = loop.error       # read once: both statuses tell the same story
            statuses = [diagnostic_status(name, self.hw, with_loop_error(status, error)),
                        loop_status(name, self.hw, loop.stats, error), *more]
        self._send(statuses)

    def publish_plain(self, level: int, message: str, values: dict) -> None:
        """One status named after the node that is not a task status."""
        self._send([plain_status(self.node.get_name(), self.hw, level, message, values)])

    def _send(self, statuses: list[DiagnosticStatus]) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = self.node.get_clock().now().to_msg()
        arr.status = statuses
        self.pub.publish(arr)
