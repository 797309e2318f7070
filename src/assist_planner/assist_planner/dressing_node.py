"""dressing_planner: the dressing potential-field planner as a ROS 2 node (thin shell).

Waits for /assist/start; subscribes /human/measured/arm_axis/path (nav_msgs/Path with
A, B, C, D in world); ticks at ``planner.rate_hz`` with Δt = measured time since the
last tick (at most ``max_step_s``); publishes /assist/ee_target (PoseStamped, world,
orientation: the ring's x axis along the arm tangent at T, see ring_orientation),
/assist/ee_twist, /assist/markers and the task status on /diagnostics. X starts at
arm.tip + ring.start_offset. Stale, non-finite, wrong-frame or malformed axis: hold the
last target, zero twist, state ``holding`` with the reason.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from assist_common import qos
from assist_common.ros_msgs import InputError, check_pose, pose_stamped, to_seconds, twist_stamped
from assist_common.ros_params import declare_scenario

from . import dressing_metrics, vec3
from .arm_axis import ArmAxis
from .dressing_controller import DressingConfig, DressingController
from .input_gate import InputGate, InputRejected
from .node_support import StatusPublisher, TaskClock, float_range, path_markers, run, tick_preamble
from .ring_orientation import ring_rotation


class DressingPlanner(Node):
    def __init__(self) -> None:
        super().__init__('dressing_planner')
        self.scen = declare_scenario(self, 'dressing')
        p = self.p = self.scen.params
        self.max_step = self.declare_parameter(
            'max_step_s', 0.1, float_range(1e-4, 1.0, 'largest Euler step one tick may take, s')).value
        self.ctrl = DressingController(DressingConfig.from_params(p))
        self.gate = InputGate(('arm_axis',), p.planner.input_timeout_s)
        self.clock_ = TaskClock(self)
        self.status = StatusPublisher(self, 'assist_planner/dressing')
        self.x = vec3.add(vec3.as_vec(p.arm.tip), vec3.as_vec(p.ring.start_offset))
        self.rot = ring_rotation((1.0, 0.0, 0.0))
        self.u = vec3.ZERO
        self.state, self.reason = 'waiting', ''
        self.last_tick = None
        self.log_t, self.log_x, self.log_u, self.log_arm = [], [], [], []
        self.metrics = None
        self.ticks = 0
        self.create_subscription(Path, '/human/measured/arm_axis/path', self._path, qos.STREAM)
        self.pub_target = self.create_publisher(PoseStamped, '/assist/ee_target', qos.COMMAND)
        self.pub_twist = self.create_publisher(TwistStamped, '/assist/ee_twist', qos.COMMAND)
        self.pub_markers = self.create_publisher(MarkerArray, '/assist/markers', qos.STREAM)
        self.create_timer(1.0 / p.planner.rate_hz, self.tick)
        self.get_logger().info(f'dressing/{self.scen.name}: {p.planner.rate_hz} Hz')

    def _path(self, msg: Path) -> None:
        try:
            if msg.header.frame_id != 'world':
                raise InputError(f"frame_id is '{msg.header.frame_id}', expected 'world'")
            if len(msg.poses) != 4:
                raise InputError(f'expected 4 points A, B, C, D, got {len(msg.poses)}')
            pts = [check_pose(ps, check_orientation=False)[0] for ps in msg.poses]
            axis = ArmAxis.from_points(pts)
        except (InputError, ValueError) as exc:
            self.gate.reject(f'arm_axis: {exc}')
            self.get_logger().warning(f'arm_axis: {exc}', throttle_duration_sec=2.0)
            return
        try:
            self.gate.accept('arm_axis', to_seconds(msg.header.stamp), (axis, np.array(pts)), self.clock_.now())
        except InputRejected as exc:
            self.get_logger().warning(str(exc), throttle_duration_sec=2.0)

    def tick(self) -> None:
        pre = tick_preamble(self)
        if pre is None:
            return
        now, t, dt = pre
        axis, pts = self.gate.values['arm_axis']
        u, info = self.ctrl.velocity(self.x, axis)
        self.rot = ring_rotation(info.closest.tangent, self.rot)
        self.log_t.append(t)
        self.log_x.append(self.x)
        self.log_u.append(self.u)
        self.log_arm.append(pts)
        if self.ctrl.done(info):
            self._finish(now, t, 'done', 'ring at the shoulder (s = 1)')
            return
        self.u = u if dt > 0 else vec3.ZERO
        self.x = (self.x[0] + self.u[0] * dt, self.x[1] + self.u[1] * dt, self.x[2] + self.u[2] * dt)
        self.state, self.reason = 'running', ''
        self._publish(now, self.u, 'running', t, '')

    def _finish(self, now, t, state, reason) -> None:
        self.state, self.reason = state, reason
        if self.log_t:
            self.metrics = dressing_metrics.compute(self.log_t, self.log_x, np.array(self.log_arm), self.p,
                                                    velocity=self.log_u, tol_m=1e-6)
        self.get_logger().info(f'{state}: {reason}; metrics {self.metrics}')
        self._publish(now, vec3.ZERO, state, t, reason)

    def _publish(self, now, u, state, t, message) -> None:
        self.pub_target.publish(pose_stamped(now, self.x, self.rot.as_quat()))
        self.pub_twist.publish(twist_stamped(now, u))
        if self.ticks % max(1, int(self.p.planner.rate_hz / 10)) == 0 or state in ('done', 'failed'):
            extra = {'rejected_inputs': self.gate.rejected}
            if self.metrics is not None and state in ('done', 'failed'):
                extra.update(self.metrics)
            self.status.publish(now, state, t, message, extra)
            self.pub_markers.publish(path_markers(now, 'dressing_plan', self.log_x[::5] + [self.x], self.x))


def main(args=None) -> int:
    return run(DressingPlanner)


if __name__ == '__main__':
    raise SystemExit(main())
