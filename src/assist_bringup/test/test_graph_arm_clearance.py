"""The whole-arm clearance `assist run` reports from the truth topics (no ROS graph: the
messages a listener would have recorded)."""
import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from assist_bringup.graph.metrics import arm_clearance_truth
from assist_common.params.registry import load_scenario
from assist_common.ros_msgs import to_time
from assist_common.ur_joints import JOINT_NAMES
from assist_robot.kinematics import RobotModel
from assist_robot.placement import initial_configuration

T0 = 1000.0


class _Recorded:
    def __init__(self):
        self.messages = {}

    def add(self, topic, msg):
        self.messages.setdefault(topic, []).append((0.0, msg))

    def snapshot(self, topic):
        return list(self.messages.get(topic, []))


def _pose(t, p):
    m = PoseStamped()
    m.header.stamp, m.header.frame_id = to_time(T0 + t), 'world'
    m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in p)
    m.pose.orientation.w = 1.0
    return m


def _scene(joint_every=1):
    """The feeding arm resting at its start; the right hand passes straight through its
    forearm at 0.2 m/s (t = 0 .. 2 s), the other parts where the task puts them."""
    scen = load_scenario('feeding', 'no_obstacles')
    robot = RobotModel.for_task('feeding', scen.params)
    q, _ = initial_configuration('feeding', scen.params, robot)
    pts = robot.capsule_points(q)
    on_forearm = 0.5 * (pts[3] + pts[4])
    rec = _Recorded()
    start = Header()
    start.stamp = to_time(T0)
    rec.add('/assist/start', start)
    for k in range(0, 1000, joint_every):
        js = JointState(name=list(JOINT_NAMES), position=[float(v) for v in q])
        js.header.stamp = to_time(T0 + k * 0.002)
        rec.add('/joint_states', js)
    h = scen.params.human
    for k in range(200):
        t = k * 0.01
        rec.add('/human/truth/right_hand/pose', _pose(t, on_forearm + [0.0, 0.0, 0.2 - 0.2 * t]))
        rec.add('/human/truth/left_hand/pose', _pose(t, h.left_hand.center))
        rec.add('/human/truth/head/pose', _pose(t, h.head.center))
        rec.add('/human/truth/torso/pose', _pose(t, np.array(h.torso.base_center) + [0, 0, h.torso.length / 2]))
    return scen, rec, robot


def test_a_hand_through_the_resting_arm_is_a_whole_arm_contact():
    scen, rec, robot = _scene()
    c = arm_clearance_truth(scen, rec, T0)
    # at its deepest the hand's centre is on the forearm's axis: -(link + hand radius)
    assert c < 0 and abs(c + robot.link_radius + scen.params.human.right_hand.radius) < 0.01


def test_sparse_joint_states_still_see_the_contact():
    """Grid points without a joint state within 5 ms are left out, the others still count."""
    scen, rec, _ = _scene()
    full = arm_clearance_truth(scen, rec, T0)
    _, sparse, _ = _scene(joint_every=50)           # one joint state per 0.1 s
    assert abs(arm_clearance_truth(scen, sparse, T0) - full) < 0.03
