"""dressing_planner: the dressing potential-field planner as a ROS 2 node (thin shell).

Starts on the latched /assist/start or its ``~/start`` service (:class:`TaskClock`).
Subscribes /human/measured/arm_axis/path (nav_msgs/Path: A, B, C, D in world); a path in
another frame, with other than four points, non-finite or degenerate (zero-length
forearm or upper arm) is refused, and so is one outside the plausibility bounds
(:mod:`assist_planner.planner_inputs`); a refused one holds the next ticks. Ticks at
``planner.rate_hz`` (:mod:`assist_planner.planner_node`): X⁺ = X + u Δt of eq. 1.34
(:class:`DressingController`) while running; X_0 = arm.tip + ring.start_offset. The
target's orientation puts the ring's x axis along the arm tangent at T
(:mod:`ring_orientation`). Holding keeps the last target with zero twist and the reason on
/diagnostics; done when s = 1 (ring at the shoulder), then the status carries the
dressing metrics.

With ``planner.predict_obstacles`` (default) each tick uses the axis moved from its stamp
to the tick time with the velocity of the last two accepted samples
(:class:`~assist_planner.obstacle_prediction.AxisMotion`): the arm's motion fed forward.
The logs behind the status metrics hold the axis as the planner used it.
"""
from __future__ import annotations

import numpy as np
from nav_msgs.msg import Path

from assist_common import topics
from assist_common.node_main import spin_node
from assist_common.ros_msgs import WORLD, InputError, check_pose, to_seconds
from assist_common.task_status import TaskState

from . import dressing_metrics, vec3
from .arm_axis import ArmAxis
from .dressing_controller import DressingConfig, DressingController
from .obstacle_prediction import AxisMotion
from .planner_inputs import ARM_AXIS, dressing_streams
from .planner_node import INPUTS, PlannerNode
from .planner_run import Tick
from .ring_orientation import ring_rotation


class DressingPlanner(PlannerNode):
    marker_ns = 'dressing_plan'
    inputs = (ARM_AXIS,)

    def __init__(self) -> None:
        super().__init__('dressing_planner', 'dressing', 'assist_planner/dressing', dressing_streams)
        p = self.p
        self.ctrl = DressingController(DressingConfig.from_params(p))
        self.x = vec3.add(vec3.as_vec(p.arm.tip), vec3.as_vec(p.ring.start_offset))
        self.rot = ring_rotation((1.0, 0.0, 0.0))
        self.predict = p.planner.predict_obstacles
        self.motion = AxisMotion(p.planner.input_timeout_s, self.bounds.max_speed_mps)
        self.polled.create(Path, topics.measured(ARM_AXIS, 'path'), self._path, INPUTS)
        self.start_loop()
        self.get_logger().info(f'dressing/{self.scen.name}: {p.planner.rate_hz} Hz, arm axis '
                               f'{"predicted to the tick" if self.predict else "as measured"}')

    def _path(self, msg: Path) -> None:
        try:
            if msg.header.frame_id != WORLD:
                raise InputError(f"frame_id is '{msg.header.frame_id}', expected '{WORLD}'")
            if len(msg.poses) != 4:
                raise InputError(f'expected 4 points A, B, C, D, got {len(msg.poses)}')
            pts = np.array([check_pose(ps, check_orientation=False)[0] for ps in msg.poses])
            ArmAxis.from_points(pts)
        except (InputError, ValueError) as exc:
            self.refuse(ARM_AXIS, str(exc))
            return
        self.accept(ARM_AXIS, to_seconds(msg.header.stamp), pts, on_accept=self.motion.add)

    # --- tick (loop thread) -------------------------------------------------------
    def read_inputs(self, now: float):
        if self.predict:
            return self.motion.predicted(now, self.p.planner.input_timeout_s)
        return self.guard.value(ARM_AXIS)

    def advance(self, tick: Tick, pts):
        axis = ArmAxis.from_points(pts)
        u, info = self.ctrl.velocity(self.x, axis)
        self.rot = ring_rotation(info.closest.tangent, self.rot)
        self.run.record(tick.t, x=self.x, u=self.u, arm=pts)
        if self.ctrl.done(info):
            self.run.finish(TaskState.DONE, 'ring at the shoulder (s = 1)')
            return self.x, vec3.ZERO
        if tick.dt <= 0.0:           # the clock did not advance (use_sim_time): no step, same u
            return self.x, self.u
        return (self.x[0] + u[0] * tick.dt, self.x[1] + u[1] * tick.dt, self.x[2] + u[2] * tick.dt), u

    def orientation(self):
        return self.rot.as_quat()

    def metrics_of(self, logs) -> dict:
        return dressing_metrics.compute(logs['t'], logs['x'], np.array(logs['arm']), self.p,
                                        velocity=logs['u'], tol_m=1e-6)


def main(args=None) -> int:
    return spin_node(DressingPlanner, args)


if __name__ == '__main__':
    raise SystemExit(main())
