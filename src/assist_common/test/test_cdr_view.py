"""cdr_view against rclpy's own (de)serialization of the same messages, and its refusals."""
import math
import struct

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped, TwistStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from assist_common import cdr_view
from assist_common.ros_msgs import (InputError, pose_stamped, pose_stamped_bytes, read_float64_array, read_joint_state,
                                    read_pose, read_twist, to_seconds, twist_stamped, twist_stamped_bytes)

FRAMES = st.text(alphabet='abcdefghijklmnopqrstuvwxyz_/0123456789', max_size=40)
FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
STAMPS = st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(0, 999_999_999))


def _same(a: np.ndarray, b) -> bool:
    """Bit for bit, NaN included."""
    return np.asarray(a, float).tobytes() == np.asarray(b, float).tobytes()


@settings(max_examples=300, deadline=None)
@given(FRAMES, STAMPS, st.lists(FLOATS, min_size=7, max_size=7))
def test_pose_stamped_reads_as_rclpy_decodes_it(frame, stamp, v):
    m = PoseStamped()
    m.header.frame_id, (m.header.stamp.sec, m.header.stamp.nanosec) = frame, stamp
    p, o = m.pose.position, m.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = v
    buf = serialize_message(m)
    got = cdr_view.stamped_doubles(buf, 7)
    ref = deserialize_message(buf, PoseStamped)
    assert got is not None
    assert got.frame_id == ref.header.frame_id and got.stamp_s == to_seconds(ref.header.stamp)
    assert _same(got.values, [ref.pose.position.x, ref.pose.position.y, ref.pose.position.z,
                              ref.pose.orientation.x, ref.pose.orientation.y, ref.pose.orientation.z,
                              ref.pose.orientation.w])


@settings(max_examples=200, deadline=None)
@given(FRAMES, STAMPS, st.lists(FLOATS, min_size=6, max_size=6))
def test_twist_stamped_reads_as_rclpy_decodes_it(frame, stamp, v):
    m = TwistStamped()
    m.header.frame_id, (m.header.stamp.sec, m.header.stamp.nanosec) = frame, stamp
    m.twist.linear.x, m.twist.linear.y, m.twist.linear.z = v[:3]
    m.twist.angular.x, m.twist.angular.y, m.twist.angular.z = v[3:]
    got = read_twist(serialize_message(m))
    assert got.frame_id == frame and got.stamp_s == to_seconds(m.header.stamp)
    assert _same(got.values, v)


@settings(max_examples=300, deadline=None)
@given(FRAMES, STAMPS, st.lists(FRAMES, max_size=8), st.data())
def test_joint_state_reads_as_rclpy_decodes_it(frame, stamp, names, data):
    """Names of every length (so every padding), positions as many as the names or not,
    velocity and effort present or empty."""
    k = data.draw(st.sampled_from([len(names), 0, len(names) + 1]))
    pos = data.draw(st.lists(FLOATS, min_size=k, max_size=k))
    vel = data.draw(st.lists(FLOATS, max_size=3))
    m = JointState(name=names, position=pos, velocity=vel, effort=vel[:1])
    m.header.frame_id, (m.header.stamp.sec, m.header.stamp.nanosec) = frame, stamp
    buf = serialize_message(m)
    got = cdr_view.joint_positions(buf)
    ref = deserialize_message(buf, JointState)
    assert got is not None
    assert got.names == tuple(ref.name) and got.frame_id == ref.header.frame_id
    assert got.stamp_s == to_seconds(ref.header.stamp) and _same(got.positions, ref.position)
    assert _same(got.velocities, ref.velocity)


@settings(max_examples=200, deadline=None)
@given(st.lists(FLOATS, max_size=12))
def test_float64_array_reads_as_rclpy_decodes_it(data):
    buf = serialize_message(Float64MultiArray(data=data))
    got = cdr_view.float64_array(buf)
    assert got is not None and _same(got, deserialize_message(buf, Float64MultiArray).data)


def test_a_layout_with_dimensions_is_left_to_rclpy():
    m = Float64MultiArray(data=[1.0, 2.0])
    m.layout.dim = [MultiArrayDimension(label='joints', size=2, stride=2)]
    buf = serialize_message(m)
    assert cdr_view.float64_array(buf) is None
    assert read_float64_array(buf).tolist() == [1.0, 2.0]


def _big_endian(buf: bytes) -> bytes:
    return b'\x00\x00' + buf[2:]


def test_other_encapsulations_and_short_buffers_are_refused_and_read_in_full():
    """Big-endian (0x00 0x00) is not read here: None, and read_* goes to rclpy. A buffer
    cut short, or a count or length past its end, is refused, never read out of bounds."""
    m = PoseStamped()
    m.header.frame_id = 'world'
    m.pose.orientation.w = 1.0
    buf = serialize_message(m)
    assert cdr_view.stamped_doubles(_big_endian(buf), 7) is None
    for cut in range(len(buf)):
        assert cdr_view.stamped_doubles(buf[:cut], 7) is None
    js = serialize_message(JointState(name=['a', 'b'], position=[1.0, 2.0]))
    for cut in range(len(js)):
        got = cdr_view.joint_positions(js[:cut])
        assert got is None or (got.names == ('a', 'b') and got.positions.tolist() == [1.0, 2.0])
    huge = js[:20] + struct.pack('<I', 10**6) + js[24:]        # the name count
    assert cdr_view.joint_positions(huge) is None
    long_frame = buf[:12] + struct.pack('<I', 10**6) + buf[16:]
    assert cdr_view.stamped_doubles(long_frame, 7) is None
    assert cdr_view.float64_array(b'\x00\x01\x00\x00') is None


