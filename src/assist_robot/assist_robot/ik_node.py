"""ik_node: end-effector targets -> UR joint position commands (Pinocchio differential IK).

  sub /assist/ee_target   geometry_msgs/PoseStamped (world): the pose ``tcp`` should reach
  sub /assist/ee_twist    geometry_msgs/TwistStamped (world): feed-forward (optional)
  sub /joint_states       sensor_msgs/JointState (UR joint names)
  sub /speed_scaling_state_broadcaster/speed_scaling  std_msgs/Float64 (optional, best effort)
  sub /io_and_status_controller/robot_program_running std_msgs/Bool (optional, latched)
                          the UR driver's state (:mod:`assist_robot.driver_state`: slowed,
                          paused, program stopped, re-seeded after a restart); a driver
                          without them is said once at INFO and runs as at full speed
  sub /assist/stop        std_msgs/Header (latched) and srv ``~/resume`` (std_srvs/Trigger):
                          the graph stop (:mod:`assist_common.stop_listener`): hold, ``stopped``
  sub /human/measured/... the person parts of the task (whole-arm clearance); with
                          prediction also the pose parts' /twist
                          (every subscription best effort, newest sample only: INPUTS)
  pub /forward_position_controller/commands  std_msgs/Float64MultiArray, 6, UR order,
                          control rate, qos.COMMAND
  pub /robot_description  std_msgs/String (URDF), latched, once
  pub /assist/replan_from geometry_msgs/PoseStamped (world, latched): the tcp pose the command
                          was re-seeded at after the program ran again; the controllers plan
                          on from it (:mod:`assist_common.replan_from`)
  pub /robot/clearance    std_msgs/Float64: whole-arm clearance to the person, m: the
                          smallest since the previous message, at most CLEARANCE_HZ (100 Hz)
  pub /robot/markers      visualization_msgs/MarkerArray, 10 Hz
  pub /diagnostics        TaskStatus 'ik_node' (waiting / running / holding, reason, clearance,
                          errors), 'ik_node/loop' (loop timing, input ages) and, with
                          person_monitoring off, 'ik_node/person_monitoring' (WARN), 5 Hz

The loop is :class:`assist_robot.tracking.IKTracker` (holds, guards, output limits: see
there), ticked by a :class:`~assist_common.control_loop.ControlLoop` thread at
``robot.control_rate_hz``. The loop reads its subscriptions itself at the start of each tick
(:mod:`assist_common.polled_subscriptions`: no executor wake-up per message); their callbacks
hand the samples to the tracker under a lock, with the node clock read once at the start of
the tick as their receive time; the executor runs markers and diagnostics.
While holding it keeps commanding the last command (never jumps). A refused sample holds
the very next tick: callbacks and the tick share one lock, and the tick computes and
publishes its command under it, so no command computed before a refusal goes out after it.
Person poses are refused for a wrong frame, a non-finite position or a quaternion that is
not unit, whether or not the part's orientation is used. What the person is comes
only from ``/human/measured/...`` (sizes from the task's person model,
:func:`assist_robot.task_geometry.person_parts`). Where the task has
``planner.predict_obstacles`` (feeding, dressing; default true) the clearance is checked
against the person predicted from the samples' stamps to the tick time, as the planner
does (:mod:`assist_robot.person_motion`): the hands with their measured twists, the arm
axis with the velocity of successive samples. With ``robot.ssm.enabled`` (every task's
default) the step is bounded by speed and separation monitoring and the arm backs away
from a part that approaches faster than it can stop for (:mod:`assist_robot.separation`;
the pose parts' twists are then read whether or not the person is predicted); the
status says ``holding``, reason ``backing away from <part>``, and carries ``ssm``
(off / free / limited / backing_away), ``ssm_scale``, ``ssm_part``, ``backing_away_ticks`` and
``ssm_limited_ticks``.

Parameters (besides ``scenario`` and its keys): ``target_timeout_s``, ``person_timeout_s``,
``joint_states_timeout_s``, ``speed_scaling_timeout_s``, ``replan_tol_m``, ``gain``, ``max_twist_linear_mps``, ``max_twist_angular_radps``,
and ``person_monitoring``: ``required`` (default: hold without fresh data of every person
part the task lists) or ``off`` (bench test with nobody in the cell: no person streams, no
whole-arm clearance check; said at WARN at start and in every /diagnostics message).
"""
from __future__ import annotations

import math
import threading

import numpy as np
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64, Float64MultiArray, String
from visualization_msgs.msg import MarkerArray

