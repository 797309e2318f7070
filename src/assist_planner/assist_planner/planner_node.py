"""The ROS shell both planner nodes share: parameters, the input guard, the task clock,
the control loop, the setpoints and /diagnostics.

What happens each tick is decided without ROS: :class:`~assist_planner.planner_run.PlannerRun`
(waiting / holding / running / done / failed and the step Δt), the guard's
:meth:`~assist_common.input_guard.InputGuard.hold_reason`, and the task's controller in
the subclass's :meth:`PlannerNode.advance`. This module only wires them:

- parameters: the scenario (``declare_scenario``) and the node's own, each with its range
  (:func:`assist_common.param_ranges.declare`): ``max_step_s``, ``input_box_m``,
  ``input_max_speed_mps``, ``input_jump_tol_m`` (:mod:`assist_planner.planner_inputs`),
  ``input_resume_after`` (good samples after a refusal before the tick runs again),
  ``status_rate_hz``;
- inputs: subscriptions (added by the subclass to :attr:`polled`, QoS :data:`INPUTS`: newest
  sample only) that the loop takes itself at the start of each tick
  (:mod:`assist_common.polled_subscriptions`: no executor wake-up per message); their
  callbacks only check and store the sample in the guard, in the loop thread before the
  step, so a refused sample holds the tick that takes it (the lock is shared with the
  executor's ``/assist/replan_from`` callback); the subclass's
  :meth:`read_inputs` gives the tick the obstacles predicted from their stamps to the tick
  time (``planner.predict_obstacles``, :mod:`assist_estimator.person_state`);
- the tick runs in a :class:`~assist_common.control_loop.ControlLoop` thread at
  ``planner.rate_hz``; Δt is measured on the node clock (so a replay under
  ``use_sim_time`` steps on bag time); every tick publishes /assist/ee_target (the
  current X) and /assist/ee_twist (u while running, zero otherwise: holding keeps the
  last target) with :data:`assist_common.qos.SETPOINT`;
- the graph stop (:class:`~assist_common.stop_listener.GraphStop`: ``/assist/stop``,
  ``~/resume``): while stopped the tick publishes the current X with u = 0 and the status
  ``stopped``; ``/assist/replan_from`` (:mod:`assist_common.replan_from`): the arm's tcp
  after ik_node re-seeded on it becomes X at the next tick, the plan goes on from there;
- an executor timer at ``status_rate_hz`` publishes the task status (fixed keys plus the
  subclass's values and, once done or failed, the run's metrics) and the loop timing
  (``<node>/loop``, :class:`~assist_common.diagnostics.StatusPublisher`: WARN when the rate
  falls below nominal; the task ``failed`` once the loop stopped on an exception) on
  /diagnostics, and the markers.
"""
from __future__ import annotations

import threading
from typing import Any

from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, log_loop_stop
from assist_common.log_throttle import LogThrottle
from assist_common.input_guard import InputGuard
from assist_common.param_ranges import declare
from assist_common.polled_subscriptions import PolledSubscriptions
from assist_common.replan_from import ReplanFrom
from assist_common.ros_msgs import WORLD, pose_stamped, to_seconds, twist_stamped, xyz
from assist_common.stop_listener import GraphStop
from assist_common.ros_params import declare_scenario
from assist_common.task_clock import TaskClock
from assist_common.task_status import TaskState, TaskStatus

from . import vec3
from .markers import path_markers
from .planner_inputs import Plausibility
from .planner_run import PlannerRun, Tick

IDENTITY = (0.0, 0.0, 0.0, 1.0)
MARKER_TICKS = 10000         # the path marker shows the last this many ticks (100 s at 100 Hz)


#: How the planners read the person: best effort, newest only (assist_common.qos.INPUT).
INPUTS = qos.INPUT


