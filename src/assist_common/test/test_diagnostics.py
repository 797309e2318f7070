"""diagnostics: a TaskStatus in a DiagnosticStatus and back; StatusPublisher on a real node."""
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from assist_common import qos, topics
from assist_common.diagnostics import StatusPublisher, diagnostic_status, plain_status, task_status_of
from assist_common.task_status import TaskState, TaskStatus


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
        ex.shutdown()
        node.destroy_node()
        reader.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
