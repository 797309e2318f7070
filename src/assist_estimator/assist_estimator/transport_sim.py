"""`assist sim transport`: box co-transport by imitation, no ROS, deterministic.

The person is ``human_sim.scene.HumanSim.for_task('transport', params)``: ``truth(t)``
is the intended hand path, ``measured(k)`` sample k (t_k = k / sample_rate_hz) with
tremor, None in the dropout. The controller is the node's own loop,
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

from assist_common.results import SimResult
from assist_common.task_status import TaskState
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
    offset = np.asarray(p.box.offset, float)
    dt = p.dt
    path_end = sim.motion.path.duration   # for scoring only
    kalman = p.imitation.mode == 'kalman'
    kf = HandKalman.from_params(p.kf) if kalman else None
    loop = ImitationLoop(ImitationConfig.from_params(p, period_s=dt))
    n_steps = int(np.floor(p.time_limit_s / dt + 1e-9)) + 1
    T, EE, V, HT, HM, ST = [], [], [], [], [], []
    k = 0
    done_at = None
    for j in range(n_steps):
        t = j * dt
        new = None
        while m.sample_time(k) <= t + 1e-9:
            s = sim.measured(k)
            tk = m.sample_time(k)
            k += 1
            if s is None:
                continue
            pos, _ = s.poses['right_hand']
            vel = s.twists['right_hand']
            new = pos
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
        step = loop.tick(t, t)
        if step.position is None:
            continue                       # nothing to imitate yet: the arm has not moved
        if not kalman:
            status = 2 if step.state == TaskState.HOLDING else 1
        T.append(t)
        EE.append(step.position)
        V.append(step.velocity)
        HT.append(sim.truth(t).poses['right_hand'][0])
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
    if kalman:
        c = kf.counters
        metrics['samples_accepted'] = c.accepted
        metrics['samples_rejected'] = c.rejected_total
        metrics['covariance_repairs'] = c.repaired
    trace = {'t': t_arr, 'ee': ee, 'ee_velocity': np.array(V), 'hand_true': hand,
             'hand_measured': np.array(HM), 'status': np.array(ST), 'offset': offset,
             'dropout': np.array(drop if drop else (np.nan, np.nan))}
    return SimResult(metrics, trace)
