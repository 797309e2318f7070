"""`assist sim dressing`: the dressing controller against the simulated arm.

X_0 = A(0) + ring.start_offset; each step k (t_k = k Δt, Δt = ``p.dt``) applies eq. 1.34 to
the arm axis ABCD as the planner knows it, while s < 1, or until time_limit_s:

- ``measurement.in_sim`` false (default, the thesis): the ground truth
  ``HumanSim.for_task('dressing', p).truth(t_k)``;
- true: what human_sim would publish (:class:`human_sim.scene.MeasuredFeed`: samples at
  ``rate_hz``, with ``noise_std_m``, losses, published ``latency_s`` after their stamp),
  every arrived sample fed to the planner's person state
  (:func:`~assist_planner.planner_inputs.person_state`: the axis points filtered with their
  velocities, or kept as measured, and predicted to t_k), as the node does. Without a
  sample, or with one older than ``planner.input_timeout_s``, the step holds (X stays,
  u = 0), as the node's guard does.

With ``planner.feed_forward_arm`` the arm's velocity at T is added (the person state's point
velocities; on the truth, the true axis differentiated in time); the end margin beyond the
shoulder uses the estimate's σ (0 on the truth: the thesis's s = 1).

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
from .planner_inputs import ARM_AXIS, Plausibility, person_state
from .ring_orientation import ring_quaternions

#: [m] arc length of T from D that counts as s = 1 when the planner saw a measured axis:
#: the thesis's accuracy bound Δt γ_min at its Δt = 0.1 s (§1.4.4), the graph's tolerance.
SEEN_TOL_M = 1e-3
#: [s] half step of the central difference that gives the true axis's velocity.
_H = 1e-4


def _true_velocity(human, t: float) -> np.ndarray:
    """(4, 3) velocities [m/s] of the true axis points at t (central difference)."""
    a = human.truth(t + _H).paths['arm_axis']
    b = human.truth(max(t - _H, 0.0)).paths['arm_axis']
    return (a - b) / (t + _H - max(t - _H, 0.0))


def simulate(params) -> SimResult:
    p = params
    ctrl = DressingController(DressingConfig.from_params(p))
    human = HumanSim.for_task('dressing', p)
    feed = MeasuredFeed(human) if p.measurement.in_sim else None
    timeout = p.planner.input_timeout_s
    state = person_state({ARM_AXIS: (4, 3)}, p.planner, p.measurement, Plausibility())
    ff = p.planner.feed_forward_arm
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
        vel, sigma, unc = None, 0.0, None
        if feed is None:             # the thesis: the truth, no age
            if not static:
                axis = ArmAxis.from_points(pts)
                vel = _true_velocity(human, t) if ff else None
        else:                        # every sample arrived by t, as the node receives them
            for smp in feed.arrived(t):
                state.update(ARM_AXIS, smp.t, smp.paths['arm_axis'])
            stamp = state.stamp(ARM_AXIS)
            fresh = stamp is not None and t - stamp <= timeout
            view = state.at(ARM_AXIS, t) if fresh else None
            seen.append(view[0] if view is not None else np.full_like(pts, np.nan))
            held.append(view is None)
            if view is None:         # holding: X stays, zero twist (T, tangent for the trace only)
                cl = ArmAxis.from_points(pts).closest(x)
                ts.append(t), xs.append(x), arms.append(pts), us.append(vec3.ZERO)
                tps.append(cl.point), tans.append(cl.tangent), ss.append(cl.arc_length / axis.length)
                continue
            axis = ArmAxis.from_points(view[0])
            std = state.position_std_m(ARM_AXIS, t)
            vel, sigma, unc = view[1], float(std[3]), (std, state.velocity_std_mps(ARM_AXIS))
        x_new, u, info = ctrl.step(x, axis, dt, vel, unc)
        ts.append(t)
        xs.append(x)
        arms.append(pts)
        tps.append(info.closest.point)
        tans.append(info.closest.tangent)
        ss.append(info.s)
        if ctrl.done(info, x, axis, sigma):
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
