"""Fields read straight from a message's serialized form, and two messages written to it, for
the control loops' inputs and outputs.

Why: a message taken as a Python object costs its conversion from the middleware's buffer -
header, strings and arrays each built as Python objects - and in ik_node's 500 Hz loop, with
the caches cold after each sleep, that conversion was most of the input cost (a JointState
about 80 us to take and 65 us in its callback per tick, the arm's target pose 60 us).
Read from the serialized bytes, a sample is a stamp, a frame and a float64 array, with no
message object in between. The same holds on the way out: a 500 Hz command
(Float64MultiArray) or joint state written as bytes and handed to ``Publisher.publish``, which
publishes bytes as they are, costs a third less than the message object (about 50 against
78 us per publish here, paced as the loop is). Nothing here imports ROS.

The form is the one rmw hands over for a subscription with ``raw=True`` (and that
``rclpy.serialization.serialize_message`` writes): XCDR version 1, as ROS 2's Fast DDS and
Cyclone DDS use it (OMG DDS-XTypes 1.3, 7.4.3):

    bytes 0-3   encapsulation: 0x00 0x01 = plain CDR, little-endian (the others: see below)
    then        the fields in declaration order, each aligned to its own size (4 for uint32
                and int32, 8 for float64), counted from byte 4;
                string   = uint32 length including the NUL, the bytes, the NUL;
                sequence = uint32 count, the elements (padded to their alignment
                only when there is at least one).
    std_msgs/Header = int32 sec, uint32 nanosec, string frame_id.

The padding bytes between fields are not specified (rmw leaves whatever was in memory), so
nothing compares them. Every reader returns None for a form it does not read - another
encapsulation (big-endian, XCDR2), a buffer too short for the counts it holds, a count that
does not match what the message type allows - and the caller then decodes with
``rclpy.serialization``: these readers are a fast path, never the only one. Each is tested
against that reference on the same bytes (``test/test_cdr_view.py``).
"""
from __future__ import annotations

import struct
from typing import NamedTuple

import numpy as np

_LE_CDR = b'\x00\x01'
_ORIGIN = 4                  # alignment is counted from the end of the encapsulation header
_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
#: longest frame_id or joint name read here, bytes (a guard against a corrupt length)
MAX_STRING = 256


class Stamped(NamedTuple):
    """A stamped message's header and its fixed-size float64 body."""
    stamp_s: float          # header.stamp as seconds (sec + nanosec * 1e-9)
    frame_id: str
    values: np.ndarray      # (n,) float64, a copy


class JointPositions(NamedTuple):
    """A sensor_msgs/JointState's header, names, positions and velocities (effort unread)."""
    stamp_s: float
    frame_id: str
    names: tuple[str, ...]
    positions: np.ndarray   # float64 copies, each as long as the message has it (not checked
    velocities: np.ndarray  # against the names here)


def _align(offset: int, size: int) -> int:
    return offset + (-(offset - _ORIGIN) % size)


def _string(buf: bytes, offset: int) -> tuple[str, int] | None:
    """(the string at ``offset`` (aligned to 4 first), the offset after it)."""
    offset = _align(offset, 4)
    if offset + 4 > len(buf):
        return None
    (n,) = _U32.unpack_from(buf, offset)
    start, end = offset + 4, offset + 4 + n
    if n == 0 or n > MAX_STRING or end > len(buf) or buf[end - 1] != 0:
        return None
    try:
        return buf[start:end - 1].decode(), end
    except UnicodeDecodeError:
        return None


def _header(buf: bytes) -> tuple[float, str, int] | None:
    if len(buf) < 16 or buf[:2] != _LE_CDR:
        return None
    sec, nanosec = _STAMP.unpack_from(buf, 4)
    frame = _string(buf, 12)
    if frame is None:
        return None
    return sec + nanosec * 1e-9, frame[0], frame[1]


def stamped_doubles(buf: bytes, n: int) -> Stamped | None:
    """A message that is a Header and then ``n`` float64 (geometry_msgs/PoseStamped: n = 7,
    position x y z then orientation x y z w; geometry_msgs/TwistStamped: n = 6, linear then
    angular), or None (module doc)."""
    head = _header(buf)
    if head is None:
        return None
    stamp, frame, offset = head
    offset = _align(offset, 8)
    if offset + 8 * n > len(buf):
        return None
    return Stamped(stamp, frame, np.frombuffer(buf, '<f8', n, offset).astype(float))


