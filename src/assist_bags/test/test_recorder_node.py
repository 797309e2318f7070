"""Recorder node in this process (own context and ROS domain): the executor never runs its
subscriptions, the receive thread takes every message, the bag is ordered and closes;
the QoS it reads with."""
import time

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Header

from assist_bags.bag import open_bag
from assist_bags.recorder_node import Recorder, adapted_qos

WAIT = 60.0   # "eventually" on a loaded machine; never a speed limit
STREAM = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture
def ctx(ros_context):
    return ros_context


def _spin_until(ex, cond, timeout=WAIT):
    end = time.monotonic() + timeout
    while time.monotonic() < end and not cond():
        ex.spin_once(timeout_sec=0.02)   # a recorder subscription run here would raise
    return cond()


def _recorded(ctx, tmp_path, **params):
    pub_node = Node('bench_pub', context=ctx)
    pubs = {t: pub_node.create_publisher(Header, t, STREAM) for t in ('/s/a', '/s/b')}
    latched = pub_node.create_publisher(Header, '/s/latched', LATCHED)
    latched.publish(Header(frame_id='start'))
    rec = Recorder(context=ctx, bag_dir=str(tmp_path / 'bag'), discovery_period_s=0.05,
                   topics='/s/a /s/b /s/latched', **params)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    ex.add_node(pub_node)
    try:
        assert _spin_until(ex, lambda: len(rec.subs) == 3 and all(p.get_subscription_count() for p in pubs.values()))
        assert rec._discovery.is_canceled()      # the list is complete: no more discovery
        for i in range(400):
            for t, p in pubs.items():
                p.publish(Header(frame_id=f'{t}:{i}'))
            if i % 50 == 0:
                ex.spin_once(timeout_sec=0.0)
        assert _spin_until(ex, lambda: rec.out.written >= 801)
        qos = {t: s.qos_profile for t, s in rec.subs.items()}
        summary = rec.close()
    finally:
        ex.shutdown()
        rec.destroy_node()
        pub_node.destroy_node()
    return summary, qos


def test_every_message_recorded_in_order_without_executor_callbacks(ctx, tmp_path):
    summary, qos = _recorded(ctx, tmp_path)
    assert summary.counts == {'/s/a': 400, '/s/b': 400, '/s/latched': 1} and not any(summary.failed.values())
    times = [m.log_time_ns for m in open_bag(tmp_path / 'bag').messages()]
    assert times == sorted(times)
    ts = get_typestore(Stores.ROS2_JAZZY)
    with Reader(tmp_path / 'bag') as r:
        ids = {}
        for c, _, raw in r.messages():
            ids.setdefault(c.topic, []).append(ts.deserialize_cdr(raw, c.msgtype).frame_id)
    assert ids['/s/a'] == [f'/s/a:{i}' for i in range(400)] and ids['/s/latched'] == ['start']
    assert qos['/s/a'].reliability == ReliabilityPolicy.RELIABLE     # adaptive: as its publisher


def test_best_effort_reads_streams_best_effort_and_latched_topics_reliably(ctx, tmp_path):
    summary, qos = _recorded(ctx, tmp_path, qos_reliability='best_effort')
    assert qos['/s/a'].reliability == ReliabilityPolicy.BEST_EFFORT
    assert qos['/s/latched'].reliability == ReliabilityPolicy.RELIABLE
    assert qos['/s/latched'].durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert summary.counts['/s/latched'] == 1 and summary.counts['/s/a'] > 0


def test_adapted_qos_matches_every_publisher():
    be = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
    assert adapted_qos([STREAM, be], 100).reliability == ReliabilityPolicy.BEST_EFFORT
    assert adapted_qos([STREAM, STREAM], 100).reliability == ReliabilityPolicy.RELIABLE
    assert adapted_qos([LATCHED, STREAM], 100).durability == DurabilityPolicy.VOLATILE
    q = adapted_qos([LATCHED], 7, 'best_effort')
    assert (q.reliability, q.durability, q.depth) == (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, 7)
    assert adapted_qos([STREAM], 7, 'best_effort').reliability == ReliabilityPolicy.BEST_EFFORT
