"""ur_mock: a stand-in for the Universal Robots driver with mock hardware.

  sub /forward_position_controller/commands  std_msgs/Float64MultiArray (6, UR order), qos.COMMAND
  pub /joint_states                          sensor_msgs/JointState, ``rate_hz`` (robot.control_rate_hz),
                                             qos.JOINT_STATES (as the joint_state_broadcaster)
  pub /speed_scaling_state_broadcaster/speed_scaling  std_msgs/Float64 (a fraction),
                                             ``state_rate_hz`` (100), qos.SPEED_SCALING
  pub /io_and_status_controller/robot_program_running std_msgs/Bool, latched, on change
                                             (both as the UR driver publishes them)
  pub /diagnostics                           TaskStatus 'ur_mock' (waiting / running / holding
                                             after a refused command or while the program
                                             does not run, counts) and the loop timing
                                             'ur_mock/loop', 2 Hz

The controller's program and safety state (:mod:`assist_robot.robot_program`): the parameter
``speed_scaling`` (the pendant's slider, 0-1, settable at run time: ``ros2 param set /ur_mock
speed_scaling 0.3``; 0 pauses) and the services (``std_srvs/Trigger``) ``~/stop_program``,
``~/play_program``, ``~/protective_stop``, ``~/unlock_protective_stop`` and ``~/hand_guide``
(while the program is stopped: an operator pushes the joints by ``hand_guide_offset_rad``
at ``hand_guide_speed_radps``). At speed scaling s the joints move at s·v_max and s²·a_max;
paused, commands are kept and the arm stands (``burst_rad`` reports how far the newest
command lay from the arm when it moved again); with the program stopped commands are dropped
(``dropped``); playing it again starts from where the arm stands.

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

import numpy as np

from rclpy.node import Node
from sensor_msgs.msg import JointState
from rcl_interfaces.msg import SetParametersResult
from std_msgs.msg import Bool, Float64, Float64MultiArray
from std_srvs.srv import Trigger

from assist_common import qos, topics
from assist_common.cdr_view import JointStateWriter
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, loop_stopped_reason
from assist_common.log_throttle import LogThrottle
from assist_common.node_main import spin_node
from assist_common.param_ranges import ParameterRefused, declare
from assist_common.polled_subscriptions import PolledSubscriptions
from assist_common.ros_msgs import InputError, read_float64_array
from assist_common.ros_params import declare_task_and_scenario
from assist_common.task_status import TaskState, TaskStatus
from assist_common.ur_joints import JOINT_NAMES
from assist_robot.joint_motion import CommandError, JointTracker
from assist_robot.kinematics import RobotModel
from assist_robot.placement import initial_configuration
from assist_robot.robot_program import DROP, EXECUTE, KEEP, RobotProgram

MAX_DT_S = 0.05   # longest motion step of one tick (after a stall the joints do not leap)
HAND_GUIDE_MAX_RAD = 0.5   # largest hand-guided push of one joint


class URMock(Node):
    def __init__(self) -> None:
        super().__init__('ur_mock')
        self._refusal_log = LogThrottle(1.0)   # refused inputs: one line per 1 s
        self.scenario = declare_task_and_scenario(self)
        p = self.scenario.params
        self.rate = declare(self, 'rate_hz', p.robot.control_rate_hz, 1.0, 2000.0,
                            'rate of /joint_states and of the joint motion [Hz]; default: the '
                            'task\'s robot.control_rate_hz (the model\'s driver rate unless set)')
        tol = declare(self, 'speed_tolerance', 0.5, 0.0, 10.0,
                      'a command may step a joint by (1 + this) x its speed limit x the time since '
                      'the last accepted command (delivery jitter)')
        state_hz = declare(self, 'state_rate_hz', 100.0, 1.0, 1000.0,
                           'rate of /speed_scaling_state_broadcaster/speed_scaling [Hz]')
        self.program = RobotProgram()
        self.program.set_slider(declare(self, 'speed_scaling', 1.0, 0.0, 1.0,
                                        'the pendant speed slider, a fraction (0: paused); settable',
                                        read_only=False))
        self.hand_offset = declare(self, 'hand_guide_offset_rad', [0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
                                   description='~/hand_guide pushes the joints by this [rad]')
        if len(self.hand_offset) != 6 or not all(abs(x) <= HAND_GUIDE_MAX_RAD for x in self.hand_offset):
            raise ParameterRefused(f'[{self.get_name()}] parameter hand_guide_offset_rad: '
                                   f'{list(self.hand_offset)!r} refused; expected 6 joint offsets within '
                                   f'+-{HAND_GUIDE_MAX_RAD} rad')
        self.hand_speed = declare(self, 'hand_guide_speed_radps', 0.2, 0.01, 1.0,
                                  'joint speed of a hand-guided move [rad/s]')
        task = self.scenario.task
        robot = RobotModel.for_task(task, p)
        q0, ok = initial_configuration(task, p, robot)
        if not ok:
            self.get_logger().warn('start pose not solved exactly; starting at the IK result anyway')
        lim = robot.limits
        self.tracker = JointTracker(q0, lim.velocity, lim.acceleration, lim.lower, lim.upper,
                                    period_s=1.0 / self.rate, speed_tolerance=tol)
        self.dropped = 0
        self.burst_rad = 0.0
        self._was_paused = False
        self._hand_target = None
        self._state_every = max(1, round(self.rate / state_hz))
        self._ticks = 0
        self.lock = threading.Lock()
        self.rejected = 0
        self.accepted = 0
        self.last_reason = ''
        self.last_refused = False
        self.last_command_at: float | None = None
        self.pub = self.create_publisher(JointState, topics.JOINT_STATES, qos.JOINT_STATES)
        self.state_bytes = JointStateWriter(JOINT_NAMES)   # published serialized (cdr_view), no effort
        self.status = StatusPublisher(self, 'ur_mock')
        self.scaling_pub = self.create_publisher(Float64, topics.SPEED_SCALING, qos.SPEED_SCALING)
        self.scaling_msg = Float64()
        self.program_pub = self.create_publisher(Bool, topics.PROGRAM_RUNNING, qos.LATCHED)
        self._publish_program()
        self.add_on_set_parameters_callback(self._on_parameters)
        for name, action in (('stop_program', self.program.stop), ('play_program', self._play),
                             ('protective_stop', self._protect), ('unlock_protective_stop', self.program.unlock),
                             ('hand_guide', self._hand_guide)):
            self.create_service(Trigger, f'~/{name}', self._service(name, action))
        self.inputs = PolledSubscriptions(self)     # read by the motion loop, not the executor
        self.inputs.create(Float64MultiArray, topics.JOINT_COMMANDS, self.on_command, qos.COMMAND,
                           raw=True)     # serialized: read_float64_array, no message object
        self.create_timer(0.5, self.publish_diagnostics)
        self.get_logger().info(f'{task}/{self.scenario.name}: {robot.name} at {p.robot.base_xyz}, '
                               f'q0 = {[round(float(x), 3) for x in q0]}, {self.rate:g} Hz')
        self.loop = ControlLoop(self.rate, self.tick, 'ur_mock',
                                on_error=self._loop_failed, autostart=False)
        self.loop.start()   # after self.loop is set: the tick reads self.loop.stats

    def stop(self) -> None:
        self.loop.stop()

    def _loop_failed(self, exc: BaseException) -> None:
        self.get_logger().error(f'{loop_stopped_reason(exc)}: /joint_states stops')

    # -- the program and safety state (executor: services, parameters) ----------------
    def _publish_program(self) -> None:
        self.program_pub.publish(Bool(data=self.program.running))

    def _service(self, name: str, action):
        def serve(_req, res):
            with self.lock:
                was = self.program.running
                res.success, res.message = action()
                changed = was != self.program.running
            if changed:
                self._publish_program()
            if res.success:
                self.get_logger().info(f'~/{name}: {res.message}')
            else:
                self.get_logger().warn(f'~/{name}: {res.message}')
            return res
        return serve

    def _play(self) -> tuple[bool, str]:
        ok, text = self.program.play()
        if ok:              # the controller starts again from where the arm stands
            self.tracker.target = self.tracker.q.copy()
            self.tracker._accepted_at = None
            self._hand_target = None
        return ok, text

    def _protect(self) -> tuple[bool, str]:
        ok, text = self.program.protect()
        if ok:
            self.tracker.target = self.tracker.q.copy()     # brakes within a_max where it is
            self._hand_target = None
        return ok, text

    def _hand_guide(self) -> tuple[bool, str]:
        if not self.program.hand_guiding:
            return False, 'hand guiding needs the program stopped (and no protective stop)'
        lim_lo, lim_hi = self.tracker.lower, self.tracker.upper
        base = self.tracker.q if self._hand_target is None else self._hand_target
        self._hand_target = np.clip(base + np.asarray(self.hand_offset, float), lim_lo, lim_hi)
        return True, f'hand-guided to {np.round(self._hand_target, 3).tolist()}'

    def _on_parameters(self, params) -> SetParametersResult:
        for prm in params:
            if prm.name == 'speed_scaling':
                with self.lock:
                    why = self.program.set_slider(float(prm.value))
                if why is not None:
                    return SetParametersResult(successful=False, reason=why)
                self.get_logger().info(f'speed scaling {float(prm.value):g}')
        return SetParametersResult(successful=True)

    def _motion_scale(self) -> None:
        """Joint speed and acceleration limits of the state: s·v_max, s²·a_max."""
        self.tracker.speed_scale = self.program.speed_scaling if self.program.commands == EXECUTE else 1.0

    # -- commands (the motion loop, from PolledSubscriptions.take_all) -----------------
    def on_command(self, buf: bytes) -> None:
        t = time.monotonic()
        if self.program.commands == DROP:
            self.dropped += 1
            return
        try:
            q_cmd = read_float64_array(buf)
            with self.lock:
                self.last_command_at = t
                self.tracker.command(q_cmd, t)
            self.accepted += 1
            self.last_refused = False
        except (CommandError, InputError) as exc:
            self.rejected += 1
            self.last_reason = str(exc)
            self.last_refused = True
            self._refusal_log.emit(self.get_logger().warn, f'command refused ({self.rejected}): {exc}')

    def tick(self, dt: float) -> None:
        self.inputs.take_all()
        with self.lock:
            mode = self.program.commands
            self._motion_scale()
            if mode == KEEP:                     # paused: the arm stands, commands wait
                self.tracker.v[:] = 0.0
                self._was_paused = True
            else:
                if self._was_paused and mode == EXECUTE:
                    self.burst_rad = max(self.burst_rad,
                                         float(np.abs(self.tracker.target - self.tracker.q).max()))
                self._was_paused = False
                if self._hand_target is not None and self.program.hand_guiding:
                    step = self.hand_speed * min(dt, MAX_DT_S)
                    self.tracker.q = self.tracker.q + np.clip(self._hand_target - self.tracker.q, -step, step)
                    self.tracker.target = self.tracker.q.copy()
                    self.tracker.v[:] = 0.0
                else:
                    self.tracker.step(min(dt, MAX_DT_S))
            q = self.tracker.q.copy()
            v = self.tracker.v.copy()
            last = self.last_command_at
            scaling = self.program.speed_scaling
        if last is not None:
            self.loop.stats.input_age('command', time.monotonic() - last)
        sec, nanosec = divmod(self.get_clock().now().nanoseconds, 1_000_000_000)
        self.pub.publish(self.state_bytes(sec, nanosec, q, v))
        self._ticks += 1                     # after /joint_states: its stamp stays next to the motion
        if self._ticks % self._state_every == 0:
            self.scaling_msg.data = float(scaling)
            self.scaling_pub.publish(self.scaling_msg)

    def publish_diagnostics(self) -> None:
        if self.program.protective_stop:
            state, reason = TaskState.HOLDING, 'protective stop'
        elif not self.program.running:
            state, reason = TaskState.HOLDING, 'program not running'
        elif self.program.slider <= 0.0:
            state, reason = TaskState.HOLDING, 'robot paused'
        elif self.accepted == 0 and not self.last_refused:
            state, reason = TaskState.WAITING, 'no command yet: holding the start configuration'
        elif self.last_refused:
            state, reason = TaskState.HOLDING, f'last command refused: {self.last_reason}'
        else:
            state, reason = TaskState.RUNNING, ''
        values = {'accepted': self.accepted, 'rejected': self.rejected, 'last_rejected': self.last_reason,
                  'speed_scaling': self.program.speed_scaling, 'program_running': self.program.running,
                  'protective_stop': self.program.protective_stop, 'dropped': self.dropped,
                  'burst_rad': self.burst_rad, 'restarts': self.program.restarts}
        self.status.publish(TaskStatus(state, reason, None, self.rejected, values), loop=self.loop)


def main(args=None) -> int:
    return spin_node(URMock, args)


if __name__ == '__main__':
    raise SystemExit(main())
