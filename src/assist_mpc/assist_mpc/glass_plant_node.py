"""glass_plant: the glass of water as a plant - :class:`assist_mpc.glass_plant.GlassPlant`
(the nonlinear cart–pendulum, eqs. 2.44–2.45, RK4) stepped in a :class:`ControlLoop` thread
at ``rate_hz`` (500 Hz) from the newest force command, which the loop takes itself at the start
of each tick (:mod:`assist_common.polled_subscriptions`).

Subscribes  /glass/force_command  geometry_msgs/WrenchStamped (force.x, N; SETPOINT QoS)
Publishes   /glass/joint_states   sensor_msgs/JointState: ``glass_x`` (prismatic, m, relative
                                  to glass.start), ``slosh_theta`` (rad); position, velocity,
                                  effort (F on glass_x, 0 on slosh_theta); JOINT_STATES QoS
            /diagnostics          TaskStatus 'glass_plant' (failed once spilled, holding while
                                  no valid command pushes it) and 'glass_plant/loop' (timing), 10 Hz
A command in another frame than ``frame_id`` (``world``), non-finite, beyond ``max_force_n``
(default 3 (M + m) g tan θ_max = 12.6 N: implausible, not clipped), out of order or from
the future is refused and counted, and F = 0 until 3 good ones; without a valid command
newer than ``command_timeout_s`` (0.05 s) the plant applies F = 0 (status ``holding`` with the reason). Each step integrates the
ROS time elapsed since the last one (clamped to 0.1 s), in RK4 steps of at most ``max_step_s``.
"""
from __future__ import annotations

import threading

from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState

from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, log_loop_stop
from assist_common.log_throttle import LogThrottle
from assist_common.node_main import spin_node
from assist_common.param_ranges import declare
from assist_common.polled_subscriptions import PolledSubscriptions
from assist_common.ros_msgs import to_seconds, to_time
from assist_common.ros_params import declare_scenario
from assist_common.task_clock import TaskClock
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_plant import COMMAND_TIMEOUT_S, GlassPlant, plausible_force_limit

HARDWARE_ID = 'glass'


class GlassPlantNode(Node):
    def __init__(self) -> None:
        super().__init__('glass_plant')
        self._refusal_log = LogThrottle(1.0)   # refused inputs: one line per 1 s
        self.scenario = declare_scenario(self, 'glass')
        self.model = CartPendulum.from_params(self.scenario.params)
        rate = declare(self, 'rate_hz', 500.0, 10.0, 2000.0, 'plant step and publish rate, Hz')
        timeout = declare(self, 'command_timeout_s', COMMAND_TIMEOUT_S, 0.001, 10.0,
                          'a force command older than this is dropped (F = 0), s')
        max_step = declare(self, 'max_step_s', 0.002, 1e-5, 0.01, 'largest RK4 step, s')
        max_force = declare(self, 'max_force_n', round(plausible_force_limit(self.model), 4), 0.01, 1000.0,
                            'a force command beyond this is implausible: refused, F = 0, N')
        self.frame = declare(self, 'frame_id', 'world', description='frame of the force command')
        self.plant = GlassPlant(self.model, timeout, max_step, max_force_n=max_force)
        self.lock = threading.Lock()
        self.clock_ = TaskClock(self, service=False)
        self.inputs = PolledSubscriptions(self)     # read by the control loop, not the executor
        self.inputs.create(WrenchStamped, topics.GLASS_FORCE, self.on_force, qos.SETPOINT)
        self.pub = self.create_publisher(JointState, topics.GLASS_JOINT_STATES, qos.JOINT_STATES)
        self.state_msg = JointState()
        self.state_msg.name = ['glass_x', 'slosh_theta']
        self.status = StatusPublisher(self, HARDWARE_ID)
        self.create_timer(0.1, self.publish_diag)   # 10 Hz: a hold of a few 100 ms is always seen
        self.loop = ControlLoop(rate, self.tick, 'glass_plant', on_error=log_loop_stop(self.get_logger()))
        self.get_logger().info(f'glass plant at {rate:.0f} Hz, c = {self.model.c:.5f}, '
                               f'theta_max = {self.model.theta_max:.4f} rad')

    def stop(self) -> None:
        self.loop.stop()

    def on_force(self, msg: WrenchStamped) -> None:
        now = self.clock_.now()
        with self.lock:
            if msg.header.frame_id != self.frame:
                self.plant.refuse(f"frame_id is '{msg.header.frame_id}', expected '{self.frame}'")
                ok = False
            else:
                ok = self.plant.command(to_seconds(msg.header.stamp), msg.wrench.force.x, now)
        if not ok:
            self._refusal_log.emit(self.get_logger().warn,
                                   f'force command rejected: {self.plant.guard.last_reject}')

    def tick(self, dt: float) -> None:
        self.inputs.take_all()       # the inputs' callbacks, in this thread, before the step
        now = self.clock_.now()
        with self.lock:
            s = self.plant.step(now)
            F = self.plant.F
            age = self.plant.guard.age('force', now)
        self.loop.stats.input_age('force', age)
        msg = self.state_msg          # prebuilt: names once, values each tick
        msg.header.stamp = to_time(now)
        msg.position = [float(s[0]), float(s[2])]
        msg.velocity = [float(s[1]), float(s[3])]
        msg.effort = [float(F), 0.0]
        self.pub.publish(msg)

    def publish_diag(self) -> None:
        with self.lock:
            st = self.plant.status(self.clock_.t())
        self.status.publish(st, loop=self.loop)


def main(args=None) -> int:
    return spin_node(GlassPlantNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
