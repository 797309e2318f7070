"""hand_tracker: Kalman estimate of a measured hand, published at its own rate.

Subscribes (topic names are parameters, so the feeding planner's graph can use it):
  pose_topic   geometry_msgs/PoseStamped   default /human/measured/right_hand/pose
  twist_topic  geometry_msgs/TwistStamped  default /human/measured/right_hand/twist
               (only when kf.measure is position_velocity, H = I)
Publishes:
  estimate_topic  nav_msgs/Odometry  default /assist/hand_estimate, at rate_hz: the
                  estimate predicted to the publish time; frame_id world, child_frame_id
                  right_hand; pose/twist covariance = the filter's P blocks (orientation
                  is not estimated: identity, variance 1e6). Nothing is published
                  before the first sample or while the track is lost.
  /diagnostics    status tracking / predicting / lost (init before the first sample),
                  counts of accepted and rejected samples by reason.
Parameters: ``scenario`` (a transport scenario gives the kf.* defaults; any other
name — e.g. a feeding scenario — uses tremor_q0.1_r10's), ``kf.*`` (validated by the
transport KalmanParams model), rate_hz, stale_after_s, frame_id, child_frame_id.
"""
from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from pydantic import ValidationError
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

from assist_common.node_main import spin_node
from assist_common import qos
from assist_common.params.registry import SCENARIOS, load_scenario
from assist_common.params.transport import KalmanParams
from assist_common.ros_msgs import InputError, StampGuard, check_pose, check_twist, header, to_seconds
from assist_estimator.hand_kalman import HandKalman
from assist_estimator.sample_pairing import SamplePairer

DEFAULT_SCENARIO = 'tremor_q0.1_r10'
UNKNOWN_VAR = 1e6


def _frange(lo: float, hi: float, desc: str = '') -> ParameterDescriptor:
    return ParameterDescriptor(description=desc, floating_point_range=[
        FloatingPointRange(from_value=lo, to_value=hi, step=0.0)])


def odometry(stamp_s: float, frame: str, child: str, p, v, P) -> Odometry:
    msg = Odometry(header=header(stamp_s, frame), child_frame_id=child)
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = map(float, p)
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = map(float, v)
    for cov, block in ((msg.pose.covariance, P[:3, :3]), (msg.twist.covariance, P[3:, 3:])):
        c = np.diag([0, 0, 0, UNKNOWN_VAR, UNKNOWN_VAR, UNKNOWN_VAR]).astype(float)
        c[:3, :3] = block
        cov[:] = c.ravel().tolist()
    return msg


