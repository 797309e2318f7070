"""hand_tracker: Kalman estimate of a measured hand, published at its own rate (thin shell).

Subscribes (topic names are parameters, so the feeding planner's graph can use it):
  pose_topic   geometry_msgs/PoseStamped   default /human/measured/right_hand/pose
  twist_topic  geometry_msgs/TwistStamped  default /human/measured/right_hand/twist
               (only when kf.measure is position_velocity, H = I)
  /assist/start (TaskClock, no ~/start service: the tracker is not a task controller;
               only for the task time t in its status)
  A pose in another frame or with a non-unit quaternion is refused (content: the estimate
  is withheld until 3 good samples); an input older than stale_after_s is reported
  (holding, reason) while the prediction goes on being published until the track is lost.
Publishes:
  estimate_topic  nav_msgs/Odometry  default /assist/hand_estimate, at rate_hz from a
                  ControlLoop thread: the estimate predicted to the publish time; frame_id
                  world, child_frame_id right_hand; pose/twist covariance = the filter's P
                  blocks (orientation is not estimated: identity, variance 1e6). Nothing is
                  published before the first sample, while the track is lost, or while the
                  estimate is withheld after a refused sample.
  /diagnostics    TaskStatus 'hand_tracker' (waiting / running / holding - track lost,
                  estimate withheld, or input stale -, reason) with the
                  filter status (init / tracking / predicting / lost), accepted samples,
                  rejected_<reason> counts, covariance repairs/resets, track restarts,
                  published; and 'hand_tracker/loop' (loop timing, WARN when the rate is low).
The logic (input guard with plausibility bounds, pairing, filter, what to publish) is
:class:`assist_estimator.hand_tracking.HandTracker`.
Parameters: ``scenario`` (a transport scenario gives the kf.* defaults; any other
name — e.g. a feeding scenario — uses tremor_q0.1_r10's), ``kf.*`` (validated by the
transport KalmanParams model), rate_hz, stale_after_s, hand_max_speed_mps,
hand_jump_tol_m, hand_box_half_m, frame_id, child_frame_id, topic names.
"""
from __future__ import annotations

import threading

import numpy as np
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from pydantic import ValidationError
from rclpy.node import Node

from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, log_loop_stop
from assist_common.log_throttle import LogThrottle
from assist_common.node_main import spin_node
from assist_common.param_ranges import ParameterRefused, declare
from assist_common.polled_subscriptions import PolledSubscriptions
from assist_common.params.registry import SCENARIOS, load_scenario
from assist_common.params.transport import KalmanParams
from assist_common.ros_msgs import InputError, OrientationError, check_pose, header, to_seconds, xyz
from assist_common.task_clock import TaskClock
from assist_common.task_status import TaskState, TaskStatus
from assist_estimator.hand_kalman import HandKalman
from assist_estimator.hand_limit_params import declare_hand_limits
from assist_estimator.hand_tracking import POSE, TWIST, HandTracker, HandTrackerConfig

DEFAULT_SCENARIO = 'tremor_q0.1_r10'
UNKNOWN_VAR = 1e6
BIG = 1e9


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


def _bad_orientation(msg: PoseStamped) -> str | None:
    """Why the pose's quaternion is refused (not finite, not unit), or None. The position
    is left to the tracker's guard (its own reason codes)."""
    try:
        check_pose(msg, frame=msg.header.frame_id)
    except OrientationError as exc:
        return str(exc)
    except InputError:        # the position: the tracker's guard says why, with its own code
        pass
    return None


