"""Conversions between numpy arrays and standard ROS messages, and input checks.

Every node converts through these, so a NaN, a non-unit quaternion or a wrong
frame is caught the same way everywhere (:func:`check_pose`). The ``read_*`` functions
decode serialized messages (subscriptions with ``raw=True``) through :mod:`cdr_view`'s fast
path, and through ``rclpy.serialization`` where it does not apply.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion, TwistStamped, Vector3
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, Header

from . import cdr_view
from .cdr_view import JointPositions, Stamped

WORLD = 'world'


def to_time(seconds: float) -> Time:
    """builtin_interfaces/Time of ``seconds``, rounded to the nanosecond (a fraction that
    rounds up to a whole second carries into ``sec``)."""
    sec, nanosec = sec_nanosec(seconds)
    return Time(sec=sec, nanosec=nanosec)


def sec_nanosec(seconds: float) -> tuple[int, int]:
    """(sec, nanosec) of :func:`to_time`."""
    whole = math.floor(seconds)
    nanosec = int(round((seconds - whole) * 1e9))   # the fraction is exact; seconds * 1e9 is not
    if nanosec >= 1_000_000_000:                    # (256 ns apart at today's epoch seconds)
        whole, nanosec = whole + 1, nanosec - 1_000_000_000
    return int(whole), nanosec


def to_seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def header(stamp_s: float, frame: str = WORLD) -> Header:
    return Header(stamp=to_time(stamp_s), frame_id=frame)


def point(v: Sequence[float]) -> Point:
    return Point(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def vector3(v: Sequence[float]) -> Vector3:
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def quaternion(q: Sequence[float]) -> Quaternion:
    """From (x, y, z, w)."""
    return Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))


def pose(p: Sequence[float], q: Sequence[float] = (0.0, 0.0, 0.0, 1.0)) -> Pose:
    return Pose(position=point(p), orientation=quaternion(q))


def pose_stamped(stamp_s: float, p, q=(0.0, 0.0, 0.0, 1.0), frame: str = WORLD) -> PoseStamped:
    return PoseStamped(header=header(stamp_s, frame), pose=pose(p, q))


def twist_stamped(stamp_s: float, linear, angular=(0.0, 0.0, 0.0), frame: str = WORLD) -> TwistStamped:
    msg = TwistStamped(header=header(stamp_s, frame))
    msg.twist.linear = vector3(linear)
    msg.twist.angular = vector3(angular)
    return msg


def pose_stamped_bytes(stamp_s: float, p, q=(0.0, 0.0, 0.0, 1.0), frame: str = WORLD) -> bytes:
    """:func:`pose_stamped`, serialized (for ``Publisher.publish``: no message object)."""
    return cdr_view.stamped_doubles_bytes(*sec_nanosec(stamp_s), frame, (*p, *q))


def twist_stamped_bytes(stamp_s: float, linear, angular=(0.0, 0.0, 0.0), frame: str = WORLD) -> bytes:
    """:func:`twist_stamped`, serialized."""
    return cdr_view.stamped_doubles_bytes(*sec_nanosec(stamp_s), frame, (*linear, *angular))


def xyz(msg) -> np.ndarray:
    """Point / Vector3 -> array."""
    return np.array([msg.x, msg.y, msg.z], float)


def xyzw(msg: Quaternion) -> np.ndarray:
    return np.array([msg.x, msg.y, msg.z, msg.w], float)


class InputError(ValueError):
    """An input message that must not be acted on; the text says why."""


class OrientationError(InputError):
    """A pose whose quaternion is not finite or not unit (its position may be fine)."""


def check_pose(msg: PoseStamped, frame: str = WORLD, check_orientation: bool = True
               ) -> tuple[np.ndarray, np.ndarray]:
    """(position, quaternion) of a PoseStamped, or :class:`InputError` (checked in this order:
    frame, position, then :class:`OrientationError` for the quaternion)."""
    return check_pose_values(msg.header.frame_id, xyz(msg.pose.position), xyzw(msg.pose.orientation),
                             frame, check_orientation)


def check_pose_values(frame_id: str, p: np.ndarray, q: np.ndarray, frame: str = WORLD,
                      check_orientation: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """:func:`check_pose` on a pose's frame, position and quaternion (x, y, z, w)."""
    if frame_id != frame:
        raise InputError(f"frame_id is '{frame_id}', expected '{frame}'")
    if not np.isfinite(p).all():
        raise InputError(f'position is not finite: {p.tolist()}')
    if check_orientation:
        if not np.isfinite(q).all():
            raise OrientationError(f'orientation is not finite: {q.tolist()}')
        n = math.sqrt(float(q @ q))
        if abs(n - 1.0) > 1e-3:
            raise OrientationError(f'orientation quaternion has norm {n:.4f}, expected 1')
    return p, q


