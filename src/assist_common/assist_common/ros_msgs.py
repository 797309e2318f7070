"""Conversions between numpy arrays and standard ROS messages, and input checks.

Every node converts through these, so a NaN, a non-unit quaternion or a wrong
frame is caught the same way everywhere (:func:`check_pose`).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion, TwistStamped, Vector3
from std_msgs.msg import Header

WORLD = 'world'


def to_time(seconds: float) -> Time:
    """builtin_interfaces/Time of ``seconds``, rounded to the nanosecond (a fraction that
    rounds up to a whole second carries into ``sec``)."""
    whole = math.floor(seconds)
    nanosec = int(round((seconds - whole) * 1e9))   # the fraction is exact; seconds * 1e9 is not
    if nanosec >= 1_000_000_000:                    # (256 ns apart at today's epoch seconds)
        whole, nanosec = whole + 1, nanosec - 1_000_000_000
    return Time(sec=int(whole), nanosec=nanosec)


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
    if msg.header.frame_id != frame:
        raise InputError(f"frame_id is '{msg.header.frame_id}', expected '{frame}'")
    p, q = xyz(msg.pose.position), xyzw(msg.pose.orientation)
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
    if msg.header.frame_id != frame:
        raise InputError(f"frame_id is '{msg.header.frame_id}', expected '{frame}'")
    v, w = xyz(msg.twist.linear), xyz(msg.twist.angular)
    if not (np.isfinite(v).all() and np.isfinite(w).all()):
        raise InputError(f'twist is not finite: {v.tolist()} {w.tolist()}')
    return v, w
