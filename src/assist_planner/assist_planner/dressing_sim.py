"""`assist sim dressing`: the dressing controller against the simulated arm.

X_0 = A(0) + ring.start_offset; each step k (t_k = k Δt, Δt = ``p.dt``) applies eq. 1.34 to
the arm axis ABCD as the planner knows it, while s < 1, or until time_limit_s:

- ``measurement.in_sim`` false (default, the thesis): the ground truth
  ``HumanSim.for_task('dressing', p).truth(t_k)``;
- true: what human_sim would publish (:class:`human_sim.scene.MeasuredFeed`: samples at
  ``rate_hz``, with ``noise_std_m``, losses, published ``latency_s`` after their stamp),
  every arrived sample fed to :class:`~assist_planner.obstacle_prediction.AxisMotion` as the
  node does, and with ``planner.predict_obstacles`` the newest one moved to t_k with the
  velocity of the last two. Without a sample, or with one older than
  ``planner.input_timeout_s``, the step holds (X stays, u = 0), as the node's guard does.

completion time = t_k at the first sample with s = 1. The metrics are always against the
true axis (``arm`` in the trace; the planner's view is ``arm_seen`` with in_sim). With
in_sim the planner stops at s = 1 on the axis it sees, so T on the true axis counts as at
the shoulder within :data:`SEEN_TOL_M` (as in the graph's metrics); on the truth, 1 µm.
The ring orientation (x axis along the tangent at T) is in the trace as quaternions.
"""
from __future__ import annotations

import numpy as np

from assist_common.results import SimResult
from human_sim.scene import HumanSim, MeasuredFeed

from . import dressing_metrics, vec3
from .arm_axis import ArmAxis
from .dressing_controller import DressingConfig, DressingController
from .obstacle_prediction import AxisMotion
from .planner_inputs import Plausibility
from .ring_orientation import ring_quaternions

#: [m] arc length of T from D that counts as s = 1 when the planner saw a measured axis:
#: the thesis's accuracy bound Δt γ_min at its Δt = 0.1 s (§1.4.4), the graph's tolerance.
SEEN_TOL_M = 1e-3


def simulate(params) -> SimResult:
    p = params
    ctrl = DressingController(DressingConfig.from_params(p))
    human = HumanSim.for_task('dressing', p)
    feed = MeasuredFeed(human) if p.measurement.in_sim else None
    timeout, predict = p.planner.input_timeout_s, p.planner.predict_obstacles
    motion = AxisMotion(timeout, Plausibility().max_speed_mps)
    dt = p.dt
    static = p.arm.shoulder_rate == 0.0
    pts0 = human.truth(0.0).paths['arm_axis']
    axis = ArmAxis.from_points(pts0)
    x = vec3.add(axis.A, vec3.as_vec(p.ring.start_offset))
    n_max = int(np.ceil(p.time_limit_s / dt)) + 1
    ts, xs, us, arms, tps, tans, ss, seen, held = [], [], [], [], [], [], [], [], []
    for k in range(n_max):
        t = k * dt
        pts = pts0 if static else human.truth(t).paths['arm_axis']
        if feed is None:             # the thesis: the truth, no age
            if not static:
                axis = ArmAxis.from_points(pts)
        else:                        # every sample arrived by t, as the node receives them
            for s in feed.arrived(t):
                motion.add(s.t, s.paths['arm_axis'])
            fresh = motion.stamp is not None and t - motion.stamp <= timeout
            view = (motion.predicted(t, timeout) if predict else motion.points) if fresh else None
            seen.append(view if view is not None else np.full_like(pts, np.nan))
            held.append(view is None)
            if view is None:         # holding: X stays, zero twist (T, tangent for the trace only)
                cl = ArmAxis.from_points(pts).closest(x)
                ts.append(t), xs.append(x), arms.append(pts), us.append(vec3.ZERO)
                tps.append(cl.point), tans.append(cl.tangent), ss.append(cl.arc_length / axis.length)
                continue
            axis = ArmAxis.from_points(view)
        x_new, u, info = ctrl.step(x, axis, dt)
        ts.append(t)
        xs.append(x)
        arms.append(pts)
        tps.append(info.closest.point)
        tans.append(info.closest.tangent)
        ss.append(info.s)
        if ctrl.done(info):
            us.append(vec3.ZERO)
            break
        us.append(u)
        x = x_new
    tr = {'t': np.array(ts), 'ee': np.array(xs), 'u': np.array(us), 'arm': np.array(arms),
          'T': np.array(tps), 'tangent': np.array(tans), 's': np.array(ss)}
    if feed is not None:
        tr.update(arm_seen=np.array(seen), holding=np.array(held))
    tr['quat'] = ring_quaternions(tr['tangent'])
    metrics = dressing_metrics.compute(tr['t'], tr['ee'], tr['arm'], p, velocity=tr['u'],
                                       **({} if feed is None else {'tol_m': SEEN_TOL_M}))
    metrics['steps'] = len(ts) - 1
    return SimResult(metrics, tr)
