"""/assist/markers of the planners: the planned path as a line strip and the target X."""
from __future__ import annotations

from typing import Iterable

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from assist_common.ros_msgs import header


def path_markers(now: float, ns: str, pts: Iterable, target, rgba=(0.1, 0.3, 1.0, 1.0),
                 target_scale: float = 0.02) -> MarkerArray:
    """Line strip through ``pts`` [m] (id 0, only with ≥ 2 points) and a sphere at ``target``
    (id 1), both in ``world``, stamped ``now`` [s]."""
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
