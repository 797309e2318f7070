"""slosh_mpc: the sloshing-aware MPC (thesis §2.2) as a node.

Subscribes  /assist/start                      std_msgs/Header (latched): task time 0
            /human/measured/right_hand/pose    PoseStamped: reference z = p.x − glass.start.x
            /human/measured/right_hand/twist   TwistStamped: hand velocity (reference_mode predicted)
            /glass/joint_states                JointState glass_x, slosh_theta
Publishes   /glass/force_command   WrenchStamped (force.x, N), at 1/dt
            /assist/ee_target      PoseStamped world = glass.start + [x, 0, 0], identity (upright)
            /assist/ee_twist       TwistStamped [ẋ, 0, 0]
            /diagnostics           DiagnosticStatus 'slosh_mpc': state (waiting, running, holding,
                                   done, failed), t, solver statistics, rejected inputs
A NaN / wrong-frame / out-of-order reference is rejected and counted; with no valid reference
newer than mpc.input_timeout_s the glass is held: the safe decelerating input brings it to
rest (never towards old data). Infeasible parameters stop the node at start (exit 2).
"""
from __future__ import annotations

from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from assist_common.node_main import spin_node
from assist_common import qos
from assist_common.ros_msgs import (InputError, StampGuard, check_pose, check_twist, header,
                                     pose_stamped, to_seconds, twist_stamped)
from assist_common.ros_params import declare_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.slosh_mpc import MpcSettings, SloshMpc, reference_horizon
from assist_mpc.task_status import SettleDetector


def _rng(lo: float, hi: float, text: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=text,
                               floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)])