from assist_common import qos, topics
from assist_common.cdr_view import float64_array_bytes
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, loop_stopped_reason, plain_status
from assist_common.log_throttle import LogThrottle
from assist_common.node_main import spin_node
from assist_common.param_ranges import ParameterRefused, declare
from assist_common.polled_subscriptions import PolledSubscriptions
from assist_common.ros_msgs import (WORLD, InputError, check_pose_values, check_twist_values, pose_stamped,
                                    read_joint_state, read_pose, read_twist, to_seconds)
from assist_common.ros_params import declare_task_and_scenario
from assist_common.stop_listener import GraphStop
from assist_common.task_clock import TaskClock
from assist_common.task_status import WARN, TaskState, TaskStatus
from assist_common.ur_joints import JOINT_NAMES
from assist_common.ur_models import driver_rate_hz, generation
from assist_robot.diff_ik import IKSettings
from assist_robot.kinematics import RobotModel, rotation_matrix
from assist_robot.robot_markers import arm_markers
from assist_robot.separation import SSMState
from assist_robot.task_geometry import person_parts
from assist_robot.tracking import (JOINTS, PERSON_MONITORING, TARGET, TWIST, IKTracker, person_twist,
                                   task_config)

#: Every input read newest-only (why: assist_common.qos.INPUT).
INPUTS = qos.INPUT

#: /robot/clearance is a monitoring stream: each message carries the smallest clearance of
#: the ticks since the previous one, so no minimum is lost at a fifth of the 500 Hz loop.
CLEARANCE_HZ = 100.0

#: After this long without a driver topic, say once that the driver has none [s].
DRIVER_TOPICS_AFTER_S = 5.0

MONITORING_OFF = ('person monitoring OFF: no person data used, whole-arm clearance NOT checked '
                  '(bench test only, nobody may be in the cell)')


def _yaml_off_is_off(node, name: str) -> None:
    """YAML 1.1 reads a bare ``off`` as false: ``-p person_monitoring:=off`` (or ``off`` in a
    params file) arrives as the bool False and means 'off'. Any other bool stays refused."""
    from rclpy.parameter import Parameter
    overrides = getattr(node, '_parameter_overrides', {})
    given = overrides.get(name)
    if given is not None and given.value is False:
        overrides[name] = Parameter(name, value='off')


