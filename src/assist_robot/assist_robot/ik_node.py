"""ik_node: end-effector targets -> UR joint position commands (Pinocchio differential IK).

  sub /assist/ee_target   geometry_msgs/PoseStamped (world): the pose ``tcp`` should reach
  sub /assist/ee_twist    geometry_msgs/TwistStamped (world): feed-forward (optional)
  sub /joint_states       sensor_msgs/JointState (UR joint names)
  sub /human/measured/... the person parts of the task (whole-arm clearance)
  pub /forward_position_controller/commands  std_msgs/Float64MultiArray, 6, UR order, control rate
  pub /robot_description  std_msgs/String (URDF), latched, once
  pub /robot/clearance    std_msgs/Float64: whole-arm clearance to the person, m
  pub /robot/markers      visualization_msgs/MarkerArray, 10 Hz
  pub /diagnostics        DiagnosticStatus 'ik_node': state, reason, clearance, errors, 5 Hz

Holds (keeps commanding the last command, never jumps) with no fresh target,
an unreachable or bad target (NaN, non-unit quaternion, wrong frame, stale or
out-of-order stamp, out of the workspace), stale person data, or a clearance
below robot.min_clearance_m. The loop is :class:`assist_robot.tracking.IKTracker`.
"""
from __future__ import annotations

import math
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from visualization_msgs.msg import MarkerArray

from assist_common.node_main import spin_node
from assist_common import qos
from assist_common.ros_msgs import InputError, StampGuard, check_pose, check_twist, to_seconds
from assist_common.ros_params import declare_task_and_scenario
from assist_robot import task_geometry
from assist_robot.diff_ik import IKSettings
from assist_robot.kinematics import RobotModel
from assist_robot.robot_markers import arm_markers
from assist_robot.tracking import IKTracker, TargetError, TrackerConfig
from assist_robot.urdf import JOINT_NAMES


