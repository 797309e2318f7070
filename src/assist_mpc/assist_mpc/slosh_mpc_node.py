"""slosh_mpc: the sloshing-aware MPC (thesis §2.2) as a node - the task controller of the glass.

Subscribes  /assist/start                      std_msgs/Header (latched): task time 0
            /human/measured/right_hand/pose    PoseStamped: reference z = p.x − glass.start.x
            /human/measured/right_hand/twist   TwistStamped: hand velocity (reference_mode predicted)
            /glass/joint_states                JointState glass_x, slosh_theta
            /assist/stop                       std_msgs/Header (latched): stop (the glass brakes, state stopped)
Serves      ~/start                            std_srvs/Trigger: start the task now (publishes /assist/start)
            ~/resume                           std_srvs/Trigger: go on after /assist/stop
Publishes   /glass/force_command   WrenchStamped (force.x, N), at 1/dt (SETPOINT QoS)
            /assist/ee_target      PoseStamped world = glass.start + [x, 0, 0], identity (upright):
                                   x the glass estimate x̂ kept continuous (at most
                                   target_speed_mps, 2 v_max: the estimate may snap, the glass not)
            /assist/ee_twist       TwistStamped [x̂', 0, 0]
            /diagnostics           TaskStatus 'slosh_mpc' (state, reason, t, rejected_inputs,
                                   solver figures incl. solve_time_p99_ms) and 'slosh_mpc/loop'

The loop is :class:`assist_mpc.glass_loop.GlassLoop` in a :class:`ControlLoop` thread at 1/dt,
which reads its subscriptions itself at the start of each tick (the newest sample of each,
:mod:`assist_common.polled_subscriptions`; the executor serves ``~/start``, /assist/start and
the diagnostics timer):
a bad or stale input (reference, twist, glass state) holds the glass - it decelerates to
rest within its slosh limit, never faster (:mod:`assist_mpc.glass_brake`) -, a spill or the
time limit fails the task and brakes, the force is bounded by ``force_limit_n``. A reference
pose is refused when not finite, in another frame, with a non-unit quaternion, outside the
workspace (|p_i| ≤ ``workspace_half_m`` in world) or |x − glass.start.x| > ``x_limit_m``; a
reference twist faster than 3 m/s. Infeasible parameters stop the node at start (exit 2).
Node parameters (besides the scenario's): ``state_timeout_s``, ``settle_tol_m``,
``settle_time_s``, ``force_limit_n`` (default (M + m) g tan θ_max), ``x_limit_m``,
``workspace_half_m``, ``target_speed_mps``.
"""
from __future__ import annotations

import threading

import numpy as np
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState

from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, log_loop_stop
from assist_common.log_throttle import LogThrottle
from assist_common.node_main import spin_node
from assist_common.param_ranges import declare
from assist_common.polled_subscriptions import PolledSubscriptions
from assist_common.ros_msgs import (InputError, check_pose, check_twist, header, pose_stamped, read_joint_state,
                                    to_seconds, twist_stamped)
from assist_common.ros_params import declare_scenario
from assist_common.stop_listener import GraphStop
from assist_common.task_clock import TaskClock
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_loop import GlassLimits, GlassLoop, LoopConfig, default_force_limit
from assist_mpc.glass_settle import GlassSettle
from assist_mpc.slosh_mpc import MpcSettings, SloshMpc
from assist_mpc.spill_limits import from_params as spill_limits_from_params

HARDWARE_ID = 'glass'
#: Every input read newest-only (why: assist_common.qos.INPUT).
INPUTS = qos.INPUT