def joint_positions(buf: bytes, max_joints: int = 64) -> JointPositions | None:
    """A sensor_msgs/JointState (header, string[] name, float64[] position, velocity, effort):
    its stamp, frame, names, positions and velocities, or None (module doc)."""
    head = _header(buf)
    if head is None:
        return None
    stamp, frame, offset = head
    offset = _align(offset, 4)
    if offset + 4 > len(buf):
        return None
    (count,) = _U32.unpack_from(buf, offset)
    offset += 4
    if count > max_joints:
        return None
    names = []
    for _ in range(count):
        s = _string(buf, offset)
        if s is None:
            return None
        names.append(s[0])
        offset = s[1]
    arrays = []
    for _ in range(2):                 # position, velocity
        offset = _align(offset, 4)
        if offset + 4 > len(buf):
            return None
        (k,) = _U32.unpack_from(buf, offset)
        offset = _align(offset + 4, 8) if k else offset + 4     # an empty sequence: no padding
        if k > max_joints or offset + 8 * k > len(buf):
            return None
        arrays.append(np.frombuffer(buf, '<f8', k, offset).astype(float))
        offset += 8 * k
    return JointPositions(stamp, frame, tuple(names), arrays[0], arrays[1])


def float64_array(buf: bytes, max_len: int = 1024) -> np.ndarray | None:
    """A std_msgs/Float64MultiArray with an empty layout (no dimensions, data_offset 0: what
    ros2_controllers' forward_position_controller is sent) as its data, or None (also for any
    other layout, which the caller decodes in full)."""
    if len(buf) < 16 or buf[:2] != _LE_CDR:
        return None
    dims, data_offset, k = struct.unpack_from('<III', buf, 4)
    if dims != 0 or data_offset != 0 or k > max_len:
        return None
    offset = _align(16, 8) if k else 16
    if offset + 8 * k > len(buf):
        return None
    return np.frombuffer(buf, '<f8', k, offset).astype(float)


# -- writing ---------------------------------------------------------------------------------
def _doubles(values, n: int | None = None) -> np.ndarray:
    v = np.ascontiguousarray(values, dtype='<f8').ravel()
    if n is not None and v.size != n:
        raise ValueError(f'{v.size} values, expected {n}')
    return v


def _string_bytes(text: str, offset: int) -> tuple[bytes, int]:
    """A CDR string at ``offset`` (padding to 4 first) and the offset after it."""
    pad = -(offset - _ORIGIN) % 4
    raw = text.encode() + b'\x00'
    return bytes(pad) + _U32.pack(len(raw)) + raw, offset + pad + 4 + len(raw)


def stamped_doubles_bytes(sec: int, nanosec: int, frame_id: str, values) -> bytes:
    """A message that is a Header and then float64 ``values`` (PoseStamped: 7, TwistStamped:
    6; the order of :func:`stamped_doubles`), serialized."""
    frame, offset = _string_bytes(frame_id, 12)
    pad = -(offset - _ORIGIN) % 8
    return b''.join((_LE_CDR, b'\x00\x00', _STAMP.pack(sec, nanosec), frame, bytes(pad),
                     _doubles(values).tobytes()))


def float64_array_bytes(values) -> bytes:
    """A std_msgs/Float64MultiArray with an empty layout and ``values`` as its data, serialized
    (what :func:`float64_array` reads)."""
    v = _doubles(values)
    pad = bytes(4) if v.size else b''        # the doubles start 8-aligned (byte 20)
    return _LE_CDR + b'\x00\x00' + struct.pack('<III', 0, 0, v.size) + pad + v.tobytes()


class JointStateWriter:
    """sensor_msgs/JointState messages of fixed joint names and frame, serialized: the part
    after the stamp up to the positions is laid out once, each message adds its stamp and
    its arrays (position, velocity, effort: each as many as the names, or effort empty)."""

    def __init__(self, names, frame_id: str = ''):
        self.names = tuple(names)
        frame, offset = _string_bytes(frame_id, 12)
        parts = [frame, bytes(-(offset - _ORIGIN) % 4) + _U32.pack(len(self.names))]
        offset += -(offset - _ORIGIN) % 4 + 4
        for name in self.names:
            b, offset = _string_bytes(name, offset)
            parts.append(b)
        self._prefix = b''.join(parts)
        self._offset = offset                      # where the position count goes

    def _array(self, v: np.ndarray, offset: int) -> tuple[bytes, int]:
        pad4 = -(offset - _ORIGIN) % 4
        offset += pad4 + 4
        pad8 = -(offset - _ORIGIN) % 8 if v.size else 0
        return bytes(pad4) + _U32.pack(v.size) + bytes(pad8) + v.tobytes(), offset + pad8 + 8 * v.size

    def __call__(self, sec: int, nanosec: int, position, velocity, effort=()) -> bytes:
        n = len(self.names)
        out = [_LE_CDR + b'\x00\x00', _STAMP.pack(sec, nanosec), self._prefix]
        offset = self._offset
        for values in (_doubles(position, n), _doubles(velocity, n),
                       _doubles(effort, n if len(effort) else 0)):
            b, offset = self._array(values, offset)
            out.append(b)
        return b''.join(out)
