"""PolledSubscriptions on real rclpy nodes in this process (own context, own ROS domain): the
executor never runs their callbacks; take_all runs one per pending message, oldest first,
in the calling thread, with the middleware's info when asked."""
import threading
import time

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Int32

from assist_common.polled_subscriptions import PolledSubscriptions

WAIT = 30.0   # "eventually" on a loaded machine; never a speed limit
DEPTH10 = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def ctx(ros_context):
    return ros_context


def _wait_matched(pub, ex):
    end = time.monotonic() + WAIT
    while pub.get_subscription_count() == 0 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.02)
    assert pub.get_subscription_count() == 1


def test_the_executor_never_runs_them_and_take_all_runs_each_pending_in_order(ctx):
    node = Node('polled_test', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    got, threads, infos = [], [], []
    polled = PolledSubscriptions(node)
    polled.create(Int32, '/polled_numbers', lambda m: (got.append(m.data), threads.append(threading.get_ident())),
                  DEPTH10)
    polled.create(Int32, '/polled_numbers', lambda m, info: infos.append((m.data, info)), DEPTH10,
                  with_info=True)
    pub = node.create_publisher(Int32, '/polled_numbers', DEPTH10)
    try:
        end = time.monotonic() + WAIT
        while pub.get_subscription_count() < 2 and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)
        assert pub.get_subscription_count() == 2
        for k in range(5):
            pub.publish(Int32(data=k))
        end = time.monotonic() + 0.5
        while time.monotonic() < end:            # the executor runs, but not these callbacks
            ex.spin_once(timeout_sec=0.02)
        assert got == [] and infos == []
        n = 0
        end = time.monotonic() + WAIT
        while n < 10 and time.monotonic() < end:
            n += polled.take_all()
            time.sleep(0.01)
        assert got == [0, 1, 2, 3, 4]
        assert threads == [threading.get_ident()] * 5
        assert [d for d, _ in infos] == [0, 1, 2, 3, 4]
        assert all(info['received_timestamp'] > 0 for _, info in infos)
        assert polled.take_all() == 0 and polled.taken == 10
    finally:
        ex.shutdown()
        node.destroy_node()


def test_take_all_takes_at_most_max_per_take_per_subscription(ctx):
    node = Node('polled_cap', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    got = []
    polled = PolledSubscriptions(node, max_per_take=3)
    polled.create(Int32, '/polled_cap', lambda m: got.append(m.data), DEPTH10)
    pub = node.create_publisher(Int32, '/polled_cap', DEPTH10)
    try:
        _wait_matched(pub, ex)
        for k in range(7):
            pub.publish(Int32(data=k))
        end = time.monotonic() + WAIT
        while len(got) < 7 and time.monotonic() < end:
            assert polled.take_all() <= 3
            time.sleep(0.01)
        assert got == list(range(7))
    finally:
        ex.shutdown()
        node.destroy_node()
