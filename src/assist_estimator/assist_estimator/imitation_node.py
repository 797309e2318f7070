"""imitation_controller: the end-effector imitates the hand across the box (thesis §2.1).

A task controller (thin shell over :class:`assist_estimator.imitation_loop.ImitationLoop`):

  task start   /assist/start (latched) or this node's ``~/start`` service (TaskClock)
  sub          mode kalman: /assist/hand_estimate (nav_msgs/Odometry of hand_tracker), and the
               measured pose for its stamps only (is the hand measured at all: imitation.blind);
               mode direct: the measured hand, /human/measured/right_hand/pose + /twist
  pub          /assist/ee_target (PoseStamped, world, position = hand + box.offset,
               identity orientation) and /assist/ee_twist (TwistStamped, world), SETPOINT QoS,
               at imitation.rate_hz from a ControlLoop thread once the task has started
  stop         /assist/stop (latched) and ``~/resume`` (:mod:`assist_common.stop_listener`):
               stopped, the last target is held with zero velocity (state ``stopped``)
  sub          /assist/replan_from (PoseStamped, latched): the arm's tcp after ik_node
               re-seeded on it; the target ramps from there to the hand
  /diagnostics TaskStatus 'imitation_controller': state waiting / running / holding / stopped / done /
               failed, reason, t, rejected_inputs, mode, holds (holding ticks), ramping,
               hand_moved, hand_travel_m, done_at_s, input_age_s; and
               'imitation_controller/loop' (loop timing, input age; WARN when the rate is low)

Holds (last target, zero velocity; reason on /diagnostics) when the input is missing,
older than imitation.input_timeout_s (the tracker publishes nothing for a lost track), in
the wrong frame, not finite, with a non-unit quaternion (the measured pose), out of order,
implausible (outside ±hand_box_half_m, faster than hand_max_speed_mps) — from the next
tick on, until resume_after good samples; after any hold (stale or restarted streams too,
in both modes) the target ramps back to the hand at ≤ resume_speed_mps.

When the task ends comes from the controller's own input and parameters, never from the
person's script: ``done`` once the hand (the estimate, or the measured samples in direct
mode) has moved more than min_travel_m, has then been still for imitation.settle_s and the
commanded position is still within imitation.tolerance_final_m (the window-mean test of
:mod:`assist_estimator.placement`); ``failed`` past time_limit_s. After either the node
holds the last target with zero velocity.

Node parameters (besides ``scenario`` and its dotted keys): frame_id, estimate_topic,
pose_topic, twist_topic, lookahead_s, hand_max_speed_mps, hand_jump_tol_m,
hand_box_half_m, resume_speed_mps, min_travel_m, diagnostics_rate_hz.
"""
from __future__ import annotations

import threading

from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node

from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, log_loop_stop
from assist_common.log_throttle import LogThrottle
from assist_common.node_main import spin_node
from assist_common.param_ranges import declare
from assist_common.polled_subscriptions import PolledSubscriptions
from assist_common.replan_from import ReplanFrom
from assist_common.ros_msgs import InputError, check_pose, pose_stamped, to_seconds, twist_stamped, xyz
from assist_common.ros_params import declare_scenario
from assist_common.stop_listener import GraphStop
from assist_common.task_clock import TaskClock
from assist_common.task_status import TaskState, TaskStatus
from assist_estimator.hand_limit_params import declare_hand_limits
from assist_estimator.imitation_loop import ESTIMATE, POSE, TWIST, ImitationConfig, ImitationLoop


