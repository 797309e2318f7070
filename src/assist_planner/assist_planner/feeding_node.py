"""feeding_planner: the feeding potential-field planner as a ROS 2 node (thin shell).

Waits for /assist/start; subscribes /human/measured/{head,right_hand,left_hand}/pose
(+ /twist, optional, for the escape direction), or /assist/hand_estimate
(nav_msgs/Odometry) for the right hand when ``planner.use_tracker``; ticks at
``planner.rate_hz`` with Δt = measured time since the last tick (at most ``max_step_s``,
so a late tick never makes one big jump); publishes /assist/ee_target (PoseStamped,
world), /assist/ee_twist (TwistStamped), /assist/markers and the task status on
/diagnostics. Stale, non-finite or wrong-frame inputs: hold the last target, zero
twist, state ``holding`` with the reason. Before the start: target = path.start.
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from assist_common import qos
from assist_common.ros_msgs import InputError, check_pose, check_twist, pose_stamped, to_seconds, twist_stamped
from assist_common.ros_params import declare_scenario

from . import feeding_metrics, vec3
from .feeding_controller import FeedingConfig, FeedingController, Sphere
from .input_gate import InputGate, InputRejected
from .node_support import StatusPublisher, TaskClock, float_range, path_markers, run, tick_preamble

HANDS = ('right_hand', 'left_hand')


class FeedingPlanner(Node):
    def __init__(self) -> None:
        super().__init__('feeding_planner')
        self.scen = declare_scenario(self, 'feeding')
        p = self.p = self.scen.params
        self.max_step = self.declare_parameter(
            'max_step_s', 0.1, float_range(1e-4, 1.0, 'largest Euler step one tick may take, s')).value
        self.ctrl = FeedingController(FeedingConfig.from_params(p))
        self.gate = InputGate(('head',) + HANDS, p.planner.input_timeout_s)
        self.twists: dict[str, tuple] = {}
        self.clock_ = TaskClock(self)
        self.status = StatusPublisher(self, 'assist_planner/feeding')
        self.x = vec3.as_vec(p.path.start)
        self.u = vec3.ZERO
        self.state, self.reason = 'waiting', ''
        self.last_tick: float | None = None
        self.log_t, self.log_x, self.log_u, self.log_rh, self.log_lh, self.log_head = [], [], [], [], [], []
        self.metrics: dict | None = None
        self.ticks = 0
        for part in ('head',) + HANDS:
            if part == 'right_hand' and p.planner.use_tracker:
                self.create_subscription(Odometry, '/assist/hand_estimate', self._odom, qos.STREAM)
                continue
            self.create_subscription(PoseStamped, f'/human/measured/{part}/pose', self._pose_cb(part), qos.STREAM)
            if part != 'head':
                self.create_subscription(TwistStamped, f'/human/measured/{part}/twist', self._twist_cb(part),
                                         qos.STREAM)
        self.pub_target = self.create_publisher(PoseStamped, '/assist/ee_target', qos.COMMAND)
        self.pub_twist = self.create_publisher(TwistStamped, '/assist/ee_twist', qos.COMMAND)
        self.pub_markers = self.create_publisher(MarkerArray, '/assist/markers', qos.STREAM)
        self.create_timer(1.0 / p.planner.rate_hz, self.tick)
        self.get_logger().info(f'feeding/{self.scen.name}: {p.planner.rate_hz} Hz, '
                               f'{"tracker" if p.planner.use_tracker else "measured"} right hand')

    # --- inputs -------------------------------------------------------------------
    def _accept(self, name: str, stamp: float, value) -> None:
        try:
            self.gate.accept(name, stamp, value, self.clock_.now(), value)
        except InputRejected as exc:
            self.get_logger().warning(str(exc), throttle_duration_sec=2.0)

    def _pose_cb(self, part: str):
        def cb(msg: PoseStamped) -> None:
            try:
                pos, _ = check_pose(msg)
            except InputError as exc:
                self.gate.reject(f'{part}: {exc}')
                self.get_logger().warning(f'{part}: {exc}', throttle_duration_sec=2.0)
                return
            self._accept(part, to_seconds(msg.header.stamp), vec3.as_vec(pos))
        return cb

    def _twist_cb(self, part: str):
        def cb(msg: TwistStamped) -> None:
            try:
                v, _ = check_twist(msg)
            except InputError:
                return
            self.twists[part] = vec3.as_vec(v)
        return cb

    def _odom(self, msg: Odometry) -> None:
        pos = vec3.as_vec((msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z))
        vel = vec3.as_vec((msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z))
        if msg.header.frame_id != 'world':
            self.gate.reject(f"hand_estimate: frame_id is '{msg.header.frame_id}', expected 'world'")
            return
        if not (vec3.finite(pos) and vec3.finite(vel)):
            self.gate.reject('hand_estimate: not finite')
            return
        self._accept('right_hand', to_seconds(msg.header.stamp), pos)
        self.twists['right_hand'] = vel

    # --- tick ---------------------------------------------------------------------
    def tick(self) -> None:
        pre = tick_preamble(self)
        if pre is None:
            return
        now, t, dt = pre
        r = self.p.human
        hands = [Sphere(self.gate.values[h], getattr(r, h).radius, self.twists.get(h)) for h in HANDS]
        head = Sphere(self.gate.values['head'], r.head.radius)
        self._log(t, vec3.ZERO if not self.log_t else self.u, hands, head)
        if self.ctrl.reached(self.x):
            self._finish(now, t, 'done', 'goal B reached')
            return
        self.x, self.u, _ = self.ctrl.step(self.x, hands, head, dt) if dt > 0 else (self.x, vec3.ZERO, None)
        self.state, self.reason = 'running', ''
        self._publish(now, self.u, 'running', t, '')

    def _log(self, t, u, hands, head) -> None:
        self.log_t.append(t)
        self.log_x.append(self.x)
        self.log_u.append(u)
        self.log_rh.append(hands[0].center)
        self.log_lh.append(hands[1].center)
        self.log_head.append(head.center)

    def _finish(self, now: float, t: float, state: str, reason: str) -> None:
        self.state, self.reason = state, reason
        if self.log_t:
            self.metrics = feeding_metrics.compute(self.log_t, self.log_x, self.log_rh, self.log_lh, self.p,
                                                   head_xyz=self.log_head,
                                                   escape_activations=self.ctrl.escape.activations,
                                                   velocity=self.log_u)
        self.get_logger().info(f'{state}: {reason}; metrics {self.metrics}')
        self._publish(now, vec3.ZERO, state, t, reason)

    def _publish(self, now: float, u, state: str, t, message: str) -> None:
        self.pub_target.publish(pose_stamped(now, self.x))
        self.pub_twist.publish(twist_stamped(now, u))
        if self.ticks % max(1, int(self.p.planner.rate_hz / 10)) == 0 or state in ('done', 'failed'):
            extra = {'rejected_inputs': self.gate.rejected, 'escape_activations': self.ctrl.escape.activations}
            if self.metrics is not None and state in ('done', 'failed'):
                extra.update(self.metrics)
            self.status.publish(now, state, t, message, extra)
            self.pub_markers.publish(path_markers(now, 'feeding_plan', self.log_x[::5] + [self.x], self.x))


def main(args=None) -> int:
    return run(FeedingPlanner)


if __name__ == '__main__':
    raise SystemExit(main())