class HandTrackerNode(Node):
    def __init__(self) -> None:
        super().__init__('hand_tracker')
        self._refusal_log = LogThrottle(2.0)   # refused inputs: one line per 2 s
        self._filter_log = LogThrottle(2.0)
        name = declare(self, 'scenario', DEFAULT_SCENARIO,
                       description=f'transport scenario for the kf.* defaults (others: {DEFAULT_SCENARIO})')
        base = name if name in SCENARIOS['transport'] else DEFAULT_SCENARIO
        kf0 = load_scenario('transport', base).params.kf
        values = {
            'q': declare(self, 'kf.q', float(kf0.q), 0.0, BIG, 'process covariance per q_ref_dt_s'),
            'r': declare(self, 'kf.r', float(kf0.r), 0.0, BIG, 'measurement covariance'),
            'p0': declare(self, 'kf.p0', float(kf0.p0), 0.0, BIG, 'initial covariance'),
            'measure': declare(self, 'kf.measure', kf0.measure, description='position_velocity (H = I) or position'),
            'gate_sigma': declare(self, 'kf.gate_sigma', float(kf0.gate_sigma), 1e-3, BIG,
                                  'Mahalanobis gate, sigmas'),
            'lost_after_s': declare(self, 'kf.lost_after_s', float(kf0.lost_after_s), 1e-3, 3600.0,
                                    'no accepted sample for this long: track lost, s'),
            'q_ref_dt_s': declare(self, 'kf.q_ref_dt_s', float(kf0.q_ref_dt_s), 1e-4, 10.0,
                                  'time step Q refers to, s'),
            'max_consecutive_rejections': declare(self, 'kf.max_consecutive_rejections',
                                                  int(kf0.max_consecutive_rejections), 1, 1000,
                                                  'gated samples in a row that restart the track'),
        }
        try:
            self.params = KalmanParams(**values)
        except ValidationError as exc:
            e = exc.errors()[0]
            raise ParameterRefused(f"[hand_tracker] parameter kf.{'.'.join(map(str, e['loc']))}: "
                                   f"{e.get('input')!r} refused ({e['msg']})") from None
        self.pose_topic = declare(self, 'pose_topic', topics.measured('right_hand', 'pose'), description='input')
        self.twist_topic = declare(self, 'twist_topic', topics.measured('right_hand', 'twist'), description='input')
        self.estimate_topic = declare(self, 'estimate_topic', topics.HAND_ESTIMATE, description='output')
        self.frame = declare(self, 'frame_id', 'world', description='frame of inputs and output')
        self.child = declare(self, 'child_frame_id', 'right_hand', description='child frame of the output')
        rate = declare(self, 'rate_hz', 100.0, 1.0, 2000.0, 'publish rate, Hz')
        stale_after_s = declare(self, 'stale_after_s', 0.5, 1e-3, 60.0, 'older samples are refused, s')
        max_speed, jump_tol, box_half = declare_hand_limits(self)
        cfg = HandTrackerConfig(stale_after_s=stale_after_s, max_speed_mps=max_speed, jump_tol_m=jump_tol,
                                box_half_m=box_half)
        diag_rate = declare(self, 'diagnostics_rate_hz', 5.0, 0.1, 50.0, 'status rate, Hz')

        self.core = HandTracker(HandKalman.from_params(self.params), cfg)
        self.lock = threading.Lock()
        self.out = None
        self.published = 0
        self.last_stamp = -np.inf
        self.clock_ = TaskClock(self, service=False)
        self.status = StatusPublisher(self, 'hand_tracker')
        self.polled = PolledSubscriptions(self)     # taken (and fused) by the loop, oldest first
        self.polled.create(PoseStamped, self.pose_topic, self.on_pose, qos.STREAM)
        if self.core.use_twist:
            self.polled.create(TwistStamped, self.twist_topic, self.on_twist, qos.STREAM)
        self.pub = self.create_publisher(Odometry, self.estimate_topic, qos.STREAM)
        self.create_timer(1.0 / diag_rate, self.publish_diagnostics)
        self.loop = ControlLoop(rate, self.tick, name='hand_tracker', on_error=log_loop_stop(self.get_logger()))
        self.get_logger().info(f'tracking {self.pose_topic} (H {"= I" if self.core.use_twist else "position only"}), '
                               f'q={self.params.q} r={self.params.r}, publishing {self.estimate_topic} at {rate} Hz')

    def stop(self) -> None:
        self.loop.stop()

    def _warn_refused(self, ok: bool) -> None:
        if not ok:
            self._refusal_log.emit(self.get_logger().warning, f'sample refused: {self.core.last_refusal}')

    # -- inputs (loop thread, from PolledSubscriptions.take_all: store, fuse) ------
    def on_pose(self, msg: PoseStamped) -> None:
        now = self.clock_.now()
        with self.lock:
            n = sum(self.core.refused.values())
            outcomes = []
            if msg.header.frame_id != self.frame:
                self.core.refuse(POSE, 'frame', f"frame_id is '{msg.header.frame_id}', expected '{self.frame}'")
            elif (bad := _bad_orientation(msg)) is not None:
                self.core.refuse(POSE, 'orientation', bad)
            else:
                outcomes = self.core.add_pose(to_seconds(msg.header.stamp), xyz(msg.pose.position), now)
            refused = sum(self.core.refused.values()) > n
        self._warn_refused(not refused)
        for out in outcomes:
            if not out.accepted:
                self._filter_log.emit(self.get_logger().warning, f'sample rejected by the filter '
                                      f'({out.reason}, mahalanobis {out.mahalanobis:.1f})')

    def on_twist(self, msg: TwistStamped) -> None:
        now = self.clock_.now()
        with self.lock:
            n = sum(self.core.refused.values())
            if msg.header.frame_id != self.frame:
                self.core.refuse(TWIST, 'frame', f"frame_id is '{msg.header.frame_id}', expected '{self.frame}'")
            else:
                self.core.add_twist(to_seconds(msg.header.stamp), xyz(msg.twist.linear), now)
            refused = sum(self.core.refused.values()) > n
        self._warn_refused(not refused)

    # -- loop thread: predict and publish -------------------------------------------
    def tick(self, dt: float) -> None:
        self.polled.take_all()
        now = self.clock_.now()
        with self.lock:
            out = self.core.output(now)
            age = self.core.guard.age(POSE, now)
        self.out = out
        self.loop.stats.input_age('pose', age)
        if out.estimate is None or now <= self.last_stamp:   # (sim time: no repeated stamps)
            return
        e = out.estimate
        self.pub.publish(odometry(now, self.frame, self.child, e.position, e.velocity, e.covariance))
        self.last_stamp = now
        self.published += 1

    def publish_diagnostics(self) -> None:
        out = self.out
        t = self.clock_.t()
        if out is None:
            status = TaskStatus(TaskState.WAITING, 'starting', t)
        else:
            with self.lock:
                status = self.core.task_status(out, t, published=self.published)
        self.status.publish(status, loop=self.loop)


def main(args=None) -> int:
    return spin_node(HandTrackerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