class IKNode(Node):
    def __init__(self) -> None:
        super().__init__('ik_node')
        self.scenario = declare_task_and_scenario(self)
        p, task = self.scenario.params, self.scenario.task
        rng = lambda lo, hi: ParameterDescriptor(  # noqa: E731
            floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi, step=0.0)])
        target_timeout = self.declare_parameter('target_timeout_s', 0.5, rng(0.01, 10.0)).value
        person_timeout = self.declare_parameter('person_timeout_s', 2.0, rng(0.01, 60.0)).value
        gain = self.declare_parameter('gain', 20.0, rng(0.1, 200.0)).value
        self.robot = RobotModel.for_task(task, p)
        r = p.robot
        self.tracker = IKTracker(
            self.robot, IKSettings(gain=gain, position_only=r.ik_mode == 'position'),
            TrackerConfig(target_timeout_s=target_timeout, person_timeout_s=person_timeout,
                          min_clearance_m=r.min_clearance_m, tool_radius_m=r.tool_radius_m),
            task_geometry.person_at_start(task, p),
            tuple(name for name, _ in task_geometry.PERSON_STREAMS[task]))
        self.person_radius = {n: float(self.tracker.person.radius[i])
                              for i, n in enumerate(self.tracker.person.names)}
        self.arm_radius = getattr(getattr(p, 'arm', None), 'radius', 0.05)
        self.target_guard = StampGuard(target_timeout)
        self.twist_guard = StampGuard(target_timeout)
        self.q_meas: np.ndarray | None = None
        self.missing_names = ''
        self.bad_inputs = 0
        self.last_input_error = ''
        self.result = None
        self.min_clearance = math.inf
        self.holds = 0

        self.cmd_pub = self.create_publisher(Float64MultiArray, '/forward_position_controller/commands',
                                             qos.COMMAND)
        desc = self.create_publisher(String, '/robot_description', qos.LATCHED)
        desc.publish(String(data=self.robot.urdf))
        self.clear_pub = self.create_publisher(Float64, '/robot/clearance', qos.STREAM)
        self.marker_pub = self.create_publisher(MarkerArray, '/robot/markers', qos.STREAM)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', qos.STREAM)
        self.create_subscription(PoseStamped, '/assist/ee_target', self.on_target, qos.STREAM)
        self.create_subscription(TwistStamped, '/assist/ee_twist', self.on_twist, qos.STREAM)
        self.create_subscription(JointState, '/joint_states', self.on_joints, qos.STREAM)
        for part, kind in task_geometry.PERSON_STREAMS[task]:
            if kind == 'pose':
                self.create_subscription(PoseStamped, f'/human/measured/{part}/pose',
                                         self._on_person_pose(part), qos.STREAM)
            else:
                self.create_subscription(Path, f'/human/measured/{part}/path',
                                         self._on_person_path(part), qos.STREAM)
        self.last_tick = time.monotonic()
        self.create_timer(1.0 / r.control_rate_hz, self.tick)
        self.create_timer(0.1, self.publish_markers)
        self.create_timer(0.2, self.publish_diagnostics)
        self.get_logger().info(f'{task}/{self.scenario.name}: {r.model} at {r.base_xyz}, '
                               f'{r.ik_mode} IK at {r.control_rate_hz:g} Hz')

    def now_s(self) -> float:
        return to_seconds(self.get_clock().now().to_msg())

    def _bad(self, what: str, exc: Exception) -> None:
        self.bad_inputs += 1
        self.last_input_error = f'{what}: {exc}'
        self.get_logger().warn(f'{what} rejected ({self.bad_inputs}): {exc}', throttle_duration_sec=1.0)

    # -- inputs ------------------------------------------------------------
    def on_target(self, msg: PoseStamped) -> None:
        try:
            pos, quat = check_pose(msg)
            stamp = to_seconds(msg.header.stamp)
            self.target_guard.check(stamp, self.now_s())
            rot = Rotation.from_quat(quat).as_matrix()
            self.tracker.set_target(pos, rot, stamp)
        except (InputError, TargetError) as exc:
            self._bad('target', exc)

    def on_twist(self, msg: TwistStamped) -> None:
        try:
            v, w = check_twist(msg)
            stamp = to_seconds(msg.header.stamp)
            self.twist_guard.check(stamp, self.now_s())
            self.tracker.set_twist(v, w, stamp)
        except InputError as exc:
            self._bad('twist', exc)

    def on_joints(self, msg: JointState) -> None:
        names = list(msg.name)
        missing = [n for n in JOINT_NAMES if n not in names]
        if missing or len(msg.position) != len(names):
            self.missing_names = ', '.join(missing) or 'positions/names length mismatch'
            self.get_logger().warn(f'/joint_states lacks {self.missing_names}; waiting',
                                   throttle_duration_sec=2.0)
            return
        q = np.array([msg.position[names.index(n)] for n in JOINT_NAMES], float)
        if not np.all(np.isfinite(q)):
            self._bad('/joint_states', InputError('positions not finite'))
            return
        self.missing_names = ''
        self.q_meas = q

    def _on_person_pose(self, part: str):
        def cb(msg: PoseStamped) -> None:
            try:
                pos, _ = check_pose(msg, check_orientation=False)
            except InputError as exc:
                self._bad(part, exc)
                return
            self.tracker.person.set(part, pos)
            self.tracker.person_seen(part, to_seconds(msg.header.stamp))
        return cb

    def _on_person_path(self, part: str):
        def cb(msg: Path) -> None:
            pts = np.array([[q.pose.position.x, q.pose.position.y, q.pose.position.z] for q in msg.poses])
            if msg.header.frame_id != 'world' or len(pts) < 2 or not np.all(np.isfinite(pts)):
                self._bad(part, InputError(f'bad path ({len(pts)} points, frame {msg.header.frame_id!r})'))
                return
            self.tracker.person.set_polyline(part, pts, self.arm_radius, tool=False)
            self.tracker.person_seen(part, to_seconds(msg.header.stamp))
        return cb

    # -- loop --------------------------------------------------------------
    def tick(self) -> None:
        mono = time.monotonic()
        dt = min(max(mono - self.last_tick, 1e-4), 0.02)
        self.last_tick = mono
        res = self.tracker.tick(self.q_meas, self.now_s(), dt)
        if self.q_meas is None and self.missing_names:
            res.reason = f'/joint_states lacks {self.missing_names}'
        self.result = res
        if res.q_cmd is None:
            return
        if res.state == 'holding':
            self.holds += 1
        self.cmd_pub.publish(Float64MultiArray(data=[float(x) for x in res.q_cmd]))
        if res.clearance is not None and math.isfinite(res.clearance.distance):
            self.min_clearance = min(self.min_clearance, res.clearance.distance)
            self.clear_pub.publish(Float64(data=res.clearance.distance))

    def publish_markers(self) -> None:
        q = self.tracker.q_cmd if self.tracker.q_cmd is not None else self.q_meas
        if q is None:
            return
        self.marker_pub.publish(arm_markers(self.robot.capsule_points(q), self.robot.link_radius,
                                            self.tracker.cfg.tool_radius_m, self.now_s(),
                                            self.result is not None and self.result.state == 'holding'))

    def publish_diagnostics(self) -> None:
        res = self.result
        state = res.state if res else 'waiting'
        reason = (res.reason if res else 'starting') or self.last_input_error
        st = DiagnosticStatus(name='ik_node', hardware_id=self.robot.name, message=reason,
                              level=DiagnosticStatus.WARN if state == 'holding' else DiagnosticStatus.OK)
        c = res.clearance.distance if res and res.clearance else math.inf
        st.values = [KeyValue(key=k, value=str(v)) for k, v in (
            ('state', state), ('clearance_m', f'{c:.4f}'), ('min_clearance_m', f'{self.min_clearance:.4f}'),
            ('pos_error_m', f'{res.pos_error:.5f}' if res else 'nan'),
            ('rot_error_rad', f'{res.rot_error:.5f}' if res else 'nan'),
            ('manipulability', f'{res.manipulability:.5f}' if res else 'nan'),
            ('damping', f'{res.damping:.4f}' if res else '0'),
            ('rejected_inputs', str(self.bad_inputs)), ('holding_ticks', str(self.holds)),
            ('missing_joints', self.missing_names))]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)


def main(args=None) -> int:
    return spin_node(IKNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