class HandTrackerNode(Node):
    def __init__(self) -> None:
        super().__init__('hand_tracker')
        name = self.declare_parameter('scenario', DEFAULT_SCENARIO, ParameterDescriptor(
            description='transport scenario for the kf.* defaults (others: ' + DEFAULT_SCENARIO + ')',
            read_only=True)).value
        base = name if name in SCENARIOS['transport'] else DEFAULT_SCENARIO
        kf0 = load_scenario('transport', base).params.kf
        big = 1e9
        values = {
            'q': self.declare_parameter('kf.q', kf0.q, _frange(0.0, big, 'process covariance per q_ref_dt_s')).value,
            'r': self.declare_parameter('kf.r', kf0.r, _frange(0.0, big, 'measurement covariance')).value,
            'p0': self.declare_parameter('kf.p0', kf0.p0, _frange(0.0, big, 'initial covariance')).value,
            'measure': self.declare_parameter('kf.measure', kf0.measure, ParameterDescriptor(
                description='position_velocity (H = I) or position')).value,
            'gate_sigma': self.declare_parameter('kf.gate_sigma', kf0.gate_sigma, _frange(1e-3, big)).value,
            'lost_after_s': self.declare_parameter('kf.lost_after_s', kf0.lost_after_s, _frange(1e-3, 3600.0)).value,
            'q_ref_dt_s': self.declare_parameter('kf.q_ref_dt_s', kf0.q_ref_dt_s, _frange(1e-4, 10.0)).value,
            'max_consecutive_rejections': self.declare_parameter(
                'kf.max_consecutive_rejections', kf0.max_consecutive_rejections,
                ParameterDescriptor(integer_range=[IntegerRange(from_value=1, to_value=1000, step=0)])).value,
        }
        try:
            self.params = KalmanParams(**values)
        except ValidationError as exc:
            raise SystemExit(f'[hand_tracker] bad kf.* parameters: {exc}') from None
        str_param = lambda k, v: self.declare_parameter(k, v).value
        self.pose_topic = str_param('pose_topic', '/human/measured/right_hand/pose')
        self.twist_topic = str_param('twist_topic', '/human/measured/right_hand/twist')
        self.estimate_topic = str_param('estimate_topic', '/assist/hand_estimate')
        self.frame = str_param('frame_id', 'world')
        self.child = str_param('child_frame_id', 'right_hand')
        rate = self.declare_parameter('rate_hz', 100.0, _frange(1.0, 2000.0, 'publish rate')).value
        stale = self.declare_parameter('stale_after_s', 0.5, _frange(1e-3, 60.0, 'older samples are rejected')).value
        diag_rate = self.declare_parameter('diagnostics_rate_hz', 5.0, _frange(0.1, 50.0)).value

        self.kf = HandKalman.from_params(self.params)
        self.use_twist = self.params.measure == 'position_velocity'
        self.pairer = SamplePairer(need_twist=self.use_twist)
        self.guard = StampGuard(stale)
        self.node_rejected = {'frame': 0, 'nonfinite': 0, 'stale': 0, 'future': 0, 'out_of_order': 0}
        self.published = 0
        self.create_subscription(PoseStamped, self.pose_topic, self.on_pose, qos.STREAM)
        if self.use_twist:
            self.create_subscription(TwistStamped, self.twist_topic, self.on_twist, qos.STREAM)
        self.pub = self.create_publisher(Odometry, self.estimate_topic, qos.STREAM)
        self.diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos.COMMAND)
        self.create_timer(1.0 / rate, self.publish_estimate)
        self.create_timer(1.0 / diag_rate, self.publish_diagnostics)
        self.get_logger().info(f'tracking {self.pose_topic} (H {"= I" if self.use_twist else "position only"}), '
                               f'q={self.params.q} r={self.params.r}, publishing {self.estimate_topic} at {rate} Hz')

    def now(self) -> float:
        return to_seconds(self.get_clock().now().to_msg())

    def _reject(self, reason: str, why: str) -> None:
        self.node_rejected[reason] = self.node_rejected.get(reason, 0) + 1
        self.get_logger().warning(f'sample rejected ({reason}): {why}', throttle_duration_sec=2.0)

    def on_pose(self, msg: PoseStamped) -> None:
        try:
            p, _ = check_pose(msg, self.frame, check_orientation=False)
        except InputError as exc:
            return self._reject('frame' if 'frame_id' in str(exc) else 'nonfinite', str(exc))
        stamp = to_seconds(msg.header.stamp)
        try:
            self.guard.check(stamp, self.now())
        except InputError as exc:
            text = str(exc)
            return self._reject('future' if 'future' in text else 'stale' if 'old' in text else
                                'out_of_order' if 'back' in text else 'nonfinite', text)
        self._fuse(self.pairer.add_pose(stamp, p))

    def on_twist(self, msg: TwistStamped) -> None:
        try:
            v, _ = check_twist(msg, self.frame)
        except InputError as exc:
            return self._reject('frame' if 'frame_id' in str(exc) else 'nonfinite', str(exc))
        self._fuse(self.pairer.add_twist(to_seconds(msg.header.stamp), v))

    def _fuse(self, samples) -> None:
        now = self.now()
        for t, p, v in samples:
            if self.use_twist and v is None:
                self._reject('nonfinite', f'no twist for the pose at {t:.3f}')
                continue
            out = self.kf.update(t, p, v, now=now)
            if not out.accepted:
                self.get_logger().warning(f'sample rejected by the filter ({out.reason}, '
                                          f'mahalanobis {out.mahalanobis:.1f})', throttle_duration_sec=2.0)

    def publish_estimate(self) -> None:
        if not self.kf.initialised:
            return
        now = self.now()
        est = self.kf.predict_to(now)
        if est.status == 'lost':
            return
        self.pub.publish(odometry(now, self.frame, self.child, est.position, est.velocity, est.covariance))
        self.published += 1

    def publish_diagnostics(self) -> None:
        now = self.now()
        status = self.kf.status(now)
        c = self.kf.counters
        rejected = {**self.node_rejected}
        for k, n in c.rejected.items():
            rejected[k] = rejected.get(k, 0) + n
        level = {'tracking': DiagnosticStatus.OK, 'predicting': DiagnosticStatus.WARN}.get(status, DiagnosticStatus.ERROR)
        kv = [('status', status), ('accepted', c.accepted), ('rejected', sum(rejected.values())),
              *((f'rejected_{k}', n) for k, n in rejected.items()),
              ('covariance_repairs', c.repaired), ('covariance_resets', c.resets),
              ('track_restarts', c.restarts), ('published', self.published)]
        st = DiagnosticStatus(level=level, name=self.get_name(), message=status, hardware_id='hand_tracker',
                              values=[KeyValue(key=k, value=str(v)) for k, v in kv])
        arr = DiagnosticArray(header=header(now, ''))
        arr.status = [st]
        self.diag.publish(arr)


def main(args=None) -> int:
    return spin_node(HandTrackerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
