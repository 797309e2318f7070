"""`assist sim feeding`: the feeding controller against the simulated person.

X_0 = path.start; each step k (t_k = k Δt, Δt = ``p.dt``) applies eq. 1.22 to the hands and
the head as the planner knows them:

- ``human.measurement.in_sim`` false (default, the thesis): the ground truth
  ``HumanSim.for_task('feeding', p).truth(t_k)``, positions and velocities;
- true: what human_sim would publish (:class:`human_sim.scene.MeasuredFeed`): the newest
  sample arrived by t_k (taken at ``rate_hz``, with ``noise_std_m``, losses, published
  ``latency_s`` after its stamp), with ``planner.predict_obstacles`` predicted from its
  stamp to t_k with its measured twist (:mod:`assist_planner.obstacle_prediction`), as the
  node does; with ``planner.hand_filter: kalman`` each hand's samples go through
  :class:`~assist_planner.hand_filter.HandFilter` first. Without a sample, or with one older than ``planner.input_timeout_s``, the
  step holds (X stays, u = 0), as the node's input guard does.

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
from .hand_filter import HandFilter
from .obstacle_prediction import predict_obstacle

HANDS = ('right_hand', 'left_hand')


def _obstacles(snap, predict_to: float | None, max_horizon_s: float, filters=None):
    """Hands (with their velocities) and head of a snapshot, predicted to ``predict_to``;
    with ``filters`` ({hand: HandFilter} fed with this snapshot) the hands as filtered."""
    hands = [Obstacle(vec3.as_vec(snap.position(n)), snap.radii[n], vec3.as_vec(snap.twists[n])) for n in HANDS]
    if filters is not None:
        hands = [Obstacle(pos, h.radius, vel) for h, (_, pos, vel) in
                 zip(hands, (filters[n].estimate() for n in HANDS))]
    head = Obstacle(vec3.as_vec(snap.position('head')), snap.radii['head'])
    if predict_to is not None:
        hands = [predict_obstacle(h, snap.t, predict_to, max_horizon_s) for h in hands]
        head = predict_obstacle(head, snap.t, predict_to, max_horizon_s)
    return hands, head


def simulate(params) -> SimResult:
    p = params
    ctrl = FeedingController(FeedingConfig.from_params(p))
    human = HumanSim.for_task('feeding', p)
    feed = MeasuredFeed(human) if p.human.measurement.in_sim else None
    timeout, predict = p.planner.input_timeout_s, p.planner.predict_obstacles
    latest = None
    filters = ({n: HandFilter(p.planner.hand_filter_q, p.planner.hand_filter_r, timeout) for n in HANDS}
               if feed is not None and p.planner.hand_filter == 'kalman' else None)
    dt = p.dt
    x = vec3.as_vec(p.path.start)
    n_max = int(np.ceil(p.time_limit_s / dt)) + 1
    ts, xs, us, rh, lh, esc, gam, held, seen_r, seen_l = [], [], [], [], [], [], [], [], [], []
    for k in range(n_max):
        t = k * dt
        snap = human.truth(t)
        if feed is None:             # the thesis: the truth, no age
            obs = _obstacles(snap, None, timeout)
            true_r, true_l = obs[0][0].center, obs[0][1].center
        else:                        # the newest sample arrived by t, as the node's guard has it
            got = feed.arrived(t)
            latest = got[-1] if got else latest
            if filters is not None:
                for sample in got:
                    for n in HANDS:
                        filters[n].update(sample.t, vec3.as_vec(sample.position(n)), vec3.as_vec(sample.twists[n]))
            fresh = latest is not None and t - latest.t <= timeout
            obs = _obstacles(latest, t if predict else None, timeout, filters) if fresh else None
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