class SloshMpcNode(Node):
    def __init__(self) -> None:
        super().__init__('slosh_mpc')
        self._refusal_log = LogThrottle(1.0)   # refused inputs: one line per 1 s
        self.scenario = declare_scenario(self, 'glass')
        p = self.p = self.scenario.params
        self.model = CartPendulum.from_params(p)
        try:
            mpc = SloshMpc(self.model, MpcSettings.from_params(p, self.model))
        except ValueError as exc:
            raise SystemExit(f'[slosh_mpc] infeasible parameters: {exc}') from None
        state_timeout = declare(self, 'state_timeout_s', 0.2, 0.001, 10.0,
                                'a glass state older than this holds the glass, s')
        settle = GlassSettle(
            settle_tol_m=declare(self, 'settle_tol_m', 0.02, 1e-4, 1.0, 'done: |x - r| within, m'),
            settle_time_s=declare(self, 'settle_time_s', 1.0, 0.0, 30.0, 'done: settled for, s'))
        force_limit = declare(self, 'force_limit_n', round(default_force_limit(self.model), 4), 0.01, 1000.0,
                              'bound on the force command, N (default (M + m) g tan theta_max)')
        x_limit = declare(self, 'x_limit_m', 6.0, 0.1, 100.0,
                          'plausible |x| of the glass and of the reference from glass.start, m')
        workspace = declare(self, 'workspace_half_m', 3.0, 0.1, 100.0,
                            'plausible hand reference: every coordinate within +-this of the seat, m')
        target_speed = declare(self, 'target_speed_mps', round(2.0 * p.mpc.v_max, 4), 0.01, 10.0,
                               'the published ee_target moves at most this fast (2 v_max), m/s')
        self.core = GlassLoop(self.model, mpc, LoopConfig.from_params(p, state_timeout),
                              GlassLimits.from_model(self.model, p.mpc.v_max, force_abs_n=force_limit,
                                                     x_abs_m=x_limit, workspace_half_m=workspace,
                                                     target_speed_mps=target_speed), settle,
                              spill=spill_limits_from_params(p, self.model))
        spill = self.core.spill
        if spill is not None:
            self.get_logger().info(f'fill-level limits: a <= {spill.accel_mps2:.3f} m/s^2, v <= {spill.speed_mps:.3f} '
                                   f'm/s (spill angle {spill.theta_spill_rad:.3f} rad)')
            if not spill.feasible:
                self.get_logger().warning(f'infeasible: {spill.reason}')
        self.start_x = np.array(p.glass.start, float)
        self.lock = threading.Lock()
        self.clock_ = TaskClock(self)
        self.graph_stop = GraphStop(self)           # read by the tick: before the loop starts
        self.inputs = PolledSubscriptions(self)     # read by the control loop, not the executor
        self.inputs.create(PoseStamped, topics.measured('right_hand', 'pose'), self.on_pose, INPUTS)
        self.inputs.create(TwistStamped, topics.measured('right_hand', 'twist'), self.on_twist, INPUTS)
        self.inputs.create(JointState, topics.GLASS_JOINT_STATES, self.on_joints, INPUTS,
                           raw=True)   # 500 Hz, serialized: read_joint_state, no message object
        self.pub_force = self.create_publisher(WrenchStamped, topics.GLASS_FORCE, qos.SETPOINT)
        self.pub_target = self.create_publisher(PoseStamped, topics.EE_TARGET, qos.SETPOINT)
        self.pub_twist = self.create_publisher(TwistStamped, topics.EE_TWIST, qos.SETPOINT)
        self.status = StatusPublisher(self, HARDWARE_ID)
        self.create_timer(0.2, self.publish_diag)
        self.loop = ControlLoop(1.0 / p.dt, self.tick, 'slosh_mpc', on_error=log_loop_stop(self.get_logger()))
        self.get_logger().info(f'{self.scenario.name}: MPC N={p.mpc.horizon} M={p.mpc.control_horizon} '
                               f'dt={p.dt} s, reference {p.mpc.reference_mode}, |F| <= {force_limit:.3f} N')

    def stop(self) -> None:
        self.loop.stop()

    def _warn(self, text: str) -> None:
        self._refusal_log.emit(self.get_logger().warn, text)

    # ---- inputs (loop thread, from PolledSubscriptions.take_all: store only) -------------
    def on_pose(self, msg: PoseStamped) -> None:
        self._take(msg, check_pose, 'reference', 'reference', lambda stamp, pos, now: self.core.reference(
            stamp, float(pos[0] - self.start_x[0]), now, position=pos))

    def on_twist(self, msg: TwistStamped) -> None:
        self._take(msg, check_twist, 'twist', 'reference twist',
                   lambda stamp, v, now: self.core.reference_twist(stamp, float(v[0]), now))

    def _take(self, msg, check, stream: str, label: str, store) -> None:
        """Check ``msg`` with ``check`` and hand its vector to ``store(stamp, vector, now)``
        under the lock; a refusal, by the check (counted on ``stream``) or by the core's guard,
        is warned as ``'{label} rejected: why'``."""
        now = self.clock_.now()
        try:
            vec, _ = check(msg)
        except InputError as exc:
            with self.lock:
                self.core.reject(stream, str(exc))
            self._warn(f'{label} rejected: {exc}')
            return
        with self.lock:
            ok = store(to_seconds(msg.header.stamp), vec, now)
        if not ok:
            self._warn(f'{label} rejected: {self.core.guard.last_reject}')

    def on_joints(self, buf: bytes) -> None:
        now = self.clock_.now()
        try:
            m = read_joint_state(buf)
        except InputError as exc:
            with self.lock:
                self.core.reject('glass', str(exc))
            return self._warn(f'glass joint state rejected: {exc}')
        with self.lock:
            ok = self.core.glass_joint_state(m.stamp_s, m.names, m.positions, m.velocities, now)
        if not ok:
            self._warn(f'glass joint state rejected: {self.core.guard.last_reject}')

    # ---- control (loop thread) ------------------------------------------------------------
    def tick(self, dt: float) -> None:
        self.inputs.take_all()       # the inputs' callbacks, in this thread, before the step
        now = self.clock_.now()
        with self.lock:
            out = self.core.tick(now, self.clock_.t(now), self.graph_stop.reason)
            ages = self.core.ages(now)
        if out.force is None:
            return
        for name, age in ages.items():
            self.loop.stats.input_age(name, age)
        w = WrenchStamped(header=header(now))
        w.wrench.force.x = float(out.force)
        self.pub_force.publish(w)
        if out.target is not None:
            x, v = out.target
            self.pub_target.publish(pose_stamped(now, self.start_x + np.array([x, 0.0, 0.0])))
            self.pub_twist.publish(twist_stamped(now, [v, 0.0, 0.0]))

    def publish_diag(self) -> None:
        with self.lock:
            st = self.core.status()
        self.status.publish(st, loop=self.loop)


def main(args=None) -> int:
    return spin_node(SloshMpcNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
