"""ros_msgs: stamps to and from builtin_interfaces/Time, and the pose / twist checks."""
import math

import pytest
from geometry_msgs.msg import PoseStamped, TwistStamped

from assist_common.ros_msgs import InputError, OrientationError, check_pose, check_twist, to_seconds, to_time


@pytest.mark.parametrize('seconds', [0.0, 1.5, 1234567.123456789, 17.000000001])
def test_to_time_round_trips_to_the_nanosecond(seconds):
    t = to_time(seconds)
    assert 0 <= t.nanosec < 1_000_000_000
    assert abs(to_seconds(t) - seconds) < 2e-9


def test_epoch_stamps_round_trip_to_the_same_float():
    """Wall-clock stamps (1.8e9 s): seconds * 1e9 has a 256 ns spacing there, so the stamp must
    be split before rounding; every float comes back unchanged (its own spacing is 238 ns)."""
    import numpy as np
    rng = np.random.default_rng(1)
    for t in 1797331824.0 + rng.random(2000):
        t = float(t)
        assert to_seconds(to_time(t)) == t
    assert to_seconds(to_time(1797331824.0671525)) == 1797331824.0671525   # seen failing in CI


def test_a_fraction_rounding_up_to_a_second_carries():
    t = to_time(5.9999999999)           # 0.1 ns short of 6 s
    assert (t.sec, t.nanosec) == (6, 0)  # not (5, 0): a stamp a second back


def _pose(frame='world', q=(0.0, 0.0, 0.0, 1.0), p=(0.1, 0.2, 0.3)):
    m = PoseStamped()
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y, m.pose.position.z = p
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = q
    return m


def test_check_pose_accepts_a_unit_quaternion_in_world():
    p, q = check_pose(_pose())
    assert p.tolist() == [0.1, 0.2, 0.3] and q.tolist() == [0.0, 0.0, 0.0, 1.0]


@pytest.mark.parametrize('msg, what, orientation', [
    (_pose(frame='map'), 'frame_id', False),
    (_pose(p=(math.nan, 0.0, 0.0)), 'position is not finite', False),
    (_pose(p=(math.nan, 0.0, 0.0), q=(0.0, 0.0, 0.0, 0.9)), 'position is not finite', False),
    (_pose(q=(0.0, 0.0, math.inf, 1.0)), 'orientation is not finite', True),
    (_pose(q=(0.0, 0.0, 0.0, 0.9)), 'norm 0.9000', True),
])
def test_check_pose_refuses(msg, what, orientation):
    """The type tells a bad quaternion from a bad frame or position (checked first)."""
    with pytest.raises(InputError, match=what) as err:
        check_pose(msg)
    assert isinstance(err.value, OrientationError) is orientation


def test_check_twist_refuses_non_finite_values():
    m = TwistStamped()
    m.header.frame_id = 'world'
    m.twist.angular.z = math.nan
    with pytest.raises(InputError, match='not finite'):
        check_twist(m)