class PlannerNode(Node):
    """Subclasses set ``inputs`` (stream names whose age the loop reports) and
    ``marker_ns``, subscribe,
    implement :meth:`read_inputs`, :meth:`advance`, :meth:`metrics_of`, and call
    :meth:`start_loop` last."""

    inputs: tuple[str, ...] = ()
    marker_ns = 'plan'

    def __init__(self, name: str, task: str, hardware_id: str, streams_fn):
        super().__init__(name)
        self._refusal_log = LogThrottle(2.0)   # refused inputs: one line per 2 s
        self.scen = declare_scenario(self, task)
        p = self.p = self.scen.params
        self.max_step = declare(self, 'max_step_s', 0.1, 1e-4, 1.0, 'largest Euler step one tick may take, s')
        bounds = Plausibility(
            declare(self, 'input_box_m', 3.0, 0.1, 100.0, 'every input position within +-this of the origin, m'),
            declare(self, 'input_max_speed_mps', 2.0, 0.01, 100.0, 'fastest plausible motion of the person, m/s'),
            declare(self, 'input_jump_tol_m', 0.05, 0.0, 10.0, 'jump allowed on top of max speed * dt, m'))
        resume = declare(self, 'input_resume_after', 3, 1, 1000,
                         'good samples a stream must deliver after a refused one before the tick runs again')
        status_hz = declare(self, 'status_rate_hz', 10.0, 0.5, 100.0, '/diagnostics and markers rate, Hz')
        self.bounds = bounds
        self.guard = InputGuard(streams_fn(p, bounds), resume_after=resume)
        self.lock = threading.Lock()
        self.run = PlannerRun(p.time_limit_s, self.max_step, self.metrics_of)
        self.clock_ = TaskClock(self)
        self.polled = PolledSubscriptions(self)   # the person's streams, taken by the loop (subclasses)
        self.status = StatusPublisher(self, hardware_id)
        self.graph_stop = GraphStop(self)
        self.replan = ReplanFrom(self.clock_.now())
        self.create_subscription(PoseStamped, topics.REPLAN_FROM, self._on_replan, qos.LATCHED)
        self.x: vec3.Vec = vec3.ZERO     # the subclass sets X_0 before start_loop()
        self.u: vec3.Vec = vec3.ZERO
        self._status = TaskStatus(TaskState.WAITING, self.run.reason)
        self.pub_target = self.create_publisher(PoseStamped, topics.EE_TARGET, qos.SETPOINT)
        self.pub_twist = self.create_publisher(TwistStamped, topics.EE_TWIST, qos.SETPOINT)
        self.pub_markers = self.create_publisher(MarkerArray, topics.ASSIST_MARKERS, qos.STREAM)
        self.create_timer(1.0 / status_hz, self._report)
        self.loop: ControlLoop | None = None

    # --- hooks of the task ----------------------------------------------------------
    def read_inputs(self, now: float) -> Any:
        """Snapshot of the guard's values the step needs (called under the lock)."""
        raise NotImplementedError

    def advance(self, tick: Tick, inputs: Any) -> tuple[vec3.Vec, vec3.Vec]:
        """One running tick: record, maybe ``self.run.finish``, return (X⁺, u)."""
        raise NotImplementedError

    def metrics_of(self, logs) -> dict:
        raise NotImplementedError

    def status_values(self) -> dict:
        return {}

    def orientation(self):
        return IDENTITY

    # --- inputs ---------------------------------------------------------------------
    def accept(self, name: str, stamp: float, value, numbers=None, on_accept=None) -> bool:
        """Through the guard; ``on_accept(stamp, value)`` runs under the same lock when accepted."""
        now = self.clock_.now()
        with self.lock:
            ok = self.guard.accept(name, stamp, value, now, numbers)
            reason = self.guard.last_reject
            if ok and on_accept is not None:
                on_accept(stamp, value)
        if not ok:
            self._refusal_log.emit(self.get_logger().warning, f'refused {reason}')
        return ok

    def refuse(self, name: str, reason: str) -> None:
        with self.lock:
            self.guard.reject(name, reason)
        self._refusal_log.emit(self.get_logger().warning, f'refused {name}: {reason}')

    def _on_replan(self, msg: PoseStamped) -> None:
        why = (f"frame_id is '{msg.header.frame_id}', expected '{WORLD}'" if msg.header.frame_id != WORLD
               else None)
        with self.lock:
            why = why or self.replan.offer(to_seconds(msg.header.stamp), xyz(msg.pose.position))
        if why is not None:
            self.get_logger().info(f'{topics.REPLAN_FROM} ignored: {why}')

    # --- loop -----------------------------------------------------------------------
    def start_loop(self) -> None:
        self.loop = ControlLoop(self.p.planner.rate_hz, self._tick, self.get_name(),
                                on_error=log_loop_stop(self.get_logger()), autostart=False)
        self.loop.start()

    def stop(self) -> None:
        if self.loop is not None:
            self.loop.stop()

    def _tick(self, _steady_dt: float) -> None:
        self.polled.take_all()          # every pending sample through the guard, before the step
        now = self.clock_.now()
        with self.lock:
            hold = self.guard.hold_reason(now)
            inputs = self.read_inputs(now) if hold is None else None
            replan = self.replan.take()
        if replan is not None and not self.run.ended:
            self.get_logger().info(f're-planning from the arm at {replan.round(3).tolist()} '
                                   f'(was at {[round(c, 3) for c in self.x]})')
            self.x = vec3.as_vec(replan)
        tick = self.run.tick(now, self.clock_.t(now), hold, self.graph_stop.reason)
        u = vec3.ZERO
        if tick.running:
            for name in self.inputs:
                self.loop.stats.input_age(name, self.guard.age(name, now))
            x_new, u_new = self.advance(tick, inputs)
            if not (vec3.finite(x_new) and vec3.finite(u_new)):
                self.run.finish(TaskState.FAILED, f'non-finite step refused: X = {x_new}, u = {u_new}')
            elif not self.run.ended:
                self.x, u = x_new, u_new
        self.u = u
        self.pub_target.publish(pose_stamped(now, self.x, self.orientation()))
        self.pub_twist.publish(twist_stamped(now, u))
        values = self.status_values()
        if self.run.ended and self.run.metrics is not None:
            values.update(self.run.metrics)
        self._status = TaskStatus(self.run.state, self.run.reason, self.run.t, self.guard.rejected, values)

    # --- reporting (executor timer) -------------------------------------------------
    def _report(self) -> None:
        self.status.publish(self._status, loop=self.loop)
        xs = self.run.logs.get('x', [])
        path = xs[-MARKER_TICKS::5] + [self.x]          # bounded: an executor callback stays short
        self.pub_markers.publish(path_markers(self.clock_.now(), self.marker_ns, path, self.x))