class ImitationNode(Node):
    def __init__(self) -> None:
        super().__init__('imitation_controller')
        self._refusal_log = LogThrottle(2.0)   # refused inputs: one line per 2 s
        self.scenario = declare_scenario(self, 'transport')
        p = self.scenario.params
        self.frame = declare(self, 'frame_id', 'world', description='frame of inputs and outputs')
        estimate_topic = declare(self, 'estimate_topic', topics.HAND_ESTIMATE, description='kalman mode input')
        pose_topic = declare(self, 'pose_topic', topics.measured('right_hand', 'pose'), description='direct mode input')
        twist_topic = declare(self, 'twist_topic', topics.measured('right_hand', 'twist'),
                              description='direct mode input')
        lookahead_s = declare(self, 'lookahead_s', 0.0, 0.0, 1.0, 'kalman: predict the hand this far ahead, s')
        max_speed, jump_tol, box_half = declare_hand_limits(self)
        node_level = dict(
            lookahead_s=lookahead_s, hand_max_speed_mps=max_speed, hand_jump_tol_m=jump_tol, hand_box_half_m=box_half,
            resume_speed_mps=declare(self, 'resume_speed_mps', 0.3, 0.01, 5.0,
                                     'largest target speed when ramping back after a hold, m/s'),
            min_travel_m=declare(self, 'min_travel_m', 0.1, 0.0, 100.0,
                                 'the hand must have moved this far before the task can end, m'))
        diag_rate = declare(self, 'diagnostics_rate_hz', 5.0, 0.1, 50.0, 'status rate, Hz')
        try:
            self.core = ImitationLoop(ImitationConfig.from_params(p, **node_level))
        except ValueError as exc:
            raise SystemExit(f'[{self.get_name()}] {exc}') from None
        self.mode = p.imitation.mode
        self.lock = threading.Lock()
        self.step = None
        self.clock_ = TaskClock(self)
        self.status = StatusPublisher(self, 'imitation_controller')
        self.polled = PolledSubscriptions(self)     # taken by the loop at the start of its tick
        if self.mode == 'kalman':
            self.polled.create(Odometry, estimate_topic, self.on_estimate, qos.STREAM)
            # whether the hand is being measured at all (imitation.blind: the box's travel while it is not)
            self.polled.create(PoseStamped, pose_topic, self.on_measured, qos.STREAM)
        else:
            self.polled.create(PoseStamped, pose_topic, self.on_pose, qos.STREAM)
            self.polled.create(TwistStamped, twist_topic, self.on_twist, qos.STREAM)
        self.pub_target = self.create_publisher(PoseStamped, topics.EE_TARGET, qos.SETPOINT)
        self.pub_twist = self.create_publisher(TwistStamped, topics.EE_TWIST, qos.SETPOINT)
        self.graph_stop = GraphStop(self)
        self.replan = ReplanFrom(self.clock_.now())
        self.create_subscription(PoseStamped, topics.REPLAN_FROM, self._on_replan, qos.LATCHED)
        self.create_timer(1.0 / diag_rate, self.publish_diagnostics)
        self.loop = ControlLoop(p.imitation.rate_hz, self.tick, name='imitation',
                                on_error=log_loop_stop(self.get_logger()))
        self.get_logger().info(f'{self.scenario.name}: mode {self.mode}, {p.imitation.rate_hz} Hz, '
                               f'offset {list(p.box.offset)}')

    def stop(self) -> None:
        self.loop.stop()

    # -- inputs (loop thread, from PolledSubscriptions.take_all: check, store) -------
    def _input(self, stream: str, msg, accept) -> None:
        now = self.clock_.now()
        with self.lock:
            if msg.header.frame_id != self.frame:
                self.core.refuse(stream, f"frame_id is '{msg.header.frame_id}', expected '{self.frame}'")
                ok = False
            else:
                ok = accept(to_seconds(msg.header.stamp), now)
            why = self.core.guard.last_reject
        if not ok:
            self._refusal_log.emit(self.get_logger().warning, f'input refused: {why}')

    def on_estimate(self, msg: Odometry) -> None:
        p, v = xyz(msg.pose.pose.position), xyz(msg.twist.twist.linear)
        self._input(ESTIMATE, msg, lambda stamp, now: self.core.estimate(stamp, p, v, now))

    def on_measured(self, msg: PoseStamped) -> None:
        """Kalman mode: a hand sample was delivered (the tracker fuses it; here only its stamp)."""
        now = self.clock_.now()
        with self.lock:
            self.core.measured(to_seconds(msg.header.stamp), now)

    def on_pose(self, msg: PoseStamped) -> None:
        try:
            p, _ = check_pose(msg, frame=self.frame)     # frame, finite, unit quaternion
        except InputError as exc:
            with self.lock:
                self.core.refuse(POSE, str(exc))
            self._refusal_log.emit(self.get_logger().warning, f'input refused: {POSE}: {exc}')
            return
        self._input(POSE, msg, lambda stamp, now: self.core.pose(stamp, p, now))

    def on_twist(self, msg: TwistStamped) -> None:
        v = xyz(msg.twist.linear)
        self._input(TWIST, msg, lambda stamp, now: self.core.twist(stamp, v, now))

    def _on_replan(self, msg: PoseStamped) -> None:
        why = (f"frame_id is '{msg.header.frame_id}', expected '{self.frame}'"
               if msg.header.frame_id != self.frame else None)
        with self.lock:
            why = why or self.replan.offer(to_seconds(msg.header.stamp), xyz(msg.pose.position))
        if why is not None:
            self.get_logger().info(f'{topics.REPLAN_FROM} ignored: {why}')

    # -- loop thread ----------------------------------------------------------------
    def tick(self, dt: float) -> None:
        self.polled.take_all()
        now = self.clock_.now()
        with self.lock:
            before = self.core.state
            replan = self.replan.take()
            if replan is not None:
                self.core.replan_from(replan)
            step = self.core.tick(now, self.clock_.t(now), self.graph_stop.reason)
        self.step = step
        self.loop.stats.input_age(self.core.input_stream, step.input_age_s)
        if step.position is not None:
            self.pub_target.publish(pose_stamped(now, step.position, frame=self.frame))
            self.pub_twist.publish(twist_stamped(now, step.velocity, frame=self.frame))
        if step.state != before:
            log = self.get_logger()
            if step.state == TaskState.HOLDING:
                log.warning(f'holding: {step.reason}')
            elif step.state.terminal:
                (log.info if step.state == TaskState.DONE else log.error)(
                    f'{step.state.value} at t = {step.t:.2f} s: {step.reason}')
            else:
                log.info(f'{step.state.value}{": " + step.reason if step.reason else ""}')

    def publish_diagnostics(self) -> None:
        step = self.step
        if step is None:
            status = TaskStatus(TaskState.WAITING, 'waiting for the task start', None,
                                self.core.guard.rejected, {'mode': self.mode})
        else:
            with self.lock:
                status = self.core.task_status(step)
        self.status.publish(status, loop=self.loop)


def main(args=None) -> int:
    return spin_node(ImitationNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
