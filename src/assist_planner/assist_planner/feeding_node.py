"""feeding_planner: the feeding potential-field planner as a ROS 2 node (thin shell).

Starts on the latched /assist/start or its ``~/start`` service (:class:`TaskClock`).
Subscribes /human/measured/{head,right_hand,left_hand}/pose and the hands' /twist
(optional: the escape direction uses a fresh one), or /assist/hand_estimate
(nav_msgs/Odometry: position and twist) for the right hand when ``planner.use_tracker``.
Every sample goes through the input guard with plausibility bounds
(:mod:`assist_planner.planner_inputs`); a refused one holds the next ticks. Ticks at
``planner.rate_hz`` (:mod:`assist_planner.planner_node`): X⁺ = X + u Δt of eq. 1.22
(:class:`FeedingController`) while running; before the start X = path.start; holding
keeps the last X with zero twist and the reason on /diagnostics; done when ‖B − X‖ ≤ b,
then the status carries the feeding metrics (and ``escape_activations`` always).

Every accepted pose goes into the planner's person state (the same as `assist sim`'s,
:func:`~assist_planner.planner_inputs.feeding_person`): with ``planner.hand_filter: kalman``
the hands filtered with their velocities (a fresh twist fused with its pose), else the newest
pose with the hand's fresh twist; with ``planner.predict_obstacles`` (default) moved from
their stamp to the tick time (C + v τ); the head, which has no twist, as measured. The logs
behind the status metrics hold the obstacles as the planner used them. With
``planner.detour`` (ours, :mod:`assist_planner.feeding_controller`) a tick at which the goal
lies inside a hand's keep-out reports the state ``blocked`` with the reason (and
``blocked_s``) while the controller holds off the hand; it resumes by itself when B frees.
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry

from assist_common import topics
from assist_common.node_main import spin_node
from assist_common.ros_msgs import WORLD, InputError, check_pose, check_twist, to_seconds, xyz
from assist_common.task_status import TaskState

from . import feeding_metrics, vec3
from .feeding_controller import FeedingConfig, FeedingController
from .planner_inputs import FEEDING_PARTS, HANDS, feeding_obstacles, feeding_person, feeding_streams, twist_stream
from .planner_node import INPUTS, PlannerNode
from .planner_run import Tick


class FeedingPlanner(PlannerNode):
    marker_ns = 'feeding_plan'

    def __init__(self) -> None:
        super().__init__('feeding_planner', 'feeding', 'assist_planner/feeding', feeding_streams)
        p = self.p
        self.x = vec3.as_vec(p.path.start)
        self.ctrl = FeedingController(FeedingConfig.from_params(p))
        self.radii = {part: getattr(p.human, part).radius for part in FEEDING_PARTS}
        self.predict = p.planner.predict_obstacles
        self.state = feeding_person(p.planner, self.bounds)
        self.inputs = FEEDING_PARTS + tuple(twist_stream(h) for h in HANDS)
        for part in FEEDING_PARTS:
            if part == 'right_hand' and p.planner.use_tracker:
                self.polled.create(Odometry, topics.HAND_ESTIMATE, self._odom, INPUTS)
                continue
            self.polled.create(PoseStamped, topics.measured(part, 'pose'), self._pose_cb(part), INPUTS)
            if part in HANDS:
                self.polled.create(TwistStamped, topics.measured(part, 'twist'), self._twist_cb(part), INPUTS)
        self.start_loop()
        self.get_logger().info(f'feeding/{self.scen.name}: {p.planner.rate_hz} Hz, '
                               f'{"tracker" if p.planner.use_tracker else "measured"} right hand, '
                               f'obstacles {"predicted to the tick" if self.predict else "as measured"}')

    # --- inputs -------------------------------------------------------------------
    def _pose_cb(self, part: str):
        return self._checked_cb(part, check_pose)

    def _twist_cb(self, part: str):
        return self._checked_cb(twist_stream(part), check_twist)

    def _checked_cb(self, stream: str, check):
        """A callback that stores the vector ``check(msg)`` returns under ``stream`` at the
        message's stamp, or refuses the message with the check's reason."""
        def cb(msg) -> None:
            try:
                vec, _ = check(msg)
            except InputError as exc:
                self.refuse(stream, str(exc))
                return
            self.accept(stream, to_seconds(msg.header.stamp), vec3.as_vec(vec))
        return cb

    def _odom(self, msg: Odometry) -> None:
        if msg.header.frame_id != WORLD:
            self.refuse('right_hand', f"hand_estimate frame_id is '{msg.header.frame_id}', expected '{WORLD}'")
            return
        stamp = to_seconds(msg.header.stamp)
        if self.accept('right_hand', stamp, vec3.as_vec(xyz(msg.pose.pose.position))):
            self.accept(twist_stream('right_hand'), stamp, vec3.as_vec(xyz(msg.twist.twist.linear)))

    # --- tick (loop thread) -------------------------------------------------------
    def read_inputs(self, now: float):
        """The hands (with their fresh twists) and the head, predicted to ``now``."""
        g, state = self.guard, self.state
        for part in FEEDING_PARTS:
            v = g.fresh_value(twist_stream(part), now) if part in HANDS else None
            st = g.stamp(part)
            if state.stamp(part) is None or st > state.stamp(part):
                state.update(part, st, g.value(part), v)
            elif part in HANDS and not state.filtered:
                state.tracks[part].set_velocity(v)     # the raw view: the hand's twist while fresh
        return feeding_obstacles(state, now, self.radii)

    def advance(self, tick: Tick, obs):
        hands = [obs[h] for h in HANDS]
        head = obs['head']
        self.run.record(tick.t, x=self.x, u=self.u, right_hand=hands[0].center, left_hand=hands[1].center,
                        head=head.center)
        if self.ctrl.reached(self.x):
            self.run.finish(TaskState.DONE, 'goal B reached')
            return self.x, vec3.ZERO
        if tick.dt <= 0.0:           # the clock did not advance (use_sim_time): no step, same u
            return self.x, self.u
        x, u, info = self.ctrl.step(self.x, hands, head, tick.dt)
        if info.blocked:
            self.run.block(self.ctrl.block.reason(HANDS[self.ctrl.block.by]), tick.dt)
        return x, u

    def metrics_of(self, logs) -> dict:
        m = feeding_metrics.compute(logs['t'], logs['x'], logs['right_hand'], logs['left_hand'], self.p,
                                    head_xyz=logs['head'], escape_activations=self.ctrl.escape.activations,
                                    velocity=logs['u'])
        if self.ctrl.cfg.detour:
            m.update(self.ctrl.detour_metrics(HANDS))
        return m

    def status_values(self) -> dict:
        out = {'escape_activations': self.ctrl.escape.activations}
        if self.ctrl.cfg.detour:
            out.update(blocked_s=self.run.blocked_s, detour_plans=self.ctrl.plans)
        return out


def main(args=None) -> int:
    return spin_node(FeedingPlanner, args)


if __name__ == '__main__':
    raise SystemExit(main())
