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

Every accepted axis goes into the planner's person state
(:func:`~assist_planner.planner_inputs.person_state`, the same as `assist sim`'s): with
``planner.filter_person`` the points filtered with their velocities, with
``planner.predict_obstacles`` predicted to the tick time; with ``planner.feed_forward_arm``
the arm's velocity at T is added to u, the ring corrects towards the estimated axis only by
what exceeds ``planner.confidence_sigma`` standard deviations of it, and the task ends once the
ring has passed the estimated shoulder by ``planner.end_margin_sigma`` standard deviations
(:class:`DressingController`). The logs behind the status metrics hold the axis as the
planner used it.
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
from .planner_inputs import ARM_AXIS, dressing_streams, person_state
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
        self.state = person_state({ARM_AXIS: (4, 3)}, p.planner, p.measurement, self.bounds)
        self.polled.create(Path, topics.measured(ARM_AXIS, 'path'), self._path, INPUTS)
        self.start_loop()
        pl = p.planner
        self.get_logger().info(f'dressing/{self.scen.name}: {pl.rate_hz} Hz, arm axis '
                               f'{"filtered" if pl.filter_person else "as measured"}, '
                               f'{"predicted to the tick" if pl.predict_obstacles else "at its stamp"}, '
                               f'arm velocity {"fed forward" if pl.feed_forward_arm else "not used"}')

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
        self.accept(ARM_AXIS, to_seconds(msg.header.stamp), pts,
                    on_accept=lambda stamp, value: self.state.update(ARM_AXIS, stamp, value))

    # --- tick (loop thread) -------------------------------------------------------
    def read_inputs(self, now: float):
        view = self.state.at(ARM_AXIS, now)
        if view is None:
            return None
        std = self.state.position_std_m(ARM_AXIS, now)
        return view[0], view[1], float(std[3]), (std, self.state.velocity_std_mps(ARM_AXIS))

    def advance(self, tick: Tick, inputs):
        pts, vel, sigma, uncertainty = inputs
        axis = ArmAxis.from_points(pts)
        u, info = self.ctrl.velocity(self.x, axis, vel, tick.dt, uncertainty)
        self.rot = ring_rotation(info.closest.tangent, self.rot)
        self.run.record(tick.t, x=self.x, u=self.u, arm=pts)
        if self.ctrl.done(info, self.x, axis, sigma):
            self.run.finish(TaskState.DONE, 'ring past the shoulder')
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
