"""`assist sim transport`: box co-transport by imitation, no ROS, deterministic.

The person is ``human_sim.scene.HumanSim.for_task('transport', params)``'s measurement
model (sample k at t_k = k / sample_rate_hz with tremor, none in the dropout) on the hand of
a :class:`~human_sim.box_partner.BoxPartner` (``hand.partner``): ``scripted`` walks the
intended path whatever the robot does (the thesis's), ``coupled`` feels the box-to-hand error
of the previous step and slows when the box does not come along. Sample k is the partner's
hand at t_k (the path's point for a scripted partner, linear between the two steps around it
for a coupled one) plus the noise of ``HumanSim.measured``, so a scripted partner gives the
very same samples. The controller is the node's own loop,
:class:`~assist_estimator.imitation_loop.ImitationLoop`, ticking at t_j = j·dt: at each
step it takes every sample with t_k ≤ t_j, then commands the end-effector; as in the
thesis the manipulator's dynamics are not modelled, so ee(t_j) is the step-j command:

- ``imitation.mode: direct`` — eqs. 2.1-2.4, ee(k) = x(k-1) + o (one-step lag);
- ``imitation.mode: kalman`` — eqs. 2.15-2.16, ee = x̂(t_j) + o with x̂ the
  :class:`~assist_estimator.hand_kalman.HandKalman` estimate (posterior after a
  sample, prediction in a dropout), given to the loop as the tracker node would publish
  it; a lost track is refused (the loop holds).

Runs until the loop says done (the hand moved, came to rest and the command settled:
:mod:`~assist_estimator.placement`) or ``time_limit_s``; then scores with
:func:`~assist_estimator.transport_metrics.transport_metrics` against the true hand + o
(the metrics, unlike the controller, know the path). ``trace``: t, ee, ee_velocity,
hand_true, hand_measured (NaN where no new sample), status (0 init, 1 tracking,
2 predicting, 3 lost; direct: 1 fresh, 2 holding), dropout.
"""
from __future__ import annotations

import numpy as np

from assist_common.clamp import clamp
from assist_common.results import SimResult
from assist_common.task_status import TaskState
from human_sim.box_partner import BoxPartner
from human_sim.scene import HumanSim

from .hand_kalman import STATUSES, HandKalman
from .imitation_loop import ESTIMATE, ImitationConfig, ImitationLoop
from .transport_metrics import transport_metrics


def dropout_window(p) -> tuple[float, float] | None:
    """[t0, t1] of the dropout (task time, s), or None: from the first missing sample to
    the first sample after the gap (the step that still acts on pre-gap data)."""
    h = p.hand
    if not h.dropout_samples:
        return None
    return h.dropout_start_s, h.dropout_start_s + h.dropout_samples / h.sample_rate_hz


def simulate(p) -> SimResult:
    sim = HumanSim.for_task('transport', p)
    m = sim.measurement
    partner = BoxPartner.from_params(sim.motion.path, p.hand.partner)
    offset = np.asarray(p.box.offset, float)
    dt = p.dt
    # for scoring only: the script's end, or when a coupled partner last moved
    path_end = None if partner.coupled else sim.motion.path.duration
    kalman = p.imitation.mode == 'kalman'
    kf = HandKalman.from_params(p.kf) if kalman else None
    loop = ImitationLoop(ImitationConfig.from_params(p, period_s=dt))
    n_steps = int(np.floor(p.time_limit_s / dt + 1e-9)) + 1
    T, EE, V, HT, HM, ST = [], [], [], [], [], []
    k = 0
    done_at = None
    prev = (0.0, partner.position(), partner.velocity())
    for j in range(n_steps):
        t = j * dt
        partner.advance(t)
        now_hand = (t, partner.position(), partner.velocity())
        new = None
        while m.sample_time(k) <= t + 1e-9:
            tk = m.sample_time(k)
            dropped = m.dropped(k)
            k += 1
            if dropped:
                continue
            if partner.coupled:
                w = 0.0 if t <= prev[0] else clamp((tk - prev[0]) / (t - prev[0]), 0.0, 1.0)
                pos, vel = (1 - w) * prev[1] + w * now_hand[1], (1 - w) * prev[2] + w * now_hand[2]
            else:
                pos, vel = partner.path.position(tk), partner.path.velocity(tk)
            pos = pos + m.noise('right_hand/pose', k - 1)
            vel = vel + m.noise('right_hand/twist', k - 1)
            new = pos
            loop.measured(tk, now=t)
            if kalman:
                kf.update(tk, pos, vel)
            else:
                loop.pose(tk, pos, now=t)
                loop.twist(tk, vel, now=t)
        status = 0
        if kalman and kf.initialised:
            est = kf.predict_to(t)
            status = STATUSES.index(est.status)
            if est.status in ('tracking', 'predicting'):
                loop.estimate(t, est.position, est.velocity, now=t)
            else:
                loop.refuse(ESTIMATE, f'track {est.status}')
        prev = now_hand
        step = loop.tick(t, t)
        if step.position is None:
            continue                       # nothing to imitate yet: the arm has not moved
        partner.feel(t, step.position - (now_hand[1] + offset))
        if not kalman:
            status = 2 if step.state == TaskState.HOLDING else 1
        T.append(t)
        EE.append(step.position)
        V.append(step.velocity)
        HT.append(now_hand[1])
        HM.append(new if new is not None else np.full(3, np.nan))
        ST.append(status)
        if step.state.terminal:
            done_at = t if step.state == TaskState.DONE else None
            break
    t_arr, ee, hand = np.array(T), np.array(EE), np.array(HT)
    drop = dropout_window(p)
    metrics = transport_metrics(t_arr, ee, hand, offset, drop, grid_dt=dt, path_end_s=path_end,
                                settle_s=p.imitation.settle_s,
                                tolerance_final_m=p.imitation.tolerance_final_m,
                                tolerance_max_m=p.imitation.tolerance_max_m)
    metrics['mode'] = p.imitation.mode
    metrics['kf_q'], metrics['kf_r'] = p.kf.q, p.kf.r
    metrics['noise_std_m'] = p.hand.noise_std_m
    metrics['task_done_s'] = done_at
    metrics['partner'] = p.hand.partner.model
    metrics['partner_stops'] = partner.stops
    metrics['blind_ticks'] = loop.blind_ticks
    if kalman:
        c = kf.counters
        metrics['samples_accepted'] = c.accepted
        metrics['samples_rejected'] = c.rejected_total
        metrics['covariance_repairs'] = c.repaired
    trace = {'t': t_arr, 'ee': ee, 'ee_velocity': np.array(V), 'hand_true': hand,
             'hand_measured': np.array(HM), 'status': np.array(ST), 'offset': offset,
             'dropout': np.array(drop if drop else (np.nan, np.nan))}
    return SimResult(metrics, trace)
