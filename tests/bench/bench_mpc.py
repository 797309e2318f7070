"""The glass MPC's QP at N = 5, 20, 50 in the closed loop of the 1 m step (the speed and tilt
limits bind for most of the motion): the condensed QP SloshMpc solves beside the sparse
baseline (``sparse_qp.py``, states as variables), from one run, as ratios. Never asserts.

For each horizon and form, over the same 600 steps of its own closed loop:

- ``qp_solve`` = ``MpcStep.solve_time_s``: OSQP's own solve time (+ building the exact M = 1
  warm start, condensed form), wall clock, median and p99 (the goal: p99 < 0.2 ms at N = 5,
  < 1 ms at N = 50);
- ``qp_solve_cpu``: the same span (warm start + OSQP's solve call, so with the Python wrapper
  of OSQP's result, a few tens of µs, on top) on the thread's CPU clock, which a preempting
  process does not advance: on a loaded machine the wall p99 is mostly the scheduler's (one
  preemption in a 20 µs span is a few ms), this is the QP's;
- ``step``: the whole ``SloshMpc.step`` (vectors, OSQP's update, solve, Python), wall clock;
- OSQP iterations (p99) and fallbacks.

The condensed QP without its exact warm start (OSQP warm-started from its previous solution
only, as the sparse form is) shows what each half of the reformulation buys. ``max |Δu|``
compares the inputs of the sparse and condensed loops up to the first sparse fallback (after
one, the two loops are in different states).
"""
import os
import time

import numpy as np

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_sim import simulate
from assist_mpc.slosh_mpc import MpcSettings, SloshMpc
from assist_mpc.tracking_qp import CondensedQp
from sparse_qp import sparse_mpc

STEPS = 600
FORMS = ('sparse', 'condensed_previous', 'condensed')


def _mpc(N: int, form: str) -> tuple[SloshMpc, CartPendulum, float]:
    p = load_scenario('glass', 'step', {'mpc.horizon': N}).params
    model = CartPendulum.from_params(p)
    cfg = MpcSettings.from_params(p, model)
    mpc = sparse_mpc(model, cfg) if form == 'sparse' else SloshMpc(model, cfg)
    if form == 'condensed_previous':
        mpc.qp = CondensedQp(mpc.Ad, mpc.Bd, cfg, exact_start=False)
    return mpc, model, p.dt


def _closed_loop(N: int, form: str) -> dict[str, np.ndarray | int]:
    """The step's closed loop of one form: per step, the QP's wall and CPU time, the whole
    step's wall time and OSQP's iterations."""
    mpc, model, dt = _mpc(N, form)
    qp = mpc.qp
    spans: list[float] = []             # CPU time of this step's warm start and OSQP solve

    def on_cpu(fn):
        def timed(*a, **kw):
            c0 = time.thread_time()
            out = fn(*a, **kw)
            spans.append(time.thread_time() - c0)
            return out
        return timed

    qp.solver.solve = on_cpu(qp.solver.solve)      # the span solve_time_s covers, on the CPU clock
    if getattr(qp, 'exact', False):
        qp.exact_start = on_cpu(qp.exact_start)
    cpu: list[float] = []
    s = np.zeros(4)
    ref = np.full(N, 1.0)
    wall, whole, iters, us, solved = [], [], [], [], []
    for _ in range(STEPS):
        spans.clear()
        t0 = time.perf_counter()
        out = mpc.step(s, ref)
        whole.append(time.perf_counter() - t0)
        cpu.append(sum(spans))
        wall.append(out.solve_time_s)
        iters.append(out.iterations)
        us.append(out.u)
        solved.append(out.solved)
        s = model.rk4(s, out.u, dt, 2)
    return {'wall': np.array(wall), 'cpu': np.array(cpu), 'step': np.array(whole),
            'iters': np.array(iters), 'u': np.array(us), 'solved': np.array(solved),
            'fallbacks': mpc.fallbacks}


def _ms(a: np.ndarray, q: float) -> float:
    return float(np.percentile(a, q) * 1e3)


def run():
    out = []
    load = os.getloadavg()[0]
    for N in (5, 20, 50):
        goal = {5: 0.2, 50: 1.0}.get(N)
        goal_txt = f'goal p99 < {goal} ms; ' if goal else ''
        r = {form: _closed_loop(N, form) for form in FORMS}
        sp, cn, ni = r['sparse'], r['condensed'], r['condensed_previous']
        upto = int(np.argmin(sp['solved'])) if not sp['solved'].all() else STEPS
        du = float(np.max(np.abs(cn['u'][:upto] - sp['u'][:upto]))) if upto else float('nan')
        for form in FORMS:
            f = r[form]
            label = {'sparse': 'sparse (states as variables, the baseline)',
                     'condensed_previous': 'condensed, OSQP warm start from its last solution',
                     'condensed': 'condensed + exact M = 1 warm start (SloshMpc)'}[form]
            out.append({'name': f'mpc.qp_solve_p99[N={N},{form}]', 'value': _ms(f['wall'], 99), 'unit': 'ms',
                        'compared_with': f'{label}; {goal_txt}median {_ms(f["wall"], 50):.4f} ms; '
                                         f'iterations p99 {np.percentile(f["iters"], 99):.0f}; '
                                         f'fallbacks {f["fallbacks"]}/{STEPS}; load {load:.1f}'})
            out.append({'name': f'mpc.qp_solve_cpu_p99[N={N},{form}]', 'value': _ms(f['cpu'], 99), 'unit': 'ms',
                        'compared_with': f'thread CPU time of warm start + OSQP solve call; {goal_txt}'
                                         f'median {_ms(f["cpu"], 50):.4f} ms'})
            out.append({'name': f'mpc.step_p99[N={N},{form}]', 'value': _ms(f['step'], 99), 'unit': 'ms',
                        'compared_with': f'whole SloshMpc.step, wall; median {_ms(f["step"], 50):.4f} ms; '
                                         f'100 Hz loop budget 10 ms'})
        out.append({'name': f'mpc.qp_solve_p99_ratio[N={N}]',
                    'value': float(np.percentile(sp['wall'], 99) / np.percentile(cn['wall'], 99)), 'unit': 'x',
                    'compared_with': f'sparse p99 / condensed p99 (wall); CPU '
                                     f'{np.percentile(sp["cpu"], 99) / np.percentile(cn["cpu"], 99):.1f}x; '
                                     f'condensed without exact warm start '
                                     f'{np.percentile(sp["wall"], 99) / np.percentile(ni["wall"], 99):.1f}x; '
                                     f'whole step {np.percentile(sp["step"], 99) / np.percentile(cn["step"], 99):.1f}x; '
                                     f'max |u_condensed − u_sparse| {du:.2e} N over {upto} steps'})
    t0 = time.perf_counter()
    simulate(load_scenario('glass', 'slow').params)
    out.append({'name': 'mpc.sim_slow_wall', 'value': time.perf_counter() - t0, 'unit': 's',
                'compared_with': '20 s of task time (2001 MPC steps, 4002 RK4 steps)'})
    return out