def test_a_big_endian_message_is_read_by_rclpy_instead():
    """CDR written big-endian (encapsulation 0x00 0x00), as another DDS may send it: the
    fast path declines, and read_* gives the values through rclpy."""
    be = b'\x00\x00\x00\x00' + struct.pack('>III', 0, 0, 2) + bytes(4) + struct.pack('>dd', 1.5, -2.0)
    assert cdr_view.float64_array(be) is None
    assert read_float64_array(be).tolist() == [1.5, -2.0]
    pose = (b'\x00\x00\x00\x00' + struct.pack('>iII', 12, 500_000_000, 6) + b'world\x00' + bytes(6)
            + struct.pack('>7d', 0.25, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0))
    assert cdr_view.stamped_doubles(pose, 7) is None
    got = read_pose(pose)
    assert (got.stamp_s, got.frame_id, got.values.tolist()) == (12.5, 'world', [0.25, 0, 0, 0, 0, 0, 1.0])
    js = JointState(name=['a'], position=[math.pi])
    assert read_joint_state(serialize_message(js)).positions.tolist() == [math.pi]


def test_values_are_writeable_copies_of_the_buffer():
    got = cdr_view.float64_array(serialize_message(Float64MultiArray(data=[1.0, 2.0])))
    got[0] = 5.0
    assert got.tolist() == [5.0, 2.0]


@pytest.mark.parametrize('n', [0, 1, 3, 4, 5, 8])
def test_frame_ids_of_every_padding_length(n):
    m = TwistStamped()
    m.header.frame_id = 'x' * n
    m.twist.angular.z = -2.5
    got = cdr_view.stamped_doubles(serialize_message(m), 6)
    assert got.frame_id == 'x' * n and got.values[5] == -2.5


@settings(max_examples=200, deadline=None)
@given(st.lists(FLOATS, max_size=12))
def test_float64_array_bytes_are_what_rclpy_reads(data):
    buf = cdr_view.float64_array_bytes(data)
    assert _same(deserialize_message(buf, Float64MultiArray).data, data)
    assert _same(cdr_view.float64_array(buf), data)


@settings(max_examples=300, deadline=None)
@given(FRAMES, STAMPS, st.lists(FRAMES, min_size=1, max_size=8), st.data())
def test_joint_state_writer_bytes_are_what_rclpy_reads(frame, stamp, names, data):
    n = len(names)
    pos, vel = (data.draw(st.lists(FLOATS, min_size=n, max_size=n)) for _ in range(2))
    eff = data.draw(st.sampled_from([[], [0.5] * n]))
    buf = cdr_view.JointStateWriter(names, frame)(stamp[0], stamp[1], pos, vel, eff)
    ref = deserialize_message(buf, JointState)
    assert list(ref.name) == names and ref.header.frame_id == frame
    assert (ref.header.stamp.sec, ref.header.stamp.nanosec) == stamp
    assert _same(ref.position, pos) and _same(ref.velocity, vel) and _same(ref.effort, eff)


def test_joint_state_writer_refuses_arrays_of_another_length():
    w = cdr_view.JointStateWriter(['a', 'b'])
    with pytest.raises(ValueError):
        w(0, 0, [1.0], [0.0, 0.0])


@settings(max_examples=300, deadline=None)
@given(FRAMES, st.floats(-1e9, 2e9, allow_nan=False), st.lists(FLOATS, min_size=7, max_size=7))
def test_pose_and_twist_bytes_are_the_messages_rclpy_serializes(frame, stamp, v):
    """The same bytes as rclpy's serialization of pose_stamped / twist_stamped, padding aside:
    compared as the messages rclpy reads back."""
    got = deserialize_message(pose_stamped_bytes(stamp, v[:3], v[3:], frame), PoseStamped)
    ref = pose_stamped(stamp, v[:3], v[3:], frame)
    assert got.header == ref.header
    assert _same([got.pose.position.x, got.pose.position.y, got.pose.position.z, got.pose.orientation.x,
                  got.pose.orientation.y, got.pose.orientation.z, got.pose.orientation.w], v)
    tw = deserialize_message(twist_stamped_bytes(stamp, v[:3], v[3:6], frame), TwistStamped)
    ref = twist_stamped(stamp, v[:3], v[3:6], frame)
    assert tw.header == ref.header
    assert _same([tw.twist.linear.x, tw.twist.linear.y, tw.twist.linear.z, tw.twist.angular.x,
                  tw.twist.angular.y, tw.twist.angular.z], v[:6])


@pytest.mark.parametrize('read', [read_pose, read_twist, read_joint_state, read_float64_array])
def test_bytes_that_are_no_such_message_raise_input_error(read):
    """Neither the fast path nor rclpy reads them: InputError, which refuses the sample."""
    for buf in (b'', b'\x00\x01\x00\x00\xff\xff\xff\xff', b'\x00\x01\x00\x00' + b'\x05\x00\x00\x00' * 3):
        with pytest.raises(InputError, match='not a valid'):
            read(buf)
