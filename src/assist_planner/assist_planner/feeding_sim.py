"""`assist sim feeding`: the feeding controller against the simulated person's ground truth.

X_0 = path.start; each step takes the hand and head states of
``HumanSim.for_task('feeding', p).truth(t_k)`` and applies eq. 1.22 with Δt = ``p.dt``;
the loop stops when ‖B − X‖ ≤ b (success) or t > time_limit_s. The completion time is
t_k = k Δt at the first sample within b (the thesis's iteration count × Δt).
Deterministic (truth, no noise).
"""
from __future__ import annotations

import numpy as np

from assist_common.results import SimResult
from human_sim.scene import HumanSim

from . import feeding_metrics, vec3
from .feeding_controller import FeedingConfig, FeedingController, Obstacle


def simulate(params) -> SimResult:
    p = params
    ctrl = FeedingController(FeedingConfig.from_params(p))
    human = HumanSim.for_task('feeding', p)
    dt = p.dt
    x = vec3.as_vec(p.path.start)
    n_max = int(np.ceil(p.time_limit_s / dt)) + 1
    ts, xs, us, rh, lh, esc, gam = [], [], [], [], [], [], []
    for k in range(n_max):
        t = k * dt
        snap = human.truth(t)
        hands = [Obstacle(vec3.as_vec(snap.position(n)), snap.radii[n], vec3.as_vec(snap.twists[n]))
                 for n in ('right_hand', 'left_hand')]
        head = Obstacle(vec3.as_vec(snap.position('head')), snap.radii['head'])
        ts.append(t)
        xs.append(x)
        rh.append(hands[0].center)
        lh.append(hands[1].center)
        if ctrl.reached(x):
            us.append(vec3.ZERO)
            esc.append(False)
            gam.append(0.0)
            break
        x_new, u, info = ctrl.step(x, hands, head, dt)
        us.append(u)
        esc.append(info.escaping)
        gam.append(info.gamma)
        x = x_new
    trace = {'t': np.array(ts), 'ee': np.array(xs), 'u': np.array(us), 'right_hand': np.array(rh),
             'left_hand': np.array(lh), 'escaping': np.array(esc), 'gamma': np.array(gam),
             'head': np.array(p.human.head.center, float), 'start': np.array(p.path.start, float),
             'goal': np.array(p.path.goal, float)}
    metrics = feeding_metrics.compute(trace['t'], trace['ee'], trace['right_hand'], trace['left_hand'], p,
                                      escape_activations=ctrl.escape.activations, velocity=trace['u'])
    metrics['steps'] = len(ts) - 1
    return SimResult(metrics, trace)
