import coal
import numpy as np

from assist_robot.clearance import Person, arm_clearance, segment_distances
from assist_robot.kinematics import RobotModel


def _coal_capsule_distance(a0, a1, b0, b1):
    """Distance between two segments via coal capsules of radius 0 (independent check)."""
    def capsule(p0, p1):
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        length = float(np.linalg.norm(p1 - p0))
        z = (p1 - p0) / length if length > 1e-12 else np.array([0.0, 0.0, 1.0])
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        rot = np.column_stack([x, np.cross(z, x), z])
        return coal.Capsule(1e-9, length), coal.Transform3s(rot, 0.5 * (p0 + p1))
    (g1, t1), (g2, t2) = capsule(a0, a1), capsule(b0, b1)
    res = coal.DistanceResult()
    coal.distance(g1, t1, g2, t2, coal.DistanceRequest(), res)
    return res.min_distance


def test_segment_distances_match_coal():
    rng = np.random.default_rng(3)
    p0, p1 = rng.uniform(-1, 1, (30, 3)), rng.uniform(-1, 1, (30, 3))
    q0, q1 = rng.uniform(-1, 1, (5, 3)), rng.uniform(-1, 1, (5, 3))
    q1[0] = q0[0]                                   # a sphere (zero-length segment)
    p1[1] = p0[1] + 1e-3 * (q1[1] - q0[1])          # nearly parallel case
    d = segment_distances(p0, p1, q0, q1)
    for i in range(30):
        for k in range(5):
            assert abs(d[i, k] - _coal_capsule_distance(p0[i], p1[i], q0[k], q1[k])) < 1e-6


def test_hand_on_the_forearm_gives_negative_clearance_and_tool_exclusion():
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    q = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
    pts = robot.capsule_points(q)
    mid_forearm = 0.5 * (pts[3] + pts[4])           # elbow -> wrist_1
    person = Person()
    person.set('head', [5.0, 5.0, 5.0], radius=0.1)
    far = arm_clearance(pts, robot.link_radius, 0.02, person)
    assert far.distance > 4.0
    person.set('right_hand', mid_forearm, radius=0.075)
    hit = arm_clearance(pts, robot.link_radius, 0.02, person)
    assert hit.part == 'right_hand' and hit.distance < -0.1
    # A part flagged tool=False at the tcp is not seen by the tool capsule.
    p2 = Person()
    p2.set('ring_arm', pts[-1], radius=0.02, tool=False)   # 0.1 m below tool0
    c = arm_clearance(pts, robot.link_radius, 0.02, p2)
    assert c.link != len(pts) - 2 and c.distance > 0.0
    p2.tool[:] = True
    assert arm_clearance(pts, robot.link_radius, 0.02, p2).distance < 0.0
