"""OSQP solve time of the glass MPC at N = 5, 20, 50 (median, p99), the whole MPC step, and
the same problem set up from scratch every step (ratio). Never asserts."""
import time

import numpy as np
import osqp

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_sim import simulate
from assist_mpc.slosh_mpc import MpcSettings, SloshMpc


def _closed_loop(N, steps=600):
    p = load_scenario('glass', 'step', {'mpc.horizon': N}).params
    model = CartPendulum.from_params(p)
    mpc = SloshMpc(model, MpcSettings.from_params(p, model))
    s = np.zeros(4)
    solve, whole, rebuild = [], [], []
    for k in range(steps):
        t0 = time.perf_counter()
        out = mpc.step(s, np.full(N, 1.0))
        whole.append(time.perf_counter() - t0)
        solve.append(out.solve_time_s)
        if k % 10 == 0:      # from scratch: setup + solve of the same QP, no warm start
            q, lo, hi = mpc.vectors(s, np.full(N, 1.0), mpc.u_prev)
            q = q * mpc._D
            t0 = time.perf_counter()
            prob = osqp.OSQP()
            prob.setup(mpc.P, q, mpc.A, lo, hi, verbose=False, polishing=False, eps_abs=1e-4, eps_rel=0.0,
                       max_iter=10000)
            prob.solve(raise_error=False)
            rebuild.append(time.perf_counter() - t0)
        s = model.rk4(s, out.u, p.dt, 2)
    return np.array(solve), np.array(whole), np.array(rebuild), mpc.fallbacks


def run():
    out = []
    for N in (5, 20, 50):
        solve, whole, rebuild, fb = _closed_loop(N)
        goal = 0.2 if N == 5 else 1.0
        out.append({'name': f'mpc.osqp_solve_median[N={N}]', 'value': np.median(solve) * 1e3, 'unit': 'ms',
                    'compared_with': f'goal p99 < {goal} ms'})
        out.append({'name': f'mpc.osqp_solve_p99[N={N}]', 'value': np.percentile(solve, 99) * 1e3, 'unit': 'ms',
                    'compared_with': f'goal < {goal} ms; 500 Hz loop budget 2 ms; fallbacks {fb}/600'})
        out.append({'name': f'mpc.step_p99[N={N}]', 'value': np.percentile(whole, 99) * 1e3, 'unit': 'ms',
                    'compared_with': f'whole step (update + solve + python); median {np.median(whole) * 1e3:.3f} ms'})
        out.append({'name': f'mpc.rebuild_median[N={N}]', 'value': np.median(rebuild) * 1e3, 'unit': 'ms',
                    'compared_with': f'setup+solve from scratch; ratio to warm step median '
                                     f'{np.median(rebuild) / np.median(whole):.1f}x'})
    t0 = time.perf_counter()
    simulate(load_scenario('glass', 'slow').params)
    out.append({'name': 'mpc.sim_slow_wall', 'value': time.perf_counter() - t0, 'unit': 's',
                'compared_with': '20 s of task time (2001 MPC steps, 4002 RK4 steps)'})
    return out
