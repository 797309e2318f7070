"""visualization_msgs markers of the person, so a scenario shows in Foxglove or RViz."""
from __future__ import annotations

from builtin_interfaces.msg import Duration
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from assist_common.ros_msgs import WORLD, header, point, pose
from human_sim.arm_curve import ArmCurve
from human_sim.snapshot import Snapshot

SKIN = ColorRGBA(r=0.96, g=0.80, b=0.69, a=0.8)
TARGET = ColorRGBA(r=0.9, g=0.1, b=0.1, a=1.0)
SHAPES = {'head': Marker.SPHERE, 'right_hand': Marker.SPHERE, 'left_hand': Marker.SPHERE,
          'torso': Marker.CYLINDER}


def person_markers(snap: Snapshot, stamp_s: float, torso_length: float = 0.5) -> MarkerArray:
    """One marker per body part, namespace = part name, lifetime 0.5 s."""
    out = MarkerArray()
    for i, (name, (p, q)) in enumerate(sorted(snap.poses.items())):
        m = Marker(header=header(stamp_s, WORLD), ns=name, id=i, action=Marker.ADD,
                   pose=pose(p, q), lifetime=Duration(sec=0, nanosec=500_000_000))
        r = snap.radii.get(name, 0.01)
        m.type = SHAPES.get(name, Marker.SPHERE)
        m.scale.x = m.scale.y = 2.0 * r
        m.scale.z = torso_length if name == 'torso' else 2.0 * r
        m.color = TARGET if name == 'mouth_target' else SKIN
        out.markers.append(m)
    for j, (name, pts) in enumerate(sorted(snap.paths.items())):
        m = Marker(header=header(stamp_s, WORLD), ns=name, id=100 + j, action=Marker.ADD,
                   type=Marker.LINE_STRIP, lifetime=Duration(sec=0, nanosec=500_000_000))
        m.pose.orientation.w = 1.0
        m.scale.x = 2.0 * snap.radii.get(name, 0.01)
        m.color = SKIN
        m.points = [point(v) for v in ArmCurve(*pts).sample(40)] if len(pts) == 4 else [point(v) for v in pts]
        out.markers.append(m)
    return out
