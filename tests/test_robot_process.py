"""ik_node + ur_mock as separate processes over Fast DDS, driven through the UR driver's topics."""
import subprocess
import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String

from assist_common.diagnostics import task_status_of
from assist_common.params.registry import load_scenario
from assist_common.qos import DIAGNOSTICS
from assist_common.ros_msgs import pose_stamped, to_seconds
from assist_common.ur_joints import JOINT_NAMES
from assist_bringup.testing import Listener, NodeProcess, isolated_domain
from assist_robot.clearance import Person, arm_clearance
from assist_robot.kinematics import RobotModel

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


def _until(condition, timeout):
    """Poll ``condition()`` until it holds or ``timeout`` [s] passes; its last value."""
    end = time.monotonic() + timeout
    while True:
        ok = condition()
        if ok or time.monotonic() > end:
            return ok
        time.sleep(0.1)


def _settled(lis, window_s=0.5, tol=1e-4, timeout=15.0):
    """The joints once they moved less than ``tol`` [rad] over ``window_s`` (None on timeout)."""
    end = time.monotonic() + timeout
    q = _q(lis.snapshot('/joint_states')[-1][1])
    while time.monotonic() < end:
        time.sleep(window_s)
        q_next = _q(lis.snapshot('/joint_states')[-1][1])
        if np.max(np.abs(q_next - q)) < tol:
            return q_next
        q = q_next
    return None


def _statuses(lis, name):
    return [st for _, a in lis.snapshot('/diagnostics') for st in a.status if st.name == name]


class _Streamer:
    """Publishes targets and the feeding person (head, torso, hands) at ~50 Hz from the test process."""

    def __init__(self, lis, target, hand, person=True):
        self.lis, self.target, self.hand = lis, np.array(target), np.array(hand)
        self.person = person
        topics = ['/assist/ee_target']
        if person:
            topics += [f'/human/measured/{p}/pose' for p in ('head', 'torso', 'right_hand', 'left_hand')]
        self.pubs = {t: lis.publisher(PoseStamped, t) for t in topics}
        self.run = True
        self.th = threading.Thread(target=self._loop, daemon=True)
        self.th.start()

    def _loop(self):
        while self.run:
            now = to_seconds(self.lis.node.get_clock().now().to_msg())
            self.pubs['/assist/ee_target'].publish(pose_stamped(now, self.target))
            if self.person:
                self.pubs['/human/measured/head/pose'].publish(pose_stamped(now, [0.0, 0.0, 0.6]))
                self.pubs['/human/measured/torso/pose'].publish(pose_stamped(now, [0.0, 0.0, 0.25]))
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
                # A hand sphere on the forearm: the arm backs away from it (speed and separation
                # monitoring), then holds beside it, clear of it.
                pts = robot.capsule_points(_q(lis.messages['/joint_states'][-1][1]))
                hand = 0.5 * (pts[3] + pts[4])
                streamer.hand = hand
                streamer.target = target + np.array([0.0, -0.1, 0.05])
                deadline = time.monotonic() + 20
                state, backed = {}, False
                while time.monotonic() < deadline:
                    time.sleep(0.1)
                    state, message = _ik_state(lis)
                    if message == 'backing away from right_hand':
                        backed = True
                    elif backed and state.get('state') == 'holding':
                        break
                assert backed and state.get('state') == 'holding', (state, message)
                person = Person()
                person.set('right_hand', hand, hand, params.human.right_hand.radius)
                q_hold = _settled(lis)         # the mock arm arrives where the last step sent it
                assert q_hold is not None, (_ik_state(lis), ik.log_tail())
                assert arm_clearance(robot.capsule_points(q_hold), robot.link_radius, params.robot.tool_radius_m,
                                     person).distance > 0.0
                time.sleep(1.0)
                q_later = _q(lis.messages['/joint_states'][-1][1])
                assert np.max(np.abs(q_later - q_hold)) < 1e-3
            finally:
                streamer.stop()
            # A NaN target is rejected, the robot keeps holding (target then goes stale).
            pub = lis.publisher(PoseStamped, '/assist/ee_target')
            bad = lis.publisher(Float64MultiArray, '/forward_position_controller/commands')

            def refused():
                # new publishers: repeat until discovery has matched them and both nodes say so
                now = to_seconds(lis.node.get_clock().now().to_msg())
                pub.publish(pose_stamped(now, [float('nan'), 0.0, 0.0]))
                bad.publish(Float64MultiArray(data=[0.0] * 5))
                state, _ = _ik_state(lis)
                mock_diag = _statuses(lis, 'ur_mock')
                return (int(state.get('rejected_inputs', '0')) >= 1 and state.get('state') == 'holding'
                        and bool(mock_diag)
                        and int({kv.key: kv.value for kv in mock_diag[-1].values}['rejected']) >= 1)
            assert _until(refused, 30), (_ik_state(lis), _statuses(lis, 'ur_mock')[-1:])
            # Bytes that are no message of the type (a foreign publisher's garbage): refused the
            # same way, said in the status, and neither loop stops.
            garbage = b'\x00\x01\x00\x00\xff\xff\xff\xff'

            def garbage_refused():
                pub.publish(garbage)
                bad.publish(garbage)
                state, _ = _ik_state(lis)
                mock_diag = _statuses(lis, 'ur_mock')
                mock_values = {kv.key: kv.value for kv in mock_diag[-1].values} if mock_diag else {}
                return ('not a valid PoseStamped' in state.get('last_rejected', '')
                        and 'not a valid Float64MultiArray' in mock_values.get('last_rejected', ''))
            assert _until(garbage_refused, 30), (_ik_state(lis), _statuses(lis, 'ur_mock')[-1:])
            assert mock.alive() and ik.alive()


