"""`assist sim feeding`: the feeding controller against the simulated person.

X_0 = path.start; each step k (t_k = k Δt, Δt = ``p.dt``) applies eq. 1.22 to the hands and
the head as the planner knows them:

- ``human.measurement.in_sim`` false (default, the thesis): the ground truth
  ``HumanSim.for_task('feeding', p).truth(t_k)``, positions and velocities;
- true: what human_sim would publish (:class:`human_sim.scene.MeasuredFeed`): the newest
  sample arrived by t_k (taken at ``rate_hz``, with ``noise_std_m``, losses, published
  ``latency_s`` after its stamp), through the planner's person state
  (:func:`~assist_planner.planner_inputs.feeding_person`: with ``planner.hand_filter: kalman``
  the hands filtered with their velocities, else as measured with their twist) and with
  ``planner.predict_obstacles`` predicted from its stamp to t_k, as the node does. Without a
  sample, or with one older than ``planner.input_timeout_s``, the step holds (X stays, u = 0),
  as the node's input guard does.

With ``planner.detour`` (ours) the metrics add ``blocked_s`` (time B lay inside a hand's
keep-out, :mod:`assist_planner.goal_block`), ``blocked_at_end`` (B still blocked when the run
ended: the controller's reason is then ``blocked_reason``), ``detour_s`` (time the field
followed a waypoint other than B) and ``detour_plans``.

The loop stops when ‖B − X‖ ≤ b (success) or t > time_limit_s. The completion time is
t_k at the first sample within b (the thesis's iteration count × Δt). The metrics are
always against the ground truth (``right_hand``/``left_hand`` in the trace are true; the
planner's view is ``right_hand_seen``/``left_hand_seen`` with in_sim). Deterministic.
"""
from __future__ import annotations

import numpy as np

from assist_common.results import SimResult
from human_sim.scene import HumanSim, MeasuredFeed

from . import feeding_metrics, vec3
from .feeding_controller import FeedingConfig, FeedingController, Obstacle
from .planner_inputs import FEEDING_PARTS, Plausibility, feeding_obstacles, feeding_person

HANDS = ('right_hand', 'left_hand')


def _truth_obstacles(snap):
    """Hands (with their velocities) and head of a true snapshot."""
    hands = [Obstacle(vec3.as_vec(snap.position(n)), snap.radii[n], vec3.as_vec(snap.twists[n])) for n in HANDS]
    return hands, Obstacle(vec3.as_vec(snap.position('head')), snap.radii['head'])


def simulate(params) -> SimResult:
    p = params
    ctrl = FeedingController(FeedingConfig.from_params(p))
    human = HumanSim.for_task('feeding', p)
    feed = MeasuredFeed(human) if p.human.measurement.in_sim else None
    timeout = p.planner.input_timeout_s
    latest = None
    state = feeding_person(p.planner, Plausibility())
    radii = {part: getattr(p.human, part).radius for part in FEEDING_PARTS}
    dt = p.dt
    x = vec3.as_vec(p.path.start)
    n_max = int(np.ceil(p.time_limit_s / dt)) + 1
    ts, xs, us, rh, lh, esc, gam, held, seen_r, seen_l = [], [], [], [], [], [], [], [], [], []
    for k in range(n_max):
        t = k * dt
        snap = human.truth(t)
        if feed is None:             # the thesis: the truth, no age
            obs = _truth_obstacles(snap)
            true_r, true_l = obs[0][0].center, obs[0][1].center
        else:                        # the newest sample arrived by t, as the node's guard has it
            got = feed.arrived(t)
            latest = got[-1] if got else latest
            for sample in got:
                for part in FEEDING_PARTS:
                    state.update(part, sample.t, sample.position(part),
                                 sample.twists[part] if part in HANDS else None)
            fresh = latest is not None and t - latest.t <= timeout
            if fresh:
                view = feeding_obstacles(state, t, radii)
                obs = ([view[n] for n in HANDS], view['head'])
            else:
                obs = None
            true_r, true_l = vec3.as_vec(snap.position('right_hand')), vec3.as_vec(snap.position('left_hand'))
            seen_r.append(obs[0][0].center if obs else (np.nan,) * 3)
            seen_l.append(obs[0][1].center if obs else (np.nan,) * 3)
        ts.append(t)
        xs.append(x)
        rh.append(true_r)
        lh.append(true_l)
        held.append(obs is None)
        if obs is None:              # holding: X stays, zero twist, no step of the escape timers
            us.append(vec3.ZERO)
            esc.append(False)
            gam.append(0.0)
            continue
        if ctrl.reached(x):
            us.append(vec3.ZERO)
            esc.append(False)
            gam.append(0.0)
            break
        x_new, u, info = ctrl.step(x, obs[0], obs[1], dt)
        us.append(u)
        esc.append(info.escaping)
        gam.append(info.gamma)
        x = x_new
    trace = {'t': np.array(ts), 'ee': np.array(xs), 'u': np.array(us), 'right_hand': np.array(rh),
             'left_hand': np.array(lh), 'escaping': np.array(esc), 'gamma': np.array(gam),
             'head': np.array(p.human.head.center, float), 'start': np.array(p.path.start, float),
             'goal': np.array(p.path.goal, float)}
    if feed is not None:
        trace.update(right_hand_seen=np.array(seen_r), left_hand_seen=np.array(seen_l), holding=np.array(held))
    metrics = feeding_metrics.compute(trace['t'], trace['ee'], trace['right_hand'], trace['left_hand'], p,
                                      escape_activations=ctrl.escape.activations, velocity=trace['u'])
    metrics['steps'] = len(ts) - 1
    if ctrl.cfg.detour:
        metrics.update(ctrl.detour_metrics(HANDS))
    return SimResult(metrics, trace)
