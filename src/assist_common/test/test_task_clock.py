"""TaskClock on real rclpy nodes in this process (own context, own ROS domain):
the latched /assist/start, the ~/start service, the first start wins."""
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import Header
from std_srvs.srv import Trigger

from assist_common import qos, topics
from assist_common.ros_msgs import header, to_seconds
from assist_common.task_clock import TaskClock

WAIT = 30.0   # "eventually" on a loaded machine; never a speed limit


class _Graph:
    def __init__(self, ctx):
        self.ctx = ctx
        self.ex = SingleThreadedExecutor(context=ctx)
        self.nodes = []

    def node(self, name):
        n = Node(name, context=self.ctx)
        self.nodes.append(n)
        self.ex.add_node(n)
        return n

    def spin_until(self, cond, timeout=WAIT):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if cond():
                return True
            self.ex.spin_once(timeout_sec=0.02)
        return cond()

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.02)

    def call_start(self, client):
        assert self.spin_until(lambda: client.service_is_ready()), 'service not discovered'
        fut = client.call_async(Trigger.Request())
        assert self.spin_until(fut.done), 'no answer'
        return fut.result()


@pytest.fixture
def graph(ros_domain):
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    g = _Graph(ctx)
    yield g
    g.ex.shutdown()
    for n in g.nodes:
        n.destroy_node()
    rclpy.shutdown(context=ctx)


def _start_listener(g):
    n = g.node('start_listener')
    got = []
    n.create_subscription(Header, topics.START, got.append, qos.LATCHED)
    return got


def test_not_started_before_any_start(graph):
    clock = TaskClock(graph.node('planner'))
    graph.spin_for(0.3)
    assert not clock.started and clock.t0 is None
    assert clock.t() is None and clock.t(123.0) is None
    assert clock.now() == pytest.approx(time.time(), abs=5.0)   # ROS time of the node clock


def test_latched_start_published_before_the_node_exists(graph):
    pub_node = graph.node('runner')
    stamp = time.time() - 5.0
    pub_node.create_publisher(Header, topics.START, qos.LATCHED).publish(header(stamp))
    seen = []
    clock = TaskClock(graph.node('planner'), on_start=seen.append)
    assert graph.spin_until(lambda: clock.started)
    assert clock.t0 == pytest.approx(stamp, abs=1e-6)
    assert seen == [clock.t0]
    assert clock.t(clock.t0 + 2.5) == pytest.approx(2.5)
    a = clock.now()
    t = clock.t()
    b = clock.now()
    assert a - clock.t0 <= t <= b - clock.t0


def test_service_starts_the_clock_once_and_publishes_start(graph):
    got = _start_listener(graph)
    seen = []
    clock = TaskClock(graph.node('planner'), on_start=seen.append)
    client = graph.node('user').create_client(Trigger, '/planner/start')
    before = clock.now()
    first = graph.call_start(client)
    assert first.success and 'started at' in first.message
    assert clock.started and clock.t0 >= before
    assert graph.spin_until(lambda: len(got) >= 1)
    assert to_seconds(got[0].stamp) == pytest.approx(clock.t0, abs=1e-6)
    assert got[0].frame_id == 'world'
    t0 = clock.t0
    second = graph.call_start(client)
    assert not second.success and 'already started' in second.message
    graph.spin_for(0.3)                    # its own /assist/start comes back: still one start
    assert clock.t0 == t0 and seen == [t0]
    assert len(got) == 1                   # nothing published for the refused call


def test_a_latched_start_wins_over_a_later_service_call(graph):
    stamp = time.time() - 3.0
    graph.node('runner').create_publisher(Header, topics.START, qos.LATCHED).publish(header(stamp))
    got = _start_listener(graph)
    clock = TaskClock(graph.node('planner'))
    assert graph.spin_until(lambda: clock.started)
    answer = graph.call_start(graph.node('user').create_client(Trigger, '/planner/start'))
    assert not answer.success and 'already started' in answer.message
    assert clock.t0 == pytest.approx(stamp, abs=1e-6)
    graph.spin_for(0.3)
    assert [to_seconds(h.stamp) for h in got] == [pytest.approx(stamp, abs=1e-6)]


def test_a_service_start_reaches_the_other_nodes(graph):
    planner = TaskClock(graph.node('planner'))
    ik = TaskClock(graph.node('ik_node'), service=False)
    graph.call_start(graph.node('user').create_client(Trigger, '/planner/start'))
    assert graph.spin_until(lambda: ik.started)
    assert ik.t0 == pytest.approx(planner.t0, abs=1e-6)


def test_without_service_there_is_no_start_service(graph):
    node = graph.node('ik_node')
    TaskClock(node, service=False)
    graph.spin_for(0.2)
    names = [name for name, _ in node.get_service_names_and_types_by_node('ik_node', '/')]
    assert '/ik_node/start' not in names
    assert not node.get_publishers_info_by_topic(topics.START) or all(
        i.node_name != 'ik_node' for i in node.get_publishers_info_by_topic(topics.START))


def test_start_method_first_wins(graph):
    seen = []
    clock = TaskClock(graph.node('planner'), on_start=seen.append, service=False)
    assert clock.start(10.0, 'test') is True
    assert clock.start(20.0, 'test') is False
    assert clock.t0 == 10.0 and seen == [10.0]


def test_the_start_tells_the_processs_loops_when_task_time_0_comes(graph):
    """A start stamped 2 s ahead: the loops get task time 0 on the steady clock, 2 s from now;
    their task-phase figures appear in the summary and count only from then on."""
    from assist_common.control_loop import ControlLoop
    loop = ControlLoop(100.0, lambda dt: None, name='task_phase', autostart=False)
    assert 'task_late_ticks_2p' not in loop.stats.summary()
    stamp = time.time() + 2.0
    graph.node('runner').create_publisher(Header, topics.START, qos.LATCHED).publish(header(stamp))
    clock = TaskClock(graph.node('planner'))
    assert graph.spin_until(lambda: clock.started)
    at = loop.stats.task_start
    assert at is not None
    assert at - time.monotonic() == pytest.approx(stamp - time.time(), abs=0.5)
    loop.stats.tick(at - 0.5, at - 0.499, deadline=at - 0.6)     # 10 periods late, before the task
    loop.stats.tick(at + 0.1, at + 0.101, deadline=at + 0.1)
    s = loop.stats.summary()
    assert s['late_ticks_2p'] == 1 and s['task_late_ticks_2p'] == 0 and s['task_lateness_max_ms'] == 0.0
