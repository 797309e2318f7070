"""`assist sim dressing`: the dressing controller against the simulated arm's ground truth.

X_0 = A(0) + ring.start_offset; each step takes the axis ABCD of
``HumanSim.for_task('dressing', p).truth(t_k)`` and applies eq. 1.34 with Δt = ``p.dt``
while s < 1, or until time_limit_s. completion time = t_k at the first sample with s = 1.
The ring orientation (x axis along the tangent at T) is in the trace as quaternions.
"""
from __future__ import annotations

import numpy as np

from assist_common.results import SimResult
from human_sim.scene import HumanSim

from . import dressing_metrics, vec3
from .arm_axis import ArmAxis
from .dressing_controller import DressingConfig, DressingController
from .ring_orientation import ring_quaternions


def simulate(params) -> SimResult:
    p = params
    ctrl = DressingController(DressingConfig.from_params(p))
    human = HumanSim.for_task('dressing', p)
    dt = p.dt
    static = p.arm.shoulder_rate == 0.0
    pts0 = human.truth(0.0).paths['arm_axis']
    axis = ArmAxis.from_points(pts0)
    x = vec3.add(axis.A, vec3.as_vec(p.ring.start_offset))
    n_max = int(np.ceil(p.time_limit_s / dt)) + 1
    ts, xs, us, arms, tps, tans, ss = [], [], [], [], [], [], []
    for k in range(n_max):
        t = k * dt
        pts = pts0 if static else human.truth(t).paths['arm_axis']
        if not static:
            axis = ArmAxis.from_points(pts)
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
    tr['quat'] = ring_quaternions(tr['tangent'])
    metrics = dressing_metrics.compute(tr['t'], tr['ee'], tr['arm'], p, velocity=tr['u'])
    metrics['steps'] = len(ts) - 1
    return SimResult(metrics, tr)