def _thread_policies(pid):
    """{thread id: (policy, priority)} of a running process."""
    import os
    out = {}
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            out[int(tid)] = (os.sched_getscheduler(int(tid)), os.sched_getparam(int(tid)).sched_priority)
        except OSError:
            pass
    return out


def test_ur_mock_is_heard_by_plain_reliable_readers_and_ik_runs_without_person_monitoring():
    """ur_mock publishes /joint_states as the UR joint_state_broadcaster (reliable) and
    /diagnostics reliably: a plain ``create_subscription(JointState, '/joint_states', cb, 10)``
    and a reliable /diagnostics reader hear it. ik_node with person_monitoring off tracks a
    target with no person stream at all, and says so at WARN in /diagnostics. ur_mock runs
    as the graph runs it (real-time priority 50): its loop thread on SCHED_FIFO 50, the
    executor (main) thread on SCHED_FIFO 1, every other thread normal - or, where the machine
    refuses real-time scheduling, every thread normal and the loop status says 0."""
    params = load_scenario('feeding', 'no_obstacles').params
    robot = RobotModel.for_task('feeding', params)
    target = np.array(params.path.start) + np.array([0.0, -0.05, 0.04])
    reliable_joints, reliable_diag = [], []
    with isolated_domain() as did:
        with Listener(TOPICS) as lis, \
                NodeProcess('assist_robot', 'ur_mock', {'scenario': 'no_obstacles'}, domain_id=did,
                            rt_priority=50) as mock, \
                NodeProcess('assist_robot', 'ik_node', {'scenario': 'no_obstacles', 'person_monitoring': 'off'},
                            domain_id=did) as ik:
            lis.subscribe(JointState, '/joint_states', reliable_joints.append, 10)   # reliable, depth 10
            lis.subscribe(DiagnosticArray, '/diagnostics', reliable_diag.append, DIAGNOSTICS)
            deadline = time.monotonic() + 45
            while time.monotonic() < deadline and not (
                    len(reliable_joints) >= 50 and any(st.name == 'ur_mock' for a in reliable_diag for st in a.status)):
                time.sleep(0.2)
            assert len(reliable_joints) >= 50, mock.log_tail()
            assert any(st.name == 'ur_mock' for a in reliable_diag for st in a.status), mock.log_tail()
            assert tuple(reliable_joints[-1].name) == JOINT_NAMES
            streamer = _Streamer(lis, target, None, person=False)
            try:
                deadline = time.monotonic() + 40
                err = np.inf
                while time.monotonic() < deadline and err > 1e-3:
                    time.sleep(0.5)
                    err = np.linalg.norm(robot.tcp_position(_q(lis.messages['/joint_states'][-1][1])) - target)
                assert err < 1e-3, (err, _ik_state(lis), ik.log_tail())
            finally:
                streamer.stop()
            mock_status = task_status_of(_statuses(lis, 'ur_mock')[-1])
            assert mock_status.rejected_inputs == 0 and mock_status.values['accepted'] > 0, mock_status
            ik_status = task_status_of(_statuses(lis, 'ik_node')[-1])
            assert ik_status.values['person_monitoring'] == 'off'
            warn = _statuses(lis, 'ik_node/person_monitoring')
            assert warn and warn[-1].level == DiagnosticStatus.WARN and 'OFF' in warn[-1].message
            loop = {kv.key: kv.value for kv in _statuses(lis, 'ur_mock/loop')[-1].values}
            assert float(loop['nominal_hz']) == 500.0 and int(loop['ticks']) > 0
            import os
            policies = _thread_policies(mock.proc.pid)
            fifo = sorted(prio for tid, (pol, prio) in policies.items() if pol == os.SCHED_FIFO)
            if int(loop['realtime_priority']):
                assert int(loop['realtime_priority']) == 50 and int(loop['executor_realtime_priority']) == 1
                assert fifo == [1, 50] and policies[mock.proc.pid] == (os.SCHED_FIFO, 1), policies
            else:
                assert fifo == [] and int(loop['executor_realtime_priority']) == 0, policies
            assert 'age_target_p50_ms' in {kv.key for kv in _statuses(lis, 'ik_node/loop')[-1].values}
            assert not lis.messages['/robot/clearance']          # no clearance without a person
            assert 'person monitoring OFF' in ik.log_tail(200)
            assert mock.alive() and ik.alive()


def test_ik_node_refuses_an_unknown_person_monitoring_value():
    with isolated_domain() as did:
        node = NodeProcess('assist_robot', 'ik_node', {'scenario': 'no_obstacles', 'person_monitoring': 'maybe'},
                           domain_id=did)
        try:
            code = node.proc.wait(60)
        except subprocess.TimeoutExpired:
            code = None
        log = node.log_tail()
        node.stop()
        assert code == 2, log
        assert 'person_monitoring' in log and 'maybe' in log