def check_twist(msg: TwistStamped, frame: str = WORLD) -> tuple[np.ndarray, np.ndarray]:
    return check_twist_values(msg.header.frame_id, xyz(msg.twist.linear), xyz(msg.twist.angular), frame)


def check_twist_values(frame_id: str, v: np.ndarray, w: np.ndarray, frame: str = WORLD
                       ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`check_twist` on a twist's frame, linear [m/s] and angular [rad/s] parts."""
    if frame_id != frame:
        raise InputError(f"frame_id is '{frame_id}', expected '{frame}'")
    if not (np.isfinite(v).all() and np.isfinite(w).all()):
        raise InputError(f'twist is not finite: {v.tolist()} {w.tolist()}')
    return v, w


# -- serialized messages (a subscription with raw=True): cdr_view's fast path, else rclpy's --
# Each raises InputError for bytes that are not such a message (the sample is refused).
def _deserialize(buf: bytes, kind):
    try:
        return deserialize_message(buf, kind)
    except RuntimeError as exc:          # rclpy's RMWError (a RuntimeError): Fast CDR refused them
        raise InputError(f'not a valid {kind.__name__} ({len(buf)} bytes): {exc}') from None


def _read_stamped(buf: bytes, kind, n: int, values_of) -> Stamped:
    """A Header and ``n`` float64s: cdr_view's reading, else rclpy's (``values_of(msg)``)."""
    got = cdr_view.stamped_doubles(buf, n)
    if got is None:
        m = _deserialize(buf, kind)
        got = Stamped(to_seconds(m.header.stamp), m.header.frame_id, values_of(m))
    return got


def read_pose(buf: bytes) -> Stamped:
    """A serialized PoseStamped as (stamp, frame, [x y z qx qy qz qw])."""
    return _read_stamped(buf, PoseStamped, 7,
                         lambda m: np.concatenate([xyz(m.pose.position), xyzw(m.pose.orientation)]))


def read_twist(buf: bytes) -> Stamped:
    """A serialized TwistStamped as (stamp, frame, [vx vy vz wx wy wz])."""
    return _read_stamped(buf, TwistStamped, 6, lambda m: np.concatenate([xyz(m.twist.linear), xyz(m.twist.angular)]))


def read_joint_state(buf: bytes) -> JointPositions:
    """A serialized JointState as (stamp, frame, names, positions, velocities)."""
    got = cdr_view.joint_positions(buf)
    if got is None:
        m = _deserialize(buf, JointState)
        got = JointPositions(to_seconds(m.header.stamp), m.header.frame_id, tuple(m.name),
                             np.asarray(m.position, float), np.asarray(m.velocity, float))
    return got


def read_float64_array(buf: bytes) -> np.ndarray:
    """A serialized Float64MultiArray's data (its layout is not used)."""
    got = cdr_view.float64_array(buf)
    if got is None:
        got = np.asarray(_deserialize(buf, Float64MultiArray).data, float)
    return got
