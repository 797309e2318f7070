"""/robot/markers: the arm drawn from forward kinematics (no tf needed)."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from assist_common.ros_msgs import header


def arm_markers(points: np.ndarray, link_radius: float, tool_radius: float, stamp_s: float,
                holding: bool = False) -> MarkerArray:
    """Links as a thick line strip, joints as spheres, the tool in its own colour."""
    h = header(stamp_s)
    color = ColorRGBA(r=0.9, g=0.5, b=0.1, a=0.8) if holding else ColorRGBA(r=0.2, g=0.4, b=0.9, a=0.8)
    links = Marker(header=h, ns='robot', id=0, type=Marker.LINE_STRIP, action=Marker.ADD)
    links.scale.x = 2 * link_radius
    links.color = color
    links.pose.orientation.w = 1.0
    links.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points[:-1]]
    joints = Marker(header=h, ns='robot', id=1, type=Marker.SPHERE_LIST, action=Marker.ADD)
    joints.scale.x = joints.scale.y = joints.scale.z = 2 * link_radius
    joints.color = color
    joints.pose.orientation.w = 1.0
    joints.points = list(links.points)
    tool = Marker(header=h, ns='robot', id=2, type=Marker.LINE_STRIP, action=Marker.ADD)
    tool.scale.x = max(2 * tool_radius, 0.005)
    tool.color = ColorRGBA(r=0.3, g=0.8, b=0.3, a=0.9)
    tool.pose.orientation.w = 1.0
    tool.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points[-2:]]
    return MarkerArray(markers=[links, joints, tool])
