"""`assist sim glass`: the MPC against the nonlinear plant, no ROS, deterministic.

Loop, every MPC step k (t_k = k Δt, Δt = ``dt``):
1. take the latest measurement of the user's hand (human_sim's measured samples at
   ``reference.rate_hz``, x relative to ``glass.start``) — held between samples;
2. build the reference over the horizon (``mpc.reference_mode``: ``hold`` or ``predicted``
   from the measured hand velocity); with ``mpc.limits: fill_level`` it is slowed to what
   the glass may follow (:mod:`assist_mpc.spill_limits`, :mod:`assist_mpc.reference_governor`)
   and the run says at its start whether the move fits the time limit that way
   (``infeasible``, ``infeasible_reason``);
3. solve the MPC from the plant state, apply F for Δt (zero-order hold);
4. integrate the nonlinear plant (eqs. 2.44–2.45) with ``plant_substeps`` RK4 steps,
   recording every sub-step so the spill and speed limits are checked on the real dynamics.

Metrics (:func:`assist_mpc.metrics.glass_metrics`): errors against the *true* reference at
the MPC samples (so E_cum = Σe² counts one sample per MPC step, as the thesis does); θ and
speed maxima on the plant's sub-steps.
"""
from __future__ import annotations

import numpy as np

from assist_common.results import SimResult
from human_sim.glass_reference import GlassReference
from human_sim.scene import HumanSim

from .cart_pendulum import CartPendulum
from .metrics import glass_metrics
from .reference_governor import ReferenceGovernor
from .slosh_mpc import MpcSettings, SloshMpc, reference_horizon
from . import spill_limits


def simulate(params, *, osqp_settings: dict | None = None) -> SimResult:
    """Run one glass scenario; ``params`` is a GlassParams. Raises ValueError on a sample
    time the discretisation cannot use."""
    p = params
    model = CartPendulum.from_params(p)
    lim = spill_limits.from_params(p, model)
    cfg = MpcSettings.from_params(p, model, **({'horizon': lim.horizon} if lim else {}))
    mpc = SloshMpc(model, cfg, dict(osqp_settings or {}))
    gov = ReferenceGovernor(lim.speed_mps, lim.accel_mps2, p.dt, lim.smooth_s) if lim else None
    truth = GlassReference.from_params(p)
    human = HumanSim.for_task('glass', p)
    meas = human.measurement
    x0_world = float(p.glass.start[0])
    dt, N, sub = p.dt, cfg.horizon, p.plant_substeps
    n_steps = int(round(p.time_limit_s / dt))

    s = np.zeros(4)
    cache: dict[int, tuple[float, float]] = {}
    rec = {k: [] for k in ('t', 'x', 'xdot', 'theta', 'thetadot', 'F', 'reference',
                           'reference_measured', 'solve_time', 'solved')}
    fine_t, fine = [0.0], [s.copy()]
    for k in range(n_steps + 1):
        t = k * dt
        ks = meas.samples_until(t) - 1
        if ks not in cache:
            snap = human.measured(ks)
            cache[ks] = ((snap.poses['right_hand'][0][0] - x0_world, snap.twists['right_hand'][0])
                         if snap is not None else (np.nan, np.nan))
        z, vz = cache[ks]
        ref = reference_horizon(p.mpc.reference_mode, z, vz, t - meas.sample_time(ks), dt, N)
        if gov is not None and np.isfinite(ref[0]):
            ref = gov.horizon(float(ref[0]), N)
        out = mpc.step(s, ref)
        for key, val in (('t', t), ('x', s[0]), ('xdot', s[1]), ('theta', s[2]), ('thetadot', s[3]),
                         ('F', out.u), ('reference', truth.x(t)), ('reference_measured', z),
                         ('solve_time', out.solve_time_s), ('solved', out.solved)):
            rec[key].append(val)
        if k == n_steps:
            break
        h = dt / sub
        for j in range(sub):
            s = model.rk4(s, out.u, h, 1)
            fine_t.append(t + (j + 1) * h)
            fine.append(s)
    trace = {k: np.asarray(v) for k, v in rec.items()}
    fine_a = np.asarray(fine)
    trace.update(plant_t=np.asarray(fine_t), plant_x=fine_a[:, 0], plant_xdot=fine_a[:, 1],
                 plant_theta=fine_a[:, 2])
    m = glass_metrics(trace['t'], trace['x'], trace['theta'], trace['reference'],
                      x_final=p.reference.x_final_m, theta_max=model.theta_max,
                      step=p.reference.kind == 'step', xdot=trace['xdot'],
                      solve_times_s=trace['solve_time'])
    # θ and speed maxima (and spill) on every plant sub-step, not only at the MPC samples
    m['theta_max_rad'] = float(np.max(np.abs(fine_a[:, 2])))
    m['max_speed_mps'] = float(np.max(np.abs(fine_a[:, 1])))
    m['spilled'] = bool(m['theta_max_rad'] > model.theta_max)
    m['success'] = bool(m['completion_time_s'] is not None and not m['spilled'])
    m.update(fallbacks=mpc.fallbacks, mpc_steps=mpc.steps, theta_limit_rad=model.theta_max,
             damping_c=model.c, reference_mode=p.mpc.reference_mode,
             horizon=cfg.horizon, control_horizon=cfg.control_horizon,
             limits=p.mpc.limits, infeasible=bool(lim is not None and not lim.feasible),
             infeasible_reason=lim.reason if lim else '',
             accel_limit_mps2=lim.accel_mps2 if lim else None,
             reference_limited_steps=gov.limited if gov else 0)
    return SimResult(metrics=m, trace=trace)
