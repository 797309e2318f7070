"""ROS shell shared by the two planner nodes: task clock, status on /diagnostics, markers.

Task status convention (docs/architecture.md): a DiagnosticStatus named after the node
with values ``state`` (waiting, running, holding, done, failed), ``t`` (task time, s)
and, at the end, the metrics; the reason for holding in ``message``.
"""
from __future__ import annotations

import json
from typing import Any, Iterable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from assist_bringup import qos
from assist_bringup.ros_msgs import header, to_seconds

LEVEL = {'waiting': DiagnosticStatus.OK, 'running': DiagnosticStatus.OK, 'done': DiagnosticStatus.OK,
         'holding': DiagnosticStatus.WARN, 'failed': DiagnosticStatus.ERROR}


def float_range(lo: float, hi: float, description: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=description,
                               floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)])


class TaskClock:
    """Task time t = now − stamp of /assist/start (LATCHED); None until it arrives."""

    def __init__(self, node):
        self.node = node
        self.t0: float | None = None
        node.create_subscription(Header, '/assist/start', self._start, qos.LATCHED)

    def _start(self, msg: Header) -> None:
        if self.t0 is None:
            self.t0 = to_seconds(msg.stamp)
            self.node.get_logger().info(f'task start at stamp {self.t0:.3f}')

    def now(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9

    def t(self, now: float | None = None) -> float | None:
        if self.t0 is None:
            return None
        return (self.now() if now is None else now) - self.t0


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, bool) or v is None:
        return json.dumps(v)
    return str(v)


class StatusPublisher:
    def __init__(self, node, hardware_id: str):
        self.node, self.hw = node, hardware_id
        self.pub = node.create_publisher(DiagnosticArray, '/diagnostics', qos.COMMAND)

    def publish(self, now: float, state: str, t: float | None, message: str = '',
                extra: dict[str, Any] | None = None) -> None:
        values = [KeyValue(key='state', value=state), KeyValue(key='t', value=_fmt(float(t) if t is not None else 0.0))]
        for k, v in (extra or {}).items():
            values.append(KeyValue(key=k, value=_fmt(v)))
        st = DiagnosticStatus(level=LEVEL[state], name=self.node.get_name(), message=message or state,
                              hardware_id=self.hw, values=values)
        self.pub.publish(DiagnosticArray(header=header(now), status=[st]))


def path_markers(now: float, ns: str, pts: Iterable, target, rgba=(0.1, 0.3, 1.0, 1.0),
                 target_scale: float = 0.02) -> MarkerArray:
    line = Marker(header=header(now), ns=ns, id=0, type=Marker.LINE_STRIP, action=Marker.ADD)
    line.scale.x = 0.004
    line.color = ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
    line.pose.orientation.w = 1.0
    line.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in pts]
    tgt = Marker(header=header(now), ns=ns, id=1, type=Marker.SPHERE, action=Marker.ADD)
    tgt.scale.x = tgt.scale.y = tgt.scale.z = target_scale
    tgt.color = ColorRGBA(r=1.0, g=0.2, b=0.1, a=1.0)
    tgt.pose.position = Point(x=float(target[0]), y=float(target[1]), z=float(target[2]))
    tgt.pose.orientation.w = 1.0
    return MarkerArray(markers=[line, tgt] if len(line.points) >= 2 else [tgt])


def run(node_factory) -> int:
    """main() body of a planner node: refuse bad parameters with exit code 2."""
    from assist_bringup.node_main import spin_node
    return spin_node(node_factory)
