"""`assist report`, glass part: Table 2.2 and the step results beside ours, figures like
Figs. 2.7, 2.8, 2.9, 2.11, a Δt sweep and an N/M/Q sweep (all recomputed, ~30-60 s)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from assist_common.params.registry import load_scenario

from assist_mpc.glass_sim import simulate

THESIS_STEP = {'e_cum_m2': 143.42, 'overshoot_m': 0.0037, 'theta_max_rad': 0.406, 'rise_time_s': 1.87}
THESIS_T22 = {'fast': {'ei_max_m': 0.95, 'e_cum_m2': 140.56, 'overshoot_m': 0.00615, 'theta_max_rad': 0.3545},
              'slow': {'ei_max_m': 0.0139, 'e_cum_m2': 0.0212, 'overshoot_m': 0.00055, 'theta_max_rad': 0.0358}}


def _f(v, nd=4):
    if v is None:
        return '–'
    if isinstance(v, bool):
        return 'yes' if v else 'no'
    return f'{v:.{nd}g}' if isinstance(v, float) else str(v)


def _run(name, **over):
    sub = over.pop('_auto_substeps', False)
    if sub:
        over['plant_substeps'] = max(1, round(over['dt'] / 0.005))
    p = load_scenario('glass', name, over).params
    return simulate(p), p


def _plot_states(res, p, path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    tr, m = res.trace, res.metrics
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    ax[0].plot(tr['t'], tr['reference'], 'r--', label='reference (true)')
    ax[0].step(tr['t'], tr['reference_measured'], 'm:', where='post', lw=0.8, label='measured (10 Hz)')
    ax[0].plot(tr['t'], tr['x'], 'k', label='glass x')
    ax[0].set_ylabel('x [m]')
    ax[0].legend(fontsize=7)
    ax[1].plot(tr['plant_t'], tr['plant_xdot'], 'k')
    for s in (1, -1):
        ax[1].axhline(s * p.mpc.v_max, color='r', ls='--', lw=0.8)
    ax[1].set_ylabel('ẋ [m/s]')
    ax[2].plot(tr['plant_t'], tr['plant_theta'], 'k')
    for s in (1, -1):
        ax[2].axhline(s * m['theta_limit_rad'], color='r', ls='--', lw=0.8)
    ax[2].set_ylabel('θ [rad]')
    ax[3].plot(tr['t'], tr['F'], 'b')
    ax[3].set_ylabel('F [N]')
    ax[3].set_xlabel('t [s]')
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _snapshots(res, p, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    tr = res.trace
    times = np.linspace(0, min(6.0, tr['t'][-1]), 8)
    fig, axes = plt.subplots(1, len(times), figsize=(16, 2.6), sharey=True)
    h, l, D = p.glass.height, p.glass.pendulum_length, p.glass.diameter
    Fmax = max(np.abs(tr['F']).max(), 1e-9)
    for a, t in zip(axes, times):
        k = int(np.argmin(np.abs(tr['t'] - t)))
        x, th, F, r = tr['x'][k], tr['theta'][k], tr['F'][k], tr['reference'][k]
        a.plot([x - D / 2, x - D / 2, x + D / 2, x + D / 2], [h, 0, 0, h], 'k')
        # free surface: a line through the water-column top, tilted by θ
        xs = np.array([-D / 2, D / 2])
        a.fill_between(x + xs, 0, l + xs * np.tan(th), color='tab:blue', alpha=0.5)
        a.annotate('', xy=(x + 0.12 * F / Fmax, 0.2), xytext=(x, 0.2),
                   arrowprops=dict(color='r', arrowstyle='->'))
        a.axvline(r, color='m', ls=':')
        a.set_xlim(x - 0.15, x + 0.15)
        a.set_ylim(-0.02, 0.25)
        a.set_title(f't={t:.1f}s θ={th:+.2f}', fontsize=8)
        a.set_aspect('equal')
        a.set_xticks([])
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def write_section(out_dir: Path) -> str:
    out_dir = Path(out_dir)
    runs = {n: _run(n) for n in ('step', 'fast', 'slow')}
    L = ['\n## Glass of water: sloshing-aware MPC (thesis §2.2)\n',
         'Our runs: `assist sim glass --scenario NAME --json`; dt = 0.01 s, N = 5, M = 1, Q = diag(20, 1), '
         'R = S = 0, |ẋ| ≤ 0.5 m/s, |θ| ≤ 0.5191 rad (soft, w = 1e4), nonlinear plant (RK4, 5 ms), '
         'reference measured at 10 Hz, `mpc.reference_mode: predicted`, c = 0.00565 (formula). '
         'θ and speed maxima are taken on the plant sub-steps.\n']
    sm = runs['step'][0].metrics
    L += ['### Step (1 m), thesis eqs. 2.81–2.84\n', '| metric | thesis | ours |', '|---|---|---|']
    for k, label in (('e_cum_m2', 'E_cum = Σe² [m²]'), ('overshoot_m', 'O_max [m]'),
                     ('theta_max_rad', 'θ_max(MPC) [rad]'), ('rise_time_s', 'rise time 5–95 % [s]')):
        L.append(f'| {label} | {_f(THESIS_STEP[k])} | {_f(sm[k])} |')
    L += [f'| ∫e²dt [m²s] | – | {_f(sm["e_cum_int_m2s"])} |',
          f'| max speed [m/s] | < 0.5 | {_f(sm["max_speed_mps"])} |',
          f'| solver fallbacks | – | {sm["fallbacks"]} of {sm["mpc_steps"]} |\n',
          'Σe² counts one sample per MPC step, so it scales with 1/Δt: at Δt = 0.005 s we get ≈141 m², '
          'the thesis\'s 143.42 — which suggests the thesis ran its MPC at about 5 ms. ∫e²dt is the '
          'rate-independent figure. Our overshoot is larger than the thesis\'s 3.7 mm: with R = S = 0 '
          'and a 50 ms horizon the closed loop rings at ≈0.7 Hz after arrival (see the figure), on the '
          'nonlinear plant; we did not retune to hide it (the N/M/Q sweep shows what damps it).\n']
    c57 = _run('step', **{'glass.damping_c': 0.57})[0].metrics
    L += ['**Damping.** c = 2ζm√(gl) evaluates to 0.00565 N·m·s/rad; the thesis prints 0.57. '
          f'Step with c = 0.00565: θ_max = {_f(sm["theta_max_rad"])} rad, overshoot {_f(sm["overshoot_m"])} m; '
          f'with c = 0.57: θ_max = {_f(c57["theta_max_rad"])} rad, overshoot {_f(c57["overshoot_m"])} m, '
          f'rise {_f(c57["rise_time_s"])} s. The thesis\'s θ_max = 0.406 rad is only reproduced with the '
          'formula value, so that is what its figures used.\n']
    L += ['### Table 2.2 (fast: exceeds 0.5 m/s; slow: does not)\n',
          '| metric | thesis fast | ours fast | thesis slow | ours slow |', '|---|---|---|---|---|']
    fm, slm = runs['fast'][0].metrics, runs['slow'][0].metrics
    for k, label in (('ei_max_m', 'Ei_max [m]'), ('e_cum_m2', 'E_cum = Σe² [m²]'),
                     ('overshoot_m', 'O_max [m]'), ('theta_max_rad', 'θ_max(MPC) [rad]')):
        L.append(f'| {label} | {_f(THESIS_T22["fast"][k])} | {_f(fm[k])} | {_f(THESIS_T22["slow"][k])} | {_f(slm[k])} |')
    L += [f'| ∫e²dt [m²s] | – | {_f(fm["e_cum_int_m2s"])} | – | {_f(slm["e_cum_int_m2s"])} |',
          f'| spilled | no | {_f(fm["spilled"])} | no | {_f(slm["spilled"])} |',
          f'| completion [s] | – | {_f(fm["completion_time_s"])} | – | {_f(slm["completion_time_s"])} |\n',
          'The thesis does not give the smooth profiles; ours are quintics (2 m in 2.5 s and 8 s), so '
          'Ei_max and E_cum of "fast" differ with the profile. The thesis samples its reference every MPC '
          'step; ours is a 10 Hz measurement, bridged by the measured hand velocity (predicted mode).\n']
    for n, fig in (('step', 'Fig. 2.7'), ('fast', 'Fig. 2.8'), ('slow', 'Fig. 2.11')):
        res, p = runs[n]
        fn = f'glass_{n}.png'
        _plot_states(res, p, out_dir / fn, f'glass/{n} (like {fig}): N=5 M=1 Q=diag(20,1) dt={p.dt}')
        L.append(f'![glass {n}]({fn})\n')
    _snapshots(*runs['fast'], out_dir / 'glass_snapshots.png')
    L.append('Snapshots of the fast case (like Fig. 2.9; red arrow: force, dotted: reference):\n\n'
             '![glass snapshots](glass_snapshots.png)\n')
    # reference mode
    L += ['### Reference held vs predicted\n', '| scenario | mode | Ei_max [m] | ∫e²dt | θ_max |', '|---|---|---|---|---|']
    for n in ('fast', 'slow'):
        for mode in ('hold', 'predicted'):
            m = runs[n][0].metrics if mode == 'predicted' else _run(n, **{'mpc.reference_mode': 'hold'})[0].metrics
            L.append(f'| {n} | {mode} | {_f(m["ei_max_m"])} | {_f(m["e_cum_int_m2s"])} | {_f(m["theta_max_rad"])} |')
    L.append('\nHolding a 10 Hz sample lags the hand by up to 0.1 s × its speed (≈5 cm on "slow"); '
             'predicting with the measured velocity removes most of that.\n')
    # dt sweep
    L += ['### Δt sweep (N = 5, M = 1, Q = diag(20, 1); plant step 5 ms)\n',
          '| Δt [s] | horizon [s] | step rise [s] | step θ_max | fast θ_max | slow Ei_max | spilled | p99 solve [ms] | fallbacks |',
          '|---|---|---|---|---|---|---|---|---|']
    spilled_at = []
    for dt in (0.005, 0.01, 0.02, 0.05, 0.1):
        ms = {n: _run(n, dt=dt, _auto_substeps=True)[0].metrics for n in ('step', 'fast', 'slow')}
        sp = [n for n in ms if ms[n]['spilled']]
        if sp:
            spilled_at.append(f'{dt} s ({", ".join(sp)})')
        L.append(f'| {dt} | {5 * dt:.3g} | {_f(ms["step"]["rise_time_s"], 3)} | {_f(ms["step"]["theta_max_rad"], 3)} | '
                 f'{_f(ms["fast"]["theta_max_rad"], 3)} | {_f(ms["slow"]["ei_max_m"], 3)} | {", ".join(sp) or "none"} | '
                 f'{_f(max(m["solve_time_p99_ms"] for m in ms.values()), 3)} | {sum(m["fallbacks"] for m in ms.values())} |')
    L.append('\nWe use **Δt = 0.01 s**: with the thesis\'s N = 5 it reproduces the thesis\'s step '
             '(rise ≈1.87 s, θ_max ≈0.41 rad), keeps every scenario below θ_max, and matches the 100 Hz '
             'target rate of the arm. In this run N = 5 spills on the nonlinear plant at: '
             + (', '.join(spilled_at) or 'no Δt') + ' (0.02 s sits within a few hundredths of a radian '
             'of θ_max: spills in some runs, depending on solver round-off). '
             '0.1 s (horizon 0.5 s, longer than the 0.42 s slosh period) is calmer, but samples the '
             '2.4 Hz slosh only 4 times a period and is a different controller from the thesis\'s. '
             'Δt ≥ π/ω_d = 0.209 s is refused (the sampled slosh mode aliases).\n')
    # N/M/Q sweep on the step
    L += ['### N / M / Q sweep (step, Δt = 0.01 s)\n',
          '| N | M | Q_x | Q_θ | rise [s] | overshoot [m] | θ_max [rad] | completion [s] | spilled | fallbacks |',
          '|---|---|---|---|---|---|---|---|---|---|']
    for N, M, qx, qt in ((5, 1, 20, 1), (10, 1, 20, 1), (20, 1, 20, 1), (50, 1, 20, 1), (20, 5, 20, 1),
                         (5, 1, 80, 1), (5, 1, 20, 20)):
        m = _run('step', **{'mpc.horizon': N, 'mpc.control_horizon': M, 'mpc.q_x': float(qx),
                            'mpc.q_theta': float(qt)})[0].metrics
        L.append(f'| {N} | {M} | {qx} | {qt} | {_f(m["rise_time_s"], 3)} | {_f(m["overshoot_m"], 3)} | '
                 f'{_f(m["theta_max_rad"], 3)} | {_f(m["completion_time_s"], 3)} | {_f(m["spilled"])} | {m["fallbacks"]} |')
    L.append('\nN = 20 with M = 5 (and R = S = 0): OSQP does not converge within 10 000 iterations, so '
             'every step falls back to the safe (braking) input and the glass never moves — safe, but '
             'a known limitation of R = 0 with M > 1 (the held inputs are weakly determined); a small '
             'R or S fixes it. N = 20 with M = 1 spills: one input held for 0.2 s cannot both track '
             'and damp the slosh.\n')
    return '\n'.join(L)
