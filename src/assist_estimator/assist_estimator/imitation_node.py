"""imitation_controller: the end-effector imitates the hand across the box (thesis §2.1).

Waits for /assist/start (task time 0). Then, at imitation.rate_hz:
  mode kalman: from /assist/hand_estimate (nav_msgs/Odometry of hand_tracker), the
               hand extrapolated at constant velocity to now + lookahead_s;
  mode direct: from the measured hand (pose + twist), eqs. 2.1-2.4: the previous
               sample (one-step lag);
publishes /assist/ee_target (PoseStamped, world, position = hand + box.offset,
identity orientation) and /assist/ee_twist (TwistStamped, world). When the input is
older than imitation.input_timeout_s (the tracker stops publishing a lost track), not
finite, in the wrong frame or out of order, it holds the last target with zero
velocity (state holding, reason in message).
/diagnostics: DiagnosticStatus named imitation_controller with values state
(waiting, running, holding, done), t (task time, s), mode, holds, rejected; done when
the hand path has ended and the commanded position has settled (SettleDetector).
"""
from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from std_msgs.msg import Header

from assist_common.node_main import spin_node
from assist_common import qos
from assist_common.ros_msgs import (InputError, StampGuard, check_pose, check_twist, header, pose_stamped,
                                     to_seconds, twist_stamped, xyz)
from assist_common.ros_params import declare_scenario
from assist_estimator.imitation import DirectImitation, SettleDetector, TargetHold
from assist_estimator.sample_pairing import SamplePairer
from human_sim.transport_path import PiecewiseLinearPath


def _frange(lo: float, hi: float, desc: str = '') -> ParameterDescriptor:
    return ParameterDescriptor(description=desc, floating_point_range=[
        FloatingPointRange(from_value=lo, to_value=hi, step=0.0)])


