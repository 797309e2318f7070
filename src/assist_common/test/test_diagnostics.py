"""diagnostics: a TaskStatus in a DiagnosticStatus and back; StatusPublisher on a real node."""
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from assist_common import qos, topics
from assist_common.diagnostics import (StatusPublisher, diagnostic_status, log_loop_stop, loop_health, loop_status,
                                       plain_status, task_status_of, with_loop_error)
from assist_common.loop_stats import LoopStats
from assist_common.task_status import ERROR, OK, WARN, TaskState, TaskStatus


def _stats(rate_hz: float, nominal_hz: float = 100.0) -> LoopStats:
    st = LoopStats(nominal_hz)
    for k in range(20):
        st.tick(k / rate_hz, k / rate_hz + 0.001)
    return st


class _Loop:
    def __init__(self, stats, error=None):
        self.stats, self.error = stats, error


def test_task_status_through_a_diagnostic_status():
    st = TaskStatus(TaskState.HOLDING, reason='head: stale', t=4.5, rejected_inputs=2, values={'d_m': 0.25})
    msg = diagnostic_status('feeding_planner', 'assist_planner/feeding', st)
    assert msg.name == 'feeding_planner' and msg.hardware_id == 'assist_planner/feeding'
    assert msg.level == DiagnosticStatus.WARN and msg.message == 'head: stale'
    back = task_status_of(msg)
    assert back == TaskStatus(TaskState.HOLDING, 'head: stale', 4.5, 2, {'d_m': 0.25})


@pytest.mark.parametrize('state, level', [(TaskState.RUNNING, DiagnosticStatus.OK),
                                          (TaskState.FAILED, DiagnosticStatus.ERROR),
                                          (TaskState.DONE, DiagnosticStatus.OK)])
def test_levels_are_diagnostic_levels(state, level):
    assert diagnostic_status('n', 'hw', TaskStatus(state)).level == level


def test_a_plain_status_is_not_a_task_status():
    msg = plain_status('feeding_planner/loop', 'hw', 1, 'rate low', {'rate_hz': 91.5, 'late_ticks': 3, 'ok': False})
    assert msg.level == DiagnosticStatus.WARN and msg.message == 'rate low'
    assert {kv.key: kv.value for kv in msg.values} == {'rate_hz': '91.5', 'late_ticks': '3', 'ok': 'false'}
    assert task_status_of(msg) is None


def test_loop_health_says_ok_low_rate_or_stopped_the_same_way_everywhere():
    assert loop_health(_stats(100.0)) == (OK, 'rate ok')
    assert loop_health(_stats(96.0)) == (OK, 'rate ok')          # within 5 %
    assert loop_health(_stats(80.0)) == (WARN, 'rate 80.0 Hz below nominal 100 Hz')
    level, message = loop_health(_stats(100.0), ValueError('boom'))
    assert level == ERROR and message == "loop stopped: ValueError('boom')"


def test_loop_status_is_named_after_the_node_and_carries_the_summary():
    st = _stats(80.0)
    msg = loop_status('ik_node', 'ur5e', st)
    assert msg.name == 'ik_node/loop' and msg.hardware_id == 'ur5e' and msg.level == DiagnosticStatus.WARN
    values = {kv.key: kv.value for kv in msg.values}
    assert list(values) == list(st.summary()) and float(values['rate_hz']) == pytest.approx(80.0)
    assert task_status_of(msg) is None


def test_log_loop_stop_logs_the_one_wording_at_error():
    class Logger:
        def __init__(self):
            self.errors = []

        def error(self, text):
            self.errors.append(text)

    log = Logger()
    log_loop_stop(log)(RuntimeError('x'))
    assert log.errors == ["loop stopped: RuntimeError('x')"]


def test_a_stopped_loop_fails_the_task_keeping_its_figures():
    st = TaskStatus(TaskState.RUNNING, '', 2.5, 3, {'d_m': 0.1})
    assert with_loop_error(st, None) is st
    failed = with_loop_error(st, RuntimeError('x'))
    assert failed == TaskStatus(TaskState.FAILED, "loop stopped: RuntimeError('x')", 2.5, 3, {'d_m': 0.1})


def test_status_publisher_sends_the_task_status_first(ros_domain):
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node, reader = Node('imitation_controller', context=ctx), Node('reader', context=ctx)
        got = []
        reader.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, got.append, qos.DIAGNOSTICS)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        ex.add_node(reader)
        pub = StatusPublisher(node, 'assist_estimator/imitation')
        extra = plain_status('imitation_controller/loop', 'assist_estimator/imitation', 0, 'ok', {'rate_hz': 100.0})
        end = time.monotonic() + 30.0
        while not got and time.monotonic() < end:
            pub.publish(TaskStatus(TaskState.RUNNING, t=1.0), more=[extra])
            ex.spin_once(timeout_sec=0.1)
        assert got, 'no /diagnostics received'
        arr = got[0]
        assert [s.name for s in arr.status] == ['imitation_controller', 'imitation_controller/loop']
        assert task_status_of(arr.status[0]).state is TaskState.RUNNING
        assert task_status_of(arr.status[1]) is None
        assert arr.header.stamp.sec > 0
        got.clear()                                          # with the loop, which has failed
        end = time.monotonic() + 30.0
        while not got and time.monotonic() < end:
            pub.publish(TaskStatus(TaskState.RUNNING, t=1.0), more=[extra],
                        loop=_Loop(_stats(100.0), ValueError('boom')))
            ex.spin_once(timeout_sec=0.1)
        assert got, 'no /diagnostics received'
        arr = got[0]
        assert [s.name for s in arr.status] == ['imitation_controller', 'imitation_controller/loop',
                                                'imitation_controller/loop']
        task = task_status_of(arr.status[0])
        assert task.state is TaskState.FAILED and task.reason == "loop stopped: ValueError('boom')"
        assert arr.status[1].level == DiagnosticStatus.ERROR and arr.status[1].message == task.reason
        got.clear()
        end = time.monotonic() + 30.0
        while not got and time.monotonic() < end:
            pub.publish_plain(OK, 'recording', {'messages': 3})
            ex.spin_once(timeout_sec=0.1)
        assert got and [s.name for s in got[0].status] == ['imitation_controller']
        assert got[0].status[0].message == 'recording' and task_status_of(got[0].status[0]) is None
        ex.shutdown()
        node.destroy_node()
        reader.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
