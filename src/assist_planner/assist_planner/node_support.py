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

from assist_common import qos
from assist_common.ros_msgs import header, to_seconds

from . import vec3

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


def tick_preamble(node) -> tuple[float, float, float] | None:
    """The common start of a planner tick. Measures the step (time since the last tick,
    capped at ``node.max_step``), then publishes and returns None while waiting for
    /assist/start, after the end, past the time limit (-> failed) or while an input is
    stale/bad (-> holding, zero twist). Otherwise returns ``(now, t, dt)`` for the step."""
    now = node.clock_.now()
    t = node.clock_.t(now)
    dt = 0.0 if node.last_tick is None else min(max(now - node.last_tick, 0.0), node.max_step)
    node.last_tick = now
    node.ticks += 1
    if t is None or t < 0.0:
        node._publish(now, vec3.ZERO, 'waiting', t, 'waiting for /assist/start')
        return None
    if node.state in ('done', 'failed'):
        node._publish(now, vec3.ZERO, node.state, t, node.reason)
        return None
    if t > node.p.time_limit_s:
        node._finish(now, t, 'failed', f'time limit {node.p.time_limit_s} s reached')
        return None
    reason = node.gate.hold_reason(now)
    if reason is not None:
        node.state, node.reason = 'holding', reason
        node._publish(now, vec3.ZERO, 'holding', t, reason)
        return None
    return now, t, dt


def run(node_factory) -> int:
    """main() body of a planner node: refuse bad parameters with exit code 2."""
    from assist_common.node_main import spin_node
    return spin_node(node_factory)