class ImitationNode(Node):
    def __init__(self) -> None:
        super().__init__('imitation_controller')
        self.scenario = declare_scenario(self, 'transport')
        p = self.scenario.params
        sp = lambda k, v: self.declare_parameter(k, v).value
        self.frame = sp('frame_id', 'world')
        estimate_topic = sp('estimate_topic', '/assist/hand_estimate')
        pose_topic = sp('pose_topic', '/human/measured/right_hand/pose')
        twist_topic = sp('twist_topic', '/human/measured/right_hand/twist')
        self.lookahead = self.declare_parameter('lookahead_s', 0.0, _frange(0.0, 1.0, 'predict the hand this far ahead')).value
        diag_rate = self.declare_parameter('diagnostics_rate_hz', 5.0, _frange(0.1, 50.0)).value
        self.mode = p.imitation.mode
        self.offset = np.asarray(p.box.offset, float)
        self.hold = TargetHold(self.offset, p.imitation.input_timeout_s)
        path = PiecewiseLinearPath(np.array(p.hand.start, float), np.array(p.hand.legs, float), p.hand.speed)
        self.settle = SettleDetector(path.duration, p.imitation.settle_s, p.imitation.tolerance_final_m)
        self.guard = StampGuard(timeout_s=max(10.0, p.imitation.input_timeout_s))
        self.t0: float | None = None
        self.state, self.reason, self.t_task = 'waiting', 'waiting for /assist/start', 0.0
        self.holds = self.rejected = 0
        self.estimate: tuple[float, np.ndarray, np.ndarray] | None = None
        self.direct = DirectImitation(self.offset)
        self.pairer = SamplePairer(need_twist=True)
        self.last_sample_stamp: float | None = None
        self.create_subscription(Header, '/assist/start', self.on_start, qos.LATCHED)
        if self.mode == 'kalman':
            self.create_subscription(Odometry, estimate_topic, self.on_estimate, qos.STREAM)
        else:
            self.create_subscription(PoseStamped, pose_topic, self.on_pose, qos.STREAM)
            self.create_subscription(TwistStamped, twist_topic, self.on_twist, qos.STREAM)
        self.pub_target = self.create_publisher(PoseStamped, '/assist/ee_target', qos.COMMAND)
        self.pub_twist = self.create_publisher(TwistStamped, '/assist/ee_twist', qos.COMMAND)
        self.diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos.COMMAND)
        self.create_timer(1.0 / p.imitation.rate_hz, self.tick)
        self.create_timer(1.0 / diag_rate, self.publish_diagnostics)
        self.get_logger().info(f'{self.scenario.name}: mode {self.mode}, {p.imitation.rate_hz} Hz, '
                               f'offset {self.offset.tolist()}')

    def now(self) -> float:
        return to_seconds(self.get_clock().now().to_msg())

    def _reject(self, why: str) -> None:
        self.rejected += 1
        self.get_logger().warning(f'input rejected: {why}', throttle_duration_sec=2.0)

    def on_start(self, msg: Header) -> None:
        self.t0 = to_seconds(msg.stamp)

    def on_estimate(self, msg: Odometry) -> None:
        try:
            if msg.header.frame_id != self.frame:
                raise InputError(f"frame_id is '{msg.header.frame_id}', expected '{self.frame}'")
            p, v = xyz(msg.pose.pose.position), xyz(msg.twist.twist.linear)
            if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
                raise InputError('estimate not finite')
            stamp = to_seconds(msg.header.stamp)
            self.guard.check(stamp, self.now())
        except InputError as exc:
            return self._reject(str(exc))
        self.estimate = (stamp, p, v)

    def on_pose(self, msg: PoseStamped) -> None:
        try:
            p, _ = check_pose(msg, self.frame, check_orientation=False)
            stamp = to_seconds(msg.header.stamp)
            self.guard.check(stamp, self.now())
        except InputError as exc:
            return self._reject(str(exc))
        self._add(self.pairer.add_pose(stamp, p))

    def on_twist(self, msg: TwistStamped) -> None:
        try:
            v, _ = check_twist(msg, self.frame)
        except InputError as exc:
            return self._reject(str(exc))
        self._add(self.pairer.add_twist(to_seconds(msg.header.stamp), v))

    def _add(self, samples) -> None:
        for t, p, v in samples:
            self.direct.add_sample(t, p, v)
            self.last_sample_stamp = t

    def tick(self) -> None:
        now = self.now()
        if self.t0 is None or now < self.t0:
            self.state = 'waiting'
            return
        self.t_task = now - self.t0
        if self.mode == 'kalman':
            if self.estimate is None:
                cmd = self.hold.command(None, None, np.inf)
            else:
                stamp, p, v = self.estimate
                cmd = self.hold.command(p + v * (now + self.lookahead - stamp), v, now - stamp)
        else:
            h = self.direct.hand()
            age = now - self.last_sample_stamp if self.last_sample_stamp is not None else np.inf
            cmd = self.hold.command(h[0] if h else None, h[1] if h else None, age)
        if cmd is None:
            self.state, self.reason = 'waiting', 'no hand state yet'
            return
        self.pub_target.publish(pose_stamped(now, cmd.position, frame=self.frame))
        self.pub_twist.publish(twist_stamped(now, cmd.velocity, frame=self.frame))
        if cmd.holding:
            self.holds += 1
            if self.state != 'holding':
                self.get_logger().warning(f'holding: {cmd.reason}')
        if self.state == 'done':
            return
        if self.settle.add(self.t_task, cmd.position):
            self.state, self.reason = 'done', 'hand path ended and end-effector settled'
            self.get_logger().info(f'done at t = {self.t_task:.2f} s')
        else:
            self.state, self.reason = ('holding', cmd.reason) if cmd.holding else ('running', '')

    def publish_diagnostics(self) -> None:
        kv = [('state', self.state), ('t', f'{self.t_task:.3f}'), ('mode', self.mode),
              ('holds', self.holds), ('rejected', self.rejected)]
        st = DiagnosticStatus(level=DiagnosticStatus.WARN if self.state == 'holding' else DiagnosticStatus.OK,
                              name=self.get_name(), message=self.reason, hardware_id='imitation_controller',
                              values=[KeyValue(key=k, value=str(v)) for k, v in kv])
        arr = DiagnosticArray(header=header(self.now(), ''))
        arr.status = [st]
        self.diag.publish(arr)


def main(args=None) -> int:
    return spin_node(ImitationNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
