"""Samples to ROS messages and ROS messages to rows (the harness's ROS edge).

:func:`to_msg` builds the message of a :class:`~.kinds.Sample` of a shape;
:data:`MSG_TYPES` gives each shape's type; :data:`OUTPUTS` says, per judge, which topics
of the node under test are recorded, with their type and a parser to ``(stamp, values)``.
"""
from __future__ import annotations

import math

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64, Float64MultiArray, Header

from assist_common import qos, topics
from assist_common.diagnostics import task_status_of
from assist_common.ros_msgs import to_seconds, to_time

from .kinds import Sample

MSG_TYPES = {'pose': PoseStamped, 'twist': TwistStamped, 'path': Path, 'odom': Odometry,
             'ur_joints': JointState, 'glass_joints': JointState, 'wrench': WrenchStamped,
             'ur_command': Float64MultiArray, 'scaling': Float64, 'program': Bool, 'start': Header}
QOS = {'stream': qos.STREAM, 'setpoint': qos.SETPOINT, 'command': qos.COMMAND,
       'joint_states': qos.JOINT_STATES, 'latched': qos.LATCHED, 'speed_scaling': qos.SPEED_SCALING}


def _header(s: Sample) -> Header:
    return Header(stamp=to_time(s.stamp), frame_id=s.frame or '')


def _xyz(obj, v) -> None:
    obj.x, obj.y, obj.z = (float(c) for c in v[:3])


def _quat(obj, q) -> None:
    obj.x, obj.y, obj.z, obj.w = (float(c) for c in q[:4])


def to_msg(shape: str, s: Sample):
    if shape == 'start':
        return Header(stamp=to_time(s.stamp), frame_id='world')
    if shape == 'ur_command':
        return Float64MultiArray(data=[float(x) for x in s.fields['data']])
    if shape == 'scaling':
        return Float64(data=float(s.fields['data']))
    if shape == 'program':
        return Bool(data=bool(s.fields['data']))
    f = s.fields
    if shape == 'pose':
        m = PoseStamped(header=_header(s))
        _xyz(m.pose.position, f['position'])
        _quat(m.pose.orientation, f['orientation'])
        return m
    if shape == 'twist':
        m = TwistStamped(header=_header(s))
        _xyz(m.twist.linear, f['linear'])
        _xyz(m.twist.angular, f['angular'])
        return m
    if shape == 'path':
        m = Path(header=_header(s))
        for p in np.atleast_2d(f['points']):
            ps = PoseStamped(header=_header(s))
            _xyz(ps.pose.position, p)
            ps.pose.orientation.w = 1.0
            m.poses.append(ps)
        return m
    if shape == 'odom':
        m = Odometry(header=_header(s), child_frame_id='right_hand')
        _xyz(m.pose.pose.position, f['position'])
        _quat(m.pose.pose.orientation, f['orientation'])
        _xyz(m.twist.twist.linear, f['linear'])
        return m
    if shape in ('ur_joints', 'glass_joints'):
        m = JointState(header=_header(s))
        m.name = list(f['names'])
        m.position = [float(x) for x in f['position']]
        m.velocity = [float(x) for x in f.get('velocity', [])]
        m.effort = [float(x) for x in f.get('effort', [])]
        return m
    if shape == 'wrench':
        m = WrenchStamped(header=_header(s))
        _xyz(m.wrench.force, f['force'])
        return m
    raise ValueError(shape)


def _stamp(msg) -> float:
    return to_seconds(msg.header.stamp)


def _pose_row(m: PoseStamped):
    p = m.pose.position
    return _stamp(m), (p.x, p.y, p.z)


def _twist_row(m: TwistStamped):
    v = m.twist.linear
    return _stamp(m), (v.x, v.y, v.z)


def _command_row(m: Float64MultiArray):
    return None, tuple(m.data)


def _joint_row(names):
    def row(m: JointState):
        n = list(m.name)
        try:
            q = [m.position[n.index(j)] for j in names]
        except (ValueError, IndexError):
            q = [math.nan] * len(names)
        return _stamp(m), tuple(q)
    return row


def _joint_ok_row(names):
    def row(m: JointState):
        ok = list(m.name) == list(names) and len(m.position) == len(names)
        return _stamp(m), (1.0 if ok else 0.0,)
    return row


def _odom_row(m: Odometry):
    p, v = m.pose.pose.position, m.twist.twist.linear
    return _stamp(m), (p.x, p.y, p.z, v.x, v.y, v.z)


def _force_row(m: WrenchStamped):
    return _stamp(m), (m.wrench.force.x,)


GLASS_NAMES = ('glass_x', 'slosh_theta')


def _plant_row(m: JointState):
    n = list(m.name)
    try:
        ix, it = n.index('glass_x'), n.index('slosh_theta')
        eff = m.effort[ix] if len(m.effort) > ix else math.nan
        row = (m.position[ix], m.velocity[ix], m.position[it], m.velocity[it], eff)
    except (ValueError, IndexError):
        row = (math.nan,) * 5
    return _stamp(m), row


def _ur_names():
    from assist_common.ur_joints import JOINT_NAMES
    return tuple(JOINT_NAMES)


def outputs(judge: str) -> list[tuple[str, str, type, object, int]]:
    """(series name, topic, type, parser -> (stamp | None, values), width) per output."""
    ur = _ur_names()
    target = [('target', topics.EE_TARGET, PoseStamped, _pose_row, 3),
              ('twist', topics.EE_TWIST, TwistStamped, _twist_row, 3)]
    if judge == 'target':
        return target
    if judge == 'ik':
        return [('command', topics.JOINT_COMMANDS, Float64MultiArray, _command_row, 6)]
    if judge == 'mock':
        return [('joints', topics.JOINT_STATES, JointState, _joint_row(ur), 6),
                ('joints_ok', topics.JOINT_STATES, JointState, _joint_ok_row(ur), 1)]
    if judge == 'estimate':
        return [('estimate', topics.HAND_ESTIMATE, Odometry, _odom_row, 6)]
    if judge == 'glass':
        return [('force', topics.GLASS_FORCE, WrenchStamped, _force_row, 1)] + target
    if judge == 'plant':
        return [('plant', topics.GLASS_JOINT_STATES, JointState, _plant_row, 5),
                ('plant_ok', topics.GLASS_JOINT_STATES, JointState, _joint_ok_row(GLASS_NAMES), 1)]
    if judge == 'person':
        return [(f'measured:{p}', topics.measured(p), PoseStamped, _pose_row, 3)
                for p in ('head', 'right_hand', 'left_hand')]
    raise ValueError(judge)


def diag_rows(arr: DiagnosticArray, node: str, t: float) -> list[tuple]:
    """(t, state | None, reason, rejected_inputs | None) of the node's own status."""
    out = []
    for st in arr.status:
        if st.name != node:
            continue
        ts = task_status_of(st)
        if ts is None:
            out.append((t, None, st.message, None))
        else:
            out.append((t, ts.state.value, ts.reason, ts.rejected_inputs))
    return out
