"""ur_mock: a stand-in for the Universal Robots driver with mock hardware.

  sub /forward_position_controller/commands  std_msgs/Float64MultiArray (6, UR order), qos.COMMAND
  pub /joint_states                          sensor_msgs/JointState, ``rate_hz`` (500),
                                             qos.JOINT_STATES (as the joint_state_broadcaster)
  pub /diagnostics                           TaskStatus 'ur_mock' (waiting / running / holding
                                             after a refused command, counts) and the loop
                                             timing 'ur_mock/loop', 2 Hz

The joints start at the IK solution of the scenario's start pose (so the arm
begins where the task begins) and track the last valid command within the arm's
speed and acceleration limits (:mod:`assist_robot.joint_motion`). Commands are refused
as a real controller would - wrong length, NaN/inf, outside the joint limits, a step
beyond the speed limit (``speed_tolerance``) - logged, counted and reported; the
previous command stays. The motion and ``/joint_states`` run in a
:class:`~assist_common.control_loop.ControlLoop` thread at ``rate_hz``; the loop reads the
commands itself at the start of each tick (:mod:`assist_common.polled_subscriptions`), the
executor only runs the diagnostics timer and the parameter services.
"""
from __future__ import annotations

import threading
import time

from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, plain_status
from assist_common.log_throttle import LogThrottle
from assist_common.node_main import spin_node
from assist_common.param_ranges import declare
from assist_common.polled_subscriptions import PolledSubscriptions
from assist_common.ros_params import declare_task_and_scenario
from assist_common.task_status import OK, WARN, TaskState, TaskStatus
from assist_common.ur_joints import JOINT_NAMES
from assist_robot.joint_motion import CommandError, JointTracker
from assist_robot.kinematics import RobotModel
from assist_robot.placement import initial_configuration

MAX_DT_S = 0.05   # longest motion step of one tick (after a stall the joints do not leap)


class URMock(Node):
    def __init__(self) -> None:
        super().__init__('ur_mock')
        self._refusal_log = LogThrottle(1.0)   # refused inputs: one line per 1 s
        self.scenario = declare_task_and_scenario(self)
        p = self.scenario.params
        self.rate = declare(self, 'rate_hz', 500.0, 1.0, 2000.0,
                            'rate of /joint_states and of the joint motion [Hz]')
        tol = declare(self, 'speed_tolerance', 0.5, 0.0, 10.0,
                      'a command may step a joint by (1 + this) x its speed limit x the time since '
                      'the last accepted command (delivery jitter)')
        task = self.scenario.task
        robot = RobotModel.for_task(task, p)
        self.hw = robot.name
        q0, ok = initial_configuration(task, p, robot)
        if not ok:
            self.get_logger().warn('start pose not solved exactly; starting at the IK result anyway')
        lim = robot.limits
        self.tracker = JointTracker(q0, lim.velocity, lim.acceleration, lim.lower, lim.upper,
                                    period_s=1.0 / self.rate, speed_tolerance=tol)
        self.lock = threading.Lock()
        self.rejected = 0
        self.accepted = 0
        self.last_reason = ''
        self.last_refused = False
        self.last_command_at: float | None = None
        self.pub = self.create_publisher(JointState, topics.JOINT_STATES, qos.JOINT_STATES)
        self.msg = JointState()
        self.msg.name = list(JOINT_NAMES)
        self.msg.effort = []
        self.status = StatusPublisher(self, 'ur_mock')
        self.inputs = PolledSubscriptions(self)     # read by the motion loop, not the executor
        self.inputs.create(Float64MultiArray, topics.JOINT_COMMANDS, self.on_command, qos.COMMAND)
        self.create_timer(0.5, self.publish_diagnostics)
        self.get_logger().info(f'{task}/{self.scenario.name}: {robot.name} at {p.robot.base_xyz}, '
                               f'q0 = {[round(float(x), 3) for x in q0]}, {self.rate:g} Hz')
        self.loop = ControlLoop(self.rate, self.tick, 'ur_mock',
                                on_error=self._loop_failed, autostart=False)
        self.loop.start()   # after self.loop is set: the tick reads self.loop.stats

    def stop(self) -> None:
        self.loop.stop()

    def _loop_failed(self, exc: BaseException) -> None:
        self.get_logger().error(f'motion loop stopped: {exc!r}; /joint_states no longer published')

    def on_command(self, msg: Float64MultiArray) -> None:
        t = time.monotonic()
        try:
            with self.lock:
                self.last_command_at = t
                self.tracker.command(msg.data, t)
            self.accepted += 1
            self.last_refused = False
        except CommandError as exc:
            self.rejected += 1
            self.last_reason = str(exc)
            self.last_refused = True
            self._refusal_log.emit(self.get_logger().warn, f'command refused ({self.rejected}): {exc}')

    def tick(self, dt: float) -> None:
        self.inputs.take_all()
        with self.lock:
            q = self.tracker.step(min(dt, MAX_DT_S)).tolist()
            v = self.tracker.v.tolist()
            last = self.last_command_at
        if last is not None:
            self.loop.stats.input_age('command', time.monotonic() - last)
        msg = self.msg
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.position = q
        msg.velocity = v
        self.pub.publish(msg)

    def publish_diagnostics(self) -> None:
        if self.loop.error is not None:
            state, reason = TaskState.FAILED, f'motion loop stopped: {self.loop.error!r}'
        elif self.accepted == 0 and not self.last_refused:
            state, reason = TaskState.WAITING, 'no command yet: holding the start configuration'
        elif self.last_refused:
            state, reason = TaskState.HOLDING, f'last command refused: {self.last_reason}'
        else:
            state, reason = TaskState.RUNNING, ''
        stats = self.loop.stats
        rate_ok = stats.rate_ok()
        loop = plain_status(f'{self.get_name()}/loop', self.hw, OK if rate_ok else WARN,
                            f'{stats.rate_hz():.0f} Hz (nominal {stats.nominal_hz:g})'
                            + ('' if rate_ok else ': too slow'), stats.summary())
        values = {'accepted': self.accepted, 'rejected': self.rejected, 'last_rejected': self.last_reason}
        self.status.publish(TaskStatus(state, reason, None, self.rejected, values), [loop])


def main(args=None) -> int:
    return spin_node(URMock, args)


if __name__ == '__main__':
    raise SystemExit(main())
