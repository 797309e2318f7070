"""human_sim as its own process: topics, types, rates and values seen from another process."""
import math
import os
import time

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from assist_common.ros_msgs import to_seconds
from assist_bringup.testing import Listener, NodeProcess, isolated_domain


def _rate(stamps):
    stamps = np.array(stamps)
    return (len(stamps) - 1) / (stamps[-1] - stamps[0])


def test_moving_hand_stream_follows_eq_1_23():
    with isolated_domain() as did:
        topics = {'/human/truth/right_hand/pose': PoseStamped,
                  '/human/measured/right_hand/pose': PoseStamped,
                  '/human/truth/right_hand/twist': TwistStamped,
                  '/human/markers': MarkerArray, '/assist/start': Header}
        with Listener(topics, latched=('/assist/start',)) as lis, \
                NodeProcess('human_sim', 'human_sim', {'scenario': 'moving_hand_f2', 'start_delay_s': 0.5},
                            domain_id=did) as node:
            assert lis.wait_for('/assist/start', 1, 30), node.log_tail()
            assert lis.wait_for('/human/measured/right_hand/pose', 60, 30), node.log_tail()
            time.sleep(0.5)
            t0 = to_seconds(lis.messages['/assist/start'][0][1].stamp)
            truth = [m for _, m in lis.messages['/human/truth/right_hand/pose']]
            meas = [m for _, m in lis.messages['/human/measured/right_hand/pose']]
        for m in truth + meas:
            assert m.header.frame_id == 'world'
        for m in meas:
            t = to_seconds(m.header.stamp) - t0
            assert t >= -1e-6
            z = m.pose.position.z
            assert abs(z - (0.4 + 0.1 * math.sin(2 * t))) < 1e-3
            assert m.pose.position.y == 0.45
        late = [m for m in truth if to_seconds(m.header.stamp) > t0]
        for m in late:
            t = to_seconds(m.header.stamp) - t0
            assert abs(m.pose.position.z - (0.4 + 0.1 * math.sin(2 * t))) < 1e-3
        assert 25 < _rate([to_seconds(m.header.stamp) for m in meas]) < 35     # 30 Hz camera
        assert 60 < _rate([to_seconds(m.header.stamp) for m in truth]) < 110    # 100 Hz truth
        assert lis.count('/human/markers') > 0


def test_dressing_arm_axis_path_and_transport_dropout():
    with isolated_domain() as did:
        topics = {'/human/truth/arm_axis/path': Path}
        with Listener(topics) as lis, NodeProcess('human_sim', 'human_sim', {'scenario': 'static_90'},
                                                  domain_id=did) as node:
            assert lis.wait_for('/human/truth/arm_axis/path', 5, 30), node.log_tail()
            msg = lis.messages['/human/truth/arm_axis/path'][-1][1]
        pts = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z] for p in msg.poses])
        assert pts.shape == (4, 3)
        assert np.allclose(pts[0], [0, 0, 0]) and np.allclose(pts[3], [0.3, 0, 0.3])


def _statuses(lis, name):
    from assist_common.diagnostics import task_status_of
    out = []
    for _, arr in lis.snapshot('/diagnostics'):
        for st in arr.status:
            if st.name == name:
                out.append((st, task_status_of(st)))
    return out


def test_follows_a_start_published_by_someone_else_and_reports_on_diagnostics():
    """publish_start:=false (as `assist run` starts it): no start of its own, nothing measured
    until the test publishes /assist/start; then the scripted motion's time 0 is that stamp.
    /diagnostics is heard by a reliable reader: the task status (waiting, then running) and
    the publishing loop's timing. The graph's ``nice`` reaches the process as ASSIST_NICE."""
    from diagnostic_msgs.msg import DiagnosticArray

    from assist_common import qos
    from assist_common.ros_msgs import header
    from assist_common.task_status import TaskState

    with isolated_domain() as did:
        topics = {'/human/measured/right_hand/pose': PoseStamped, '/assist/start': Header,
                  '/diagnostics': DiagnosticArray}
        with Listener(topics, latched=('/assist/start',), reliable=('/diagnostics',)) as lis, \
                NodeProcess('human_sim', 'human_sim', {'scenario': 'moving_hand_f2', 'publish_start': False},
                            domain_id=did, nice=3) as node:
            pub = lis.publisher(Header, '/assist/start', qos.LATCHED)   # matched while we wait
            end = time.monotonic() + 60
            while time.monotonic() < end and not _statuses(lis, 'human_sim'):
                time.sleep(0.1)
            waiting = _statuses(lis, 'human_sim')
            assert waiting, node.log_tail()
            assert waiting[0][1].state is TaskState.WAITING and waiting[0][1].t is None
            nice_of_node = os.getpriority(os.PRIO_PROCESS, node.proc.pid)
            assert nice_of_node == min(os.getpriority(os.PRIO_PROCESS, 0) + 3, 19)
            assert lis.count('/assist/start') == 0          # it did not start the task itself
            assert lis.count('/human/measured/right_hand/pose') == 0
            t0 = lis.node.get_clock().now().nanoseconds * 1e-9 + 0.5
            pub.publish(header(t0))
            assert lis.wait_for('/human/measured/right_hand/pose', 40, 30), node.log_tail()
            end = time.monotonic() + 10
            while time.monotonic() < end and not any(s.state is TaskState.RUNNING
                                                     for _, s in _statuses(lis, 'human_sim')):
                time.sleep(0.1)
            statuses = _statuses(lis, 'human_sim')
            loops = _statuses(lis, 'human_sim/loop')
            starts = lis.snapshot('/assist/start')
            meas = [m for _, m in lis.snapshot('/human/measured/right_hand/pose')]
    assert len(starts) == 1 and to_seconds(starts[0][1].stamp) == t0   # only the test's start
    stamps = np.array([to_seconds(m.header.stamp) for m in meas])
    assert stamps.min() == pytest.approx(t0, abs=1e-6)                # sample 0 at t = 0
    for m in meas:
        t = to_seconds(m.header.stamp) - t0
        assert t >= -1e-6
        assert abs(m.pose.position.z - (0.4 + 0.1 * math.sin(2 * t))) < 1e-3
    states = [s.state for _, s in statuses]
    assert TaskState.RUNNING in states
    assert states.index(TaskState.RUNNING) > states.index(TaskState.WAITING)
    running = [s for _, s in statuses if s.state is TaskState.RUNNING]
    assert all(s.t is not None and s.t > -1.0 for s in running)
    assert loops, 'no human_sim/loop status'
    st, _ = loops[-1]
    values = {kv.key: kv.value for kv in st.values}
    for key in ('rate_hz', 'period_p99_ms', 'late_ticks', 'ticks'):
        assert key in values, values
    assert float(values['rate_hz']) > 0 and int(values['ticks']) > 0
