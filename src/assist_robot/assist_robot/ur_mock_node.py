"""ur_mock: a stand-in for the Universal Robots driver with mock hardware.

  sub /forward_position_controller/commands  std_msgs/Float64MultiArray (6, UR order)
  pub /joint_states                          sensor_msgs/JointState, ``rate_hz`` (500)
  pub /diagnostics                           diagnostic_msgs/DiagnosticArray, 2 Hz

The joints start at the IK solution of the scenario's start pose (so the arm
begins where the task begins) and track the last valid command within the arm's
speed and acceleration limits (:mod:`assist_robot.joint_motion`). Commands with
the wrong length, NaN/inf or outside the joint limits are logged, counted and
ignored.
"""
from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from assist_common.node_main import spin_node
from assist_common import qos
from assist_common.ros_params import declare_task_and_scenario
from assist_robot.joint_motion import CommandError, JointTracker
from assist_robot.kinematics import RobotModel
from assist_robot.placement import initial_configuration
from assist_robot.urdf import JOINT_NAMES


class URMock(Node):
    def __init__(self) -> None:
        super().__init__('ur_mock')
        self.scenario = declare_task_and_scenario(self)
        p = self.scenario.params
        rng = lambda lo, hi: ParameterDescriptor(  # noqa: E731
            floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi, step=0.0)])
        self.rate = self.declare_parameter('rate_hz', 500.0, rng(1.0, 2000.0)).value
        task = self.scenario.task
        robot = RobotModel.for_task(task, p)
        q0, ok = initial_configuration(task, p, robot)
        if not ok:
            self.get_logger().warn('start pose not solved exactly; starting at the IK result anyway')
        lim = robot.limits
        self.tracker = JointTracker(q0, lim.velocity, lim.acceleration, lim.lower, lim.upper)
        self.rejected = 0
        self.accepted = 0
        self.last_reason = ''
        self.pub = self.create_publisher(JointState, '/joint_states', qos.STREAM)
        self.diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos.STREAM)
        self.create_subscription(Float64MultiArray, '/forward_position_controller/commands',
                                 self.on_command, qos.COMMAND)
        self.last = time.monotonic()
        self.create_timer(1.0 / self.rate, self.tick)
        self.create_timer(0.5, self.publish_diagnostics)
        self.get_logger().info(f'{task}/{self.scenario.name}: {robot.name} at {p.robot.base_xyz}, '
                               f'q0 = {[round(float(x), 3) for x in q0]}, {self.rate:g} Hz')

    def on_command(self, msg: Float64MultiArray) -> None:
        try:
            self.tracker.command(msg.data)
            self.accepted += 1
        except CommandError as exc:
            self.rejected += 1
            self.last_reason = str(exc)
            self.get_logger().warn(f'command refused ({self.rejected}): {exc}',
                                   throttle_duration_sec=1.0)

    def tick(self) -> None:
        now = time.monotonic()
        dt = min(now - self.last, 0.05)
        self.last = now
        q = self.tracker.step(dt)
        msg = JointState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.name = list(JOINT_NAMES)
        msg.position = [float(x) for x in q]
        msg.velocity = [float(x) for x in self.tracker.v]
        msg.effort = []
        self.pub.publish(msg)

    def publish_diagnostics(self) -> None:
        st = DiagnosticStatus(name='ur_mock', hardware_id='ur_mock',
                              level=DiagnosticStatus.WARN if self.rejected else DiagnosticStatus.OK,
                              message=self.last_reason or 'ok')
        st.values = [KeyValue(key='accepted', value=str(self.accepted)),
                     KeyValue(key='rejected', value=str(self.rejected))]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag.publish(arr)


def main(args=None) -> int:
    return spin_node(URMock, args)


if __name__ == '__main__':
    raise SystemExit(main())
