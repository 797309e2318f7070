"""glass_plant: the glass of water as a plant — the nonlinear cart–pendulum (eqs. 2.44–2.45)
integrated with RK4 at a fixed rate (500 Hz) from the latest force command.

Subscribes  /glass/force_command  geometry_msgs/WrenchStamped (force.x, N; COMMAND QoS)
Publishes   /glass/joint_states   sensor_msgs/JointState: ``glass_x`` (prismatic, m, relative
                                  to glass.start), ``slosh_theta`` (rad); position, velocity,
                                  effort (F on glass_x, 0 on slosh_theta); STREAM QoS
            /diagnostics          state of the plant, spilled flag, rejected / stale commands
A non-finite command is rejected and counted; a command older than ``command_timeout_s``
is dropped (F = 0: the plant is the physics, holding the glass is the controller's job).
Each tick integrates the ROS time elapsed since the last one (clamped to 0.1 s), in RK4
steps of at most ``max_step_s``.
"""
from __future__ import annotations

import math

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from assist_common.node_main import spin_node
from assist_common import qos
from assist_common.ros_msgs import header, to_seconds
from assist_common.ros_params import declare_scenario
from assist_mpc.cart_pendulum import CartPendulum


def _rng(lo: float, hi: float, text: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=text,
                               floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)])


class GlassPlantNode(Node):
    def __init__(self) -> None:
        super().__init__('glass_plant')
        self.scenario = declare_scenario(self, 'glass')
        self.model = CartPendulum.from_params(self.scenario.params)
        self.rate = self.declare_parameter('rate_hz', 500.0, _rng(10.0, 2000.0, 'plant publish rate')).value
        self.timeout = self.declare_parameter('command_timeout_s', 0.2,
                                              _rng(0.001, 10.0, 'drop older commands')).value
        self.max_step = self.declare_parameter('max_step_s', 0.002, _rng(1e-5, 0.01, 'RK4 step')).value
        self.s = np.zeros(4)
        self.force = 0.0
        self.force_time: float | None = None
        self.rejected = 0
        self.stale = 0
        self.spilled = False
        self.last = self._now()
        self.create_subscription(WrenchStamped, '/glass/force_command', self.on_force, qos.COMMAND)
        self.pub = self.create_publisher(JointState, '/glass/joint_states', qos.STREAM)
        self.diag = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_timer(1.0 / self.rate, self.tick)
        self.create_timer(0.5, self.publish_diag)
        self.get_logger().info(f'glass plant at {self.rate:.0f} Hz, c = {self.model.c:.5f}, '
                               f'theta_max = {self.model.theta_max:.4f} rad')

    def _now(self) -> float:
        return to_seconds(self.get_clock().now().to_msg())

    def on_force(self, msg: WrenchStamped) -> None:
        f = msg.wrench.force.x
        if not math.isfinite(f):
            self.rejected += 1
            self.get_logger().warn(f'force command rejected: not finite ({f})', throttle_duration_sec=1.0)
            return
        self.force, self.force_time = float(f), self._now()

    def tick(self) -> None:
        now = self._now()
        elapsed = min(max(now - self.last, 0.0), 0.1)
        self.last = now
        F = self.force
        if self.force_time is None or now - self.force_time > self.timeout:
            if self.force_time is not None and F != 0.0:
                self.stale += 1
            F = 0.0
        if elapsed > 0:
            n = max(1, math.ceil(elapsed / self.max_step))
            self.s = self.model.rk4(self.s, F, elapsed, n)
        if abs(self.s[2]) > self.model.theta_max:
            self.spilled = True
        msg = JointState(header=header(now, ''))
        msg.name = ['glass_x', 'slosh_theta']
        msg.position = [float(self.s[0]), float(self.s[2])]
        msg.velocity = [float(self.s[1]), float(self.s[3])]
        msg.effort = [float(F), 0.0]
        self.pub.publish(msg)

    def publish_diag(self) -> None:
        st = DiagnosticStatus(name='glass_plant', hardware_id='glass',
                              level=DiagnosticStatus.ERROR if self.spilled else DiagnosticStatus.OK,
                              message='spilled' if self.spilled else 'ok')
        st.values = [KeyValue(key=k, value=str(v)) for k, v in (
            ('x', f'{self.s[0]:.4f}'), ('theta', f'{self.s[2]:.4f}'), ('spilled', self.spilled),
            ('rejected_commands', self.rejected), ('stale_commands', self.stale))]
        arr = DiagnosticArray(header=header(self._now(), ''))
        arr.status = [st]
        self.diag.publish(arr)


def main(args=None) -> int:
    return spin_node(GlassPlantNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
