"""`assist sim transport`: box co-transport by imitation, no ROS, deterministic.

The person is ``human_sim.scene.HumanSim.for_task('transport', params)``: ``truth(t)``
is the intended hand path, ``measured(k)`` sample k (t_k = k / sample_rate_hz) with
tremor, None in the dropout. The controller runs at t_j = j·dt: at each step it takes
every sample with t_k ≤ t_j, then commands the end-effector; as in the thesis the
manipulator's dynamics are not modelled, so ee(t_j) is the step-j command:

- ``imitation.mode: direct`` — eqs. 2.1-2.4, ee(k) = x(k-1) + o (one-step lag);
- ``imitation.mode: kalman`` — eqs. 2.15-2.16, ee = x̂(t_j) + o with x̂ the
  :class:`~assist_estimator.hand_kalman.HandKalman` estimate (posterior after a
  sample, prediction in a dropout); held while the track is lost.

Runs until the :class:`~assist_estimator.imitation.SettleDetector` says done (the
path has ended and the command has stopped moving) or ``time_limit_s``; then scores
with :func:`~assist_estimator.transport_metrics.transport_metrics` against the true
hand + o. ``trace``: t, ee, ee_velocity, hand_true, hand_measured (NaN where no new
sample), status (0 init, 1 tracking, 2 predicting, 3 lost; direct: 1 fresh, 2 holding),
dropout.
"""
from __future__ import annotations

import numpy as np

from assist_common.results import SimResult
from human_sim.scene import HumanSim

from .hand_kalman import STATUSES, HandKalman
from .imitation import DirectImitation, SettleDetector, TargetHold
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
    path_end = sim.motion.path.duration
    kalman = p.imitation.mode == 'kalman'
    kf = HandKalman.from_params(p.kf) if kalman else None
    direct = None if kalman else DirectImitation(offset)
    hold = TargetHold(offset, p.imitation.input_timeout_s)
    settle = SettleDetector(path_end, p.imitation.settle_s, p.imitation.tolerance_final_m)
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
                direct.add_sample(tk, pos, vel)
        if kalman:
            if kf.initialised:
                est = kf.predict_to(t)
                cmd = hold.command(est.position, est.velocity, 0.0,
                                   usable=est.status in ('tracking', 'predicting'),
                                   reason=f'track {est.status}')
                status = STATUSES.index(est.status)
            else:
                cmd, status = None, 0
        else:
            tgt = direct.hand()
            age = t - direct.last_sample_time if tgt is not None else np.inf
            cmd = hold.command(tgt[0] if tgt else None, tgt[1] if tgt else None, age)
            status = 0 if cmd is None else (2 if cmd.holding else 1)
        if cmd is None:
            continue                       # nothing to imitate yet: the arm has not moved
        T.append(t)
        EE.append(cmd.position)
        V.append(cmd.velocity)
        HT.append(sim.truth(t).poses['right_hand'][0])
        HM.append(new if new is not None else np.full(3, np.nan))
        ST.append(status)
        if settle.add(t, cmd.position):
            done_at = t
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