class IKNode(Node):
    def __init__(self) -> None:
        super().__init__('ik_node')
        self._refusal_log = LogThrottle(1.0)   # refused inputs: one line per 1 s
        self.scenario = declare_task_and_scenario(self)
        p, task = self.scenario.params, self.scenario.task
        target_timeout = declare(self, 'target_timeout_s', 0.5, 0.01, 10.0,
                                 'hold when the newest valid target is older [s]')
        person_timeout = declare(self, 'person_timeout_s', 0.4, 0.01, 10.0,
                                 'hold when a person part was not measured for longer [s]')
        joints_timeout = declare(self, 'joint_states_timeout_s', 0.2, 0.005, 5.0,
                                 'hold when the newest valid /joint_states is older [s]')
        scaling_timeout = declare(self, 'speed_scaling_timeout_s', 0.5, 0.01, 10.0,
                                  'hold when the driver\'s speed scaling, once heard, is older [s]')
        replan_tol = declare(self, 'replan_tol_m', 0.02, 0.001, 0.5,
                             'after the program ran again: hold until a target is this close to the arm [m]')
        gain = declare(self, 'gain', 20.0, 0.1, 200.0, 'IK feedback gain K [1/s]')
        max_lin = declare(self, 'max_twist_linear_mps', 1.0, 0.0, 5.0,
                          'feed-forward twists faster than this are refused (hold) [m/s]')
        max_ang = declare(self, 'max_twist_angular_radps', 1.0, 0.0, 10.0,
                          'feed-forward twists turning faster are refused (hold) [rad/s]')
        _yaml_off_is_off(self, 'person_monitoring')
        self.monitoring = declare(self, 'person_monitoring', 'required', description=(
            'required: hold without fresh data of every person part of the task; off: bench '
            'test with nobody in the cell, no whole-arm clearance check'))
        if self.monitoring not in PERSON_MONITORING:
            raise ParameterRefused(f'[{self.get_name()}] parameter person_monitoring: '
                                   f'{self.monitoring!r} refused; expected one of {", ".join(PERSON_MONITORING)}')
        self.robot = RobotModel.for_task(task, p)
        r = p.robot
        parts = person_parts(task, p) if self.monitoring == 'required' else ()
        self.tracker = IKTracker(
            self.robot, IKSettings(gain=gain, position_only=r.ik_mode == 'position'),
            task_config(p, period_s=1.0 / r.control_rate_hz, target_timeout_s=target_timeout,
                        person_timeout_s=person_timeout, joint_states_timeout_s=joints_timeout,
                        max_twist_linear=max_lin, max_twist_angular=max_ang, person_monitoring=self.monitoring,
                        speed_scaling_timeout_s=scaling_timeout, replan_tol_m=replan_tol),
            parts)
        self.lock = threading.Lock()
        self.result = None
        self.min_clearance = math.inf
        self.holds = 0
        self.backing = 0
        self.ssm_limited = 0
        self._joint_index: tuple[list[str], list[int]] | None = None
        self._now = 0.0                  # node clock at the start of the tick [s]

        self.clock = TaskClock(self, service=False)
        self.graph_stop = GraphStop(self)
        self.replan_pub = self.create_publisher(PoseStamped, topics.REPLAN_FROM, qos.LATCHED)
        self.cmd_pub = self.create_publisher(Float64MultiArray, topics.JOINT_COMMANDS, qos.COMMAND)
        desc = self.create_publisher(String, topics.ROBOT_DESCRIPTION, qos.LATCHED)
        desc.publish(String(data=self.robot.urdf))
        self.clear_pub = self.create_publisher(Float64, topics.ROBOT_CLEARANCE, qos.STREAM)
        self.clear_msg = Float64()
        self._clear_every = max(1, round(r.control_rate_hz / CLEARANCE_HZ))
        self._clear_window = math.inf
        self._clear_ticks = 0
        self.marker_pub = self.create_publisher(MarkerArray, topics.ROBOT_MARKERS, qos.STREAM)
        self.status = StatusPublisher(self, self.robot.name)
        self.inputs = PolledSubscriptions(self)     # read by the control loop, not the executor
        # the pose, twist and joint streams taken serialized (raw) and read by ros_msgs.read_*
        self.inputs.create(PoseStamped, topics.EE_TARGET, self.on_target, INPUTS, raw=True)
        self.inputs.create(TwistStamped, topics.EE_TWIST, self.on_twist, INPUTS, raw=True)
        self.inputs.create(JointState, topics.JOINT_STATES, self.on_joints, INPUTS, raw=True)
        self.inputs.create(Float64, topics.SPEED_SCALING, self.on_speed_scaling, INPUTS)
        self.inputs.create(Bool, topics.PROGRAM_RUNNING, self.on_program_running, qos.LATCHED)
        for part in parts:
            if part.kind == 'pose':
                self.inputs.create(PoseStamped, topics.measured(part.name, 'pose'),
                                   self._on_person_pose(part.name, part.length > 0), INPUTS, raw=True)
            else:
                self.inputs.create(Path, topics.measured(part.name, 'path'),
                                   self._on_person_path(part.name), INPUTS)
        for name in self.tracker.twist_parts:
            self.inputs.create(TwistStamped, topics.measured(name, 'twist'),
                               self._on_person_twist(name), INPUTS, raw=True)
        self.create_timer(0.1, self.publish_markers)
        self.create_timer(0.2, self.publish_diagnostics)
        self._driver_said = self.create_timer(DRIVER_TOPICS_AFTER_S, self._say_driver_topics)
        self.get_logger().info(f'{task}/{self.scenario.name}: {r.model} ({generation(r.model)}, its driver '
                               f'at {driver_rate_hz(r.model):g} Hz) at {r.base_xyz}, '
                               f'{r.ik_mode} IK at {r.control_rate_hz:g} Hz, person: '
                               f'{", ".join(q.name for q in parts) or "nobody"}'
                               + (' (predicted to the tick)' if self.tracker.predict else '')
                               + (', speed and separation monitoring on' if self.tracker.ssm else ''))
        if self.monitoring == 'off':
            self.get_logger().warn(MONITORING_OFF)
        self.loop = ControlLoop(r.control_rate_hz, self.tick, 'ik_node',
                                on_error=self._loop_failed, autostart=False)
        self.loop.start()   # after self.loop is set: the tick reads self.loop.stats

    def stop(self) -> None:
        self.loop.stop()

    def _loop_failed(self, exc: BaseException) -> None:
        self.get_logger().error(f'{loop_stopped_reason(exc)}: commands stop')

    def now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _refused(self, what: str) -> None:
        self._refusal_log.emit(self.get_logger().warn,
                               f'{what} refused ({self.tracker.rejected}): {self.tracker.last_reject}')

    def _refuse(self, name: str, reason: str) -> None:
        with self.lock:
            self.tracker.refuse(name, reason)
        self._refused(name)

    # -- inputs (the control loop thread, from PolledSubscriptions.take_all) ------------
    def on_target(self, buf: bytes) -> None:
        try:
            m = read_pose(buf)
            pos, quat = check_pose_values(m.frame_id, m.values[:3], m.values[3:])
        except InputError as exc:
            return self._refuse(TARGET, str(exc))
        rot = rotation_matrix(quat)
        with self.lock:
            ok = self.tracker.set_target(pos, rot, m.stamp_s, self._now)
        if not ok:
            self._refused(TARGET)

    def on_twist(self, buf: bytes) -> None:
        try:
            m = read_twist(buf)
            v, w = check_twist_values(m.frame_id, m.values[:3], m.values[3:])
        except InputError as exc:
            return self._refuse(TWIST, str(exc))
        with self.lock:
            ok = self.tracker.set_twist(v, w, m.stamp_s, self._now)
        if not ok:
            self._refused(TWIST)

    def on_joints(self, buf: bytes) -> None:
        try:
            m = read_joint_state(buf)
        except InputError as exc:
            return self._refuse(JOINTS, str(exc))
        names, position = m.names, m.positions
        if self._joint_index is None or self._joint_index[0] != names:
            if len(position) != len(names):
                return self._refuse(JOINTS, f'{len(position)} positions for {len(names)} names')
            missing = [n for n in JOINT_NAMES if n not in names]
            if missing:
                return self._refuse(JOINTS, f'lacks {", ".join(missing)}')
            self._joint_index = (names, np.array([names.index(n) for n in JOINT_NAMES]))
        elif len(position) != len(names):
            return self._refuse(JOINTS, f'{len(position)} positions for {len(names)} names')
        q = position[self._joint_index[1]]   # a copy, UR order
        with self.lock:
            ok = self.tracker.set_joints(q, m.stamp_s, self._now)
        if not ok:
            self._refused(JOINTS)

    def on_speed_scaling(self, msg: Float64) -> None:
        with self.lock:
            first = not self.tracker.driver.heard_scaling
            ok = self.tracker.driver.set_speed_scaling(msg.data, self._now)
        if not ok:
            self._refusal_log.emit(self.get_logger().warn, f'speed scaling {msg.data!r} refused: '
                                                           f'{self.tracker.driver.guard.last_reject}')
        elif first:
            self.get_logger().info(f'following the driver\'s speed scaling ({topics.SPEED_SCALING})')

    def on_program_running(self, msg: Bool) -> None:
        with self.lock:
            before = self.tracker.driver.program_running
            self.tracker.driver.set_program_running(msg.data)
        if before != bool(msg.data) and msg.data:
            self.get_logger().info('robot program running'
                                   + (' (re-seeding from /joint_states)' if before is False else ''))
        elif before != bool(msg.data):
            self.get_logger().warn('robot program not running: holding, sending nothing')

    def _say_driver_topics(self) -> None:
        self._driver_said.cancel()
        drv = self.tracker.driver
        missing = [t for t, heard in ((topics.SPEED_SCALING, drv.heard_scaling),
                                      (topics.PROGRAM_RUNNING, drv.heard_program)) if not heard]
        if missing:
            self.get_logger().info(f'no {" or ".join(missing)} heard: a driver without them, '
                                   f'commands as at full speed with the program running')

    def _on_person_pose(self, part: str, oriented: bool):
        def cb(buf: bytes) -> None:
            try:       # every person pose: frame, finite, unit quaternion (used or not)
                m = read_pose(buf)
                pos, quat = check_pose_values(m.frame_id, m.values[:3], m.values[3:])
            except InputError as exc:
                return self._refuse(part, str(exc))
            rot = rotation_matrix(quat) if oriented else None
            with self.lock:
                ok = self.tracker.set_person(part, pos, m.stamp_s, self._now, rot)
            if not ok:
                self._refused(part)
        return cb

    def _on_person_twist(self, part: str):
        stream = person_twist(part)

        def cb(buf: bytes) -> None:
            try:
                m = read_twist(buf)
                v, _ = check_twist_values(m.frame_id, m.values[:3], m.values[3:])
            except InputError as exc:
                return self._refuse(stream, str(exc))
            with self.lock:
                ok = self.tracker.set_person_twist(part, v, m.stamp_s, self._now)
            if not ok:
                self._refused(stream)
        return cb

    def _on_person_path(self, part: str):
        def cb(msg: Path) -> None:
            if msg.header.frame_id != WORLD:
                return self._refuse(part, f"frame_id is '{msg.header.frame_id}', expected '{WORLD}'")
            pts = np.array([[q.pose.position.x, q.pose.position.y, q.pose.position.z] for q in msg.poses],
                           float).reshape(-1, 3)
            with self.lock:
                ok = self.tracker.set_person(part, pts, to_seconds(msg.header.stamp), self._now)
            if not ok:
                self._refused(part)
        return cb

    # -- control loop (ControlLoop thread) --------------------------------------------
    def tick(self, dt: float) -> None:
        now = self._now = self.now_s()   # the inputs' callbacks take it as their receive time
        self.inputs.take_all()       # the inputs' callbacks, in this thread, before the step
        stop = self.graph_stop.reason
        with self.lock:              # computed and published before any later refusal lands
            res = self.tracker.tick(now, dt, stop)
            ages = self.tracker.input_ages(now)
            if res.q_cmd is not None:
                self.cmd_pub.publish(float64_array_bytes(res.q_cmd))   # serialized (cdr_view)
        for name, age in ages.items():
            self.loop.stats.input_age(name, age)
        self.result = res
        if res.replan_from is not None:
            self.replan_pub.publish(pose_stamped(now, res.replan_from))
            self.get_logger().info(f're-seeded at the arm, tcp {np.round(res.replan_from, 3).tolist()}: '
                                   f'{topics.REPLAN_FROM} asks the controller to plan on from there')
        if res.q_cmd is None:
            return
        if res.state is TaskState.HOLDING:
            self.holds += 1
        if res.ssm is SSMState.BACKING_AWAY:
            self.backing += 1
        elif res.ssm is SSMState.LIMITED:
            self.ssm_limited += 1
        if res.clearance is not None and math.isfinite(res.clearance.distance):
            self.min_clearance = min(self.min_clearance, res.clearance.distance)
            self._clear_window = min(self._clear_window, res.clearance.distance)
            self._clear_ticks += 1
            if self._clear_ticks >= self._clear_every:
                self.clear_msg.data = self._clear_window
                self.clear_pub.publish(self.clear_msg)
                self._clear_window, self._clear_ticks = math.inf, 0

    # -- executor timers -----------------------------------------------------------------
    def publish_markers(self) -> None:
        res = self.result
        with self.lock:
            q = self.tracker.q_cmd if self.tracker.q_cmd is not None else self.tracker.guard.value(JOINTS)
            if q is None:
                return
            pts = self.robot.capsule_points(q)
        self.marker_pub.publish(arm_markers(pts, self.robot.link_radius, self.tracker.cfg.tool_radius_m,
                                            self.now_s(), res is not None and res.state is TaskState.HOLDING))

    def publish_diagnostics(self) -> None:
        res = self.result
        if res is None:
            state, reason = TaskState.WAITING, 'starting'
        else:
            state, reason = res.state, res.reason
        c = res.clearance.distance if res is not None and res.clearance is not None else math.inf
        with self.lock:
            rejected, last = self.tracker.rejected, self.tracker.last_reject
            limited = self.tracker.limiter.limited
        values = {
            'person_monitoring': self.monitoring,
            'person_predicted': self.tracker.predict,
            'clearance_m': c, 'min_clearance_m': self.min_clearance,
            'pos_error_m': res.pos_error if res else math.nan,
            'rot_error_rad': res.rot_error if res else math.nan,
            'manipulability': res.manipulability if res else math.nan,
            'damping': res.damping if res else 0.0,
            'holding_ticks': self.holds, 'step_limited_ticks': limited, 'last_rejected': last,
            'ssm': res.ssm.value if res else 'off', 'ssm_scale': res.ssm_scale if res else 1.0,
            'ssm_part': res.ssm_part if res else '', 'backing_away_ticks': self.backing,
            'ssm_limited_ticks': self.ssm_limited,
            'speed_scaling': res.speed_scaling if res else 1.0,
            'program_running': self.tracker.driver.program_running,
            'program_restarts': self.tracker.driver.restarts,
        }
        now = self.now_s()
        more = []
        if self.monitoring == 'off':
            more.append(plain_status(f'{self.get_name()}/person_monitoring', self.robot.name, WARN,
                                     MONITORING_OFF, {'person_monitoring': 'off'}))
        self.status.publish(TaskStatus(state, reason, self.clock.t(now), rejected, values), more, loop=self.loop)


def main(args=None) -> int:
    return spin_node(IKNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
