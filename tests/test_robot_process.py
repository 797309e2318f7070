"""ik_node + ur_mock as separate processes over Fast DDS, driven through the UR driver's topics."""
import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String

from assist_common.params.registry import load_scenario
from assist_common.ros_msgs import pose_stamped, to_seconds
from assist_bringup.testing import Listener, NodeProcess, isolated_domain
from assist_robot.kinematics import RobotModel
from assist_robot.urdf import JOINT_NAMES

TOPICS = {'/joint_states': JointState, '/forward_position_controller/commands': Float64MultiArray,
          '/robot_description': String, '/robot/clearance': Float64, '/diagnostics': DiagnosticArray}


def _q(msg):
    return np.array([msg.position[list(msg.name).index(n)] for n in JOINT_NAMES])


def _ik_state(lis):
    for _, arr in reversed(lis.messages['/diagnostics']):
        for st in arr.status:
            if st.name == 'ik_node':
                return {kv.key: kv.value for kv in st.values}, st.message
    return {}, ''


class _Streamer:
    """Publishes targets and the feeding hands at ~50 Hz from the test process."""

    def __init__(self, lis, target, hand):
        self.lis, self.target, self.hand = lis, np.array(target), np.array(hand)
        self.pubs = {t: lis.publisher(PoseStamped, t) for t in
                     ('/assist/ee_target', '/human/measured/right_hand/pose', '/human/measured/left_hand/pose')}
        self.run = True
        self.th = threading.Thread(target=self._loop, daemon=True)
        self.th.start()

    def _loop(self):
        while self.run:
            now = to_seconds(self.lis.node.get_clock().now().to_msg())
            self.pubs['/assist/ee_target'].publish(pose_stamped(now, self.target))
            self.pubs['/human/measured/right_hand/pose'].publish(pose_stamped(now, self.hand))
            self.pubs['/human/measured/left_hand/pose'].publish(pose_stamped(now, [-0.35, 0.0, 0.2]))
            time.sleep(0.02)

    def stop(self):
        self.run = False
        self.th.join(1.0)


def test_target_stream_drives_mock_ur_and_clearance_stop():
    params = load_scenario('feeding', 'no_obstacles').params
    robot = RobotModel.for_task('feeding', params)
    start = np.array(params.path.start)
    target = start + np.array([0.0, -0.08, 0.06])
    with isolated_domain() as did:
        with Listener(TOPICS, latched=('/robot_description',)) as lis, \
                NodeProcess('assist_robot', 'ur_mock', {'scenario': 'no_obstacles'}, domain_id=did) as mock, \
                NodeProcess('assist_robot', 'ik_node', {'scenario': 'no_obstacles'}, domain_id=did) as ik:
            assert lis.wait_for('/robot_description', 1, 45), ik.log_tail()
            assert lis.wait_for('/joint_states', 50, 45), mock.log_tail()
            urdf = lis.messages['/robot_description'][0][1].data
            assert '<link name="world"' in urdf and 'name="tcp"' in urdf
            # The mock starts at the task's start pose.
            q0 = _q(lis.messages['/joint_states'][-1][1])
            assert np.linalg.norm(robot.tcp_position(q0) - start) < 1e-3
            # With no target, ik_node holds and commands the current position.
            assert lis.wait_for('/forward_position_controller/commands', 5, 30), ik.log_tail()
            cmd = lis.messages['/forward_position_controller/commands'][-1][1]
            assert len(cmd.data) == 6
            np.testing.assert_allclose(cmd.data, q0, atol=1e-3)
            streamer = _Streamer(lis, target, [0.35, 0.0, 0.2])
            try:
                deadline = time.monotonic() + 40
                err = np.inf
                while time.monotonic() < deadline and err > 1e-3:
                    time.sleep(0.5)
                    err = np.linalg.norm(robot.tcp_position(_q(lis.messages['/joint_states'][-1][1])) - target)
                assert err < 1e-3, (err, _ik_state(lis), ik.log_tail())
                # Path driven by the commands, within joint limits and never jumping.
                cmds = np.array([m.data for _, m in lis.messages['/forward_position_controller/commands']])
                assert np.max(np.abs(np.diff(cmds, axis=0))) < 0.05
                assert lis.wait_for('/robot/clearance', 10, 10)
                assert lis.messages['/robot/clearance'][-1][1].data > params.robot.min_clearance_m
                # A hand sphere on the forearm: the clearance stop holds the arm.
                pts = robot.capsule_points(_q(lis.messages['/joint_states'][-1][1]))
                streamer.hand = 0.5 * (pts[3] + pts[4])
                streamer.target = target + np.array([0.0, -0.1, 0.05])
                deadline = time.monotonic() + 20
                state = {}
                while time.monotonic() < deadline:
                    time.sleep(0.5)
                    state, message = _ik_state(lis)
                    if state.get('state') == 'holding' and 'clearance' in message:
                        break
                assert state.get('state') == 'holding' and 'clearance' in message, (state, message)
                q_hold = _q(lis.messages['/joint_states'][-1][1])
                time.sleep(1.0)
                q_later = _q(lis.messages['/joint_states'][-1][1])
                assert np.max(np.abs(q_later - q_hold)) < 1e-3
            finally:
                streamer.stop()
            # A NaN target is rejected, the robot keeps holding (target then goes stale).
            pub = lis.publisher(PoseStamped, '/assist/ee_target')
            bad = lis.publisher(Float64MultiArray, '/forward_position_controller/commands')
            for _ in range(20):        # new publishers: repeat until discovery has matched them
                now = to_seconds(lis.node.get_clock().now().to_msg())
                pub.publish(pose_stamped(now, [float('nan'), 0.0, 0.0]))
                bad.publish(Float64MultiArray(data=[0.0] * 5))
                time.sleep(0.1)
            time.sleep(1.0)
            state, _ = _ik_state(lis)
            assert int(state.get('rejected_inputs', '0')) >= 1
            assert state.get('state') == 'holding'
            mock_diag = [st for _, a in lis.messages['/diagnostics'] for st in a.status if st.name == 'ur_mock']
            assert mock_diag and int({kv.key: kv.value for kv in mock_diag[-1].values}['rejected']) >= 1
            assert mock.alive() and ik.alive()