class SloshMpcNode(Node):
    def __init__(self) -> None:
        super().__init__('slosh_mpc')
        self.scenario = declare_scenario(self, 'glass')
        p = self.p = self.scenario.params
        self.model = CartPendulum.from_params(p)
        try:
            self.mpc = SloshMpc(self.model, MpcSettings.from_params(p, self.model))
        except ValueError as exc:
            raise SystemExit(f'[slosh_mpc] infeasible parameters: {exc}') from None
        self.state_timeout = self.declare_parameter('state_timeout_s', 0.2,
                                                    _rng(0.001, 10.0, 'glass state max age')).value
        self.settle = SettleDetector(
            settle_tol_m=self.declare_parameter('settle_tol_m', 0.02, _rng(1e-4, 1.0, 'done: |x - r|')).value,
            settle_time_s=self.declare_parameter('settle_time_s', 1.0, _rng(0.0, 30.0, 'done: hold time')).value)
        self.start_x = np.array(p.glass.start, float)
        self.t0: float | None = None
        self.ref: tuple[float, float] | None = None   # (z, stamp)
        self.ref_vel = 0.0
        self.ref_bad = ''
        self.guard = StampGuard(p.mpc.input_timeout_s)
        self.rejected = 0
        self.glass: tuple[np.ndarray, float] | None = None
        self.state = 'waiting'
        self.reason = 'waiting for /assist/start'
        self.solve_times: deque[float] = deque(maxlen=1000)
        self.last_step = None
        self.f_sent = 0.0
        self.ticks = 0
        self.create_subscription(Header, '/assist/start', self.on_start, qos.LATCHED)
        self.create_subscription(PoseStamped, '/human/measured/right_hand/pose', self.on_pose, qos.STREAM)
        self.create_subscription(TwistStamped, '/human/measured/right_hand/twist', self.on_twist, qos.STREAM)
        self.create_subscription(JointState, '/glass/joint_states', self.on_joints, qos.STREAM)
        self.pub_force = self.create_publisher(WrenchStamped, '/glass/force_command', qos.COMMAND)
        self.pub_target = self.create_publisher(PoseStamped, '/assist/ee_target', qos.COMMAND)
        self.pub_twist = self.create_publisher(TwistStamped, '/assist/ee_twist', qos.COMMAND)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_timer(p.dt, self.tick)
        self.create_timer(0.2, self.publish_diag)
        self.get_logger().info(f'{self.scenario.name}: MPC N={p.mpc.horizon} M={p.mpc.control_horizon} '
                               f'dt={p.dt} s, reference {p.mpc.reference_mode}')

    def _now(self) -> float:
        return to_seconds(self.get_clock().now().to_msg())

    # ---- inputs ---------------------------------------------------------------------------
    def on_start(self, msg: Header) -> None:
        self.t0 = to_seconds(msg.stamp)

    def _reject(self, what: str, exc: Exception) -> None:
        self.rejected += 1
        self.ref_bad = f'{what} rejected: {exc}'
        self.get_logger().warn(self.ref_bad, throttle_duration_sec=1.0)

    def on_pose(self, msg: PoseStamped) -> None:
        try:
            pos, _ = check_pose(msg)
            self.guard.check(to_seconds(msg.header.stamp), self._now())
        except InputError as exc:
            self._reject('reference', exc)
            if 'finite' in str(exc):
                self.ref = None          # a NaN sample invalidates the reference: hold
            return
        self.ref = (float(pos[0] - self.start_x[0]), to_seconds(msg.header.stamp))
        self.ref_bad = ''

    def on_twist(self, msg: TwistStamped) -> None:
        try:
            v, _ = check_twist(msg)
        except InputError as exc:
            self._reject('reference twist', exc)
            self.ref_vel = 0.0
            return
        self.ref_vel = float(v[0])

    def on_joints(self, msg: JointState) -> None:
        try:
            ix, it = msg.name.index('glass_x'), msg.name.index('slosh_theta')
            s = np.array([msg.position[ix], msg.velocity[ix], msg.position[it], msg.velocity[it]], float)
        except (ValueError, IndexError) as exc:
            self.rejected += 1
            self.get_logger().warn(f'glass joint state rejected: {exc}', throttle_duration_sec=1.0)
            return
        if not np.all(np.isfinite(s)):
            self.rejected += 1
            return
        self.glass = (s, to_seconds(msg.header.stamp))

    # ---- control --------------------------------------------------------------------------
    def tick(self) -> None:
        now = self._now()
        if self.t0 is None or now < self.t0:
            self.state, self.reason = 'waiting', 'waiting for task start'
            return
        t = now - self.t0
        if self.glass is None or now - self.glass[1] > self.state_timeout:
            self.state, self.reason = 'holding', 'no recent glass state'
            return
        # Delay compensation: the state was measured at its stamp; the force applied since
        # then is the last one sent. Propagate the nonlinear model to now, so the MPC plans
        # from the state its force will act on (the sim's ZOH assumption).
        age = min(max(now - self.glass[1], 0.0), self.state_timeout)
        s = self.model.rk4(self.glass[0], self.f_sent, age, max(1, int(age / 0.002) + 1)) if age > 0 else self.glass[0]
        fresh = self.ref is not None and now - self.ref[1] <= self.p.mpc.input_timeout_s
        if fresh:
            z, stamp = self.ref
            ref = reference_horizon(self.p.mpc.reference_mode, z, self.ref_vel, now - stamp,
                                    self.p.dt, self.p.mpc.horizon)
            out = self.mpc.step(s, ref)
            self.last_step = out
            if out.solve_time_s > 0:
                self.solve_times.append(out.solve_time_s)
            F = out.u
            status = self.settle.update(t, z, s[0], s[1], s[2])
        else:
            F = self.mpc.safe_input(s)
            self.mpc.u_prev = F
            status = 'holding'
            self.reason = self.ref_bad or ('no reference yet' if self.ref is None else 'reference is stale')
        measured_theta = abs(self.glass[0][2])  # spill is judged on the plant's state, not the prediction
        if measured_theta > self.model.theta_max:
            self.state, self.reason = 'failed', f'spilled: |theta| = {measured_theta:.3f} rad'
        elif self.state not in ('done', 'failed'):
            if t > self.p.time_limit_s:
                self.state, self.reason = 'failed', 'time limit'
            else:
                self.state = status
                if status != 'holding':
                    self.reason = ''
        w = WrenchStamped(header=header(now))
        w.wrench.force.x = float(F)
        self.f_sent = float(F)
        self.pub_force.publish(w)
        self.pub_target.publish(pose_stamped(now, self.start_x + np.array([s[0], 0.0, 0.0])))
        self.pub_twist.publish(twist_stamped(now, [s[1], 0.0, 0.0]))

    def publish_diag(self) -> None:
        now = self._now()
        st = DiagnosticStatus(name='slosh_mpc', hardware_id='glass', message=self.reason)
        st.level = {'failed': DiagnosticStatus.ERROR, 'holding': DiagnosticStatus.WARN}.get(
            self.state, DiagnosticStatus.OK)
        times = np.array(self.solve_times) if self.solve_times else np.zeros(1)
        ls = self.last_step
        vals = [('state', self.state), ('t', f'{(now - self.t0) if self.t0 is not None else 0.0:.3f}'),
                ('solve_time_ms', f'{(ls.solve_time_s if ls else 0.0) * 1e3:.4f}'),
                ('solve_time_p99_ms', f'{np.percentile(times, 99) * 1e3:.4f}'),
                ('iterations', str(ls.iterations if ls else 0)),
                ('solver_status', ls.status if ls else ''),
                ('fallbacks', str(self.mpc.fallbacks)), ('mpc_steps', str(self.mpc.steps)),
                ('rejected_inputs', str(self.rejected)),
                ('reference_mode', self.p.mpc.reference_mode)]
        if self.glass is not None:
            vals += [('x', f'{self.glass[0][0]:.4f}'), ('theta', f'{self.glass[0][2]:.4f}')]
        st.values = [KeyValue(key=k, value=str(v)) for k, v in vals]
        arr = DiagnosticArray(header=header(now, ''))
        arr.status = [st]
        self.pub_diag.publish(arr)


def main(args=None) -> int:
    return spin_node(SloshMpcNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
