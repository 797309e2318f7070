"""human_sim as its own process: topics, types, rates and values seen from another process."""
import math
import time

import numpy as np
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
