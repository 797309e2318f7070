"""`assist report`, transport part: Figs. 2.2-2.4 redrawn, the Q/R grid, a metrics table.

``write_section(out_dir) -> str`` runs the seven scenarios and a Q/R grid with
:func:`assist_estimator.transport_sim.simulate` (about 10 s), writes PNGs into
``out_dir`` and returns Markdown linking them.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from assist_common.params.registry import SCENARIOS, load_scenario  # noqa: E402

from assist_estimator.transport_sim import simulate  # noqa: E402

GRID_Q = (0.001, 0.01, 0.1, 1.0, 10.0)
GRID_R = (0.1, 1.0, 10.0, 100.0, 1000.0)
PATH_FIGS = (('kf_ideal_dropout', 'Fig. 2.2: KF, Q = R = 0, dropout'),
             ('direct_tremor', 'direct imitation, tremor, dropout'),
             ('tremor_q0.1_r10', 'Fig. 2.3: Q = 0.1, R = 10'),
             ('tremor_q0.01_r100', 'Fig. 2.4: Q = 0.01, R = 100'))


def qr_grid(seed: int = 0) -> list[dict]:
    out = []
    for q in GRID_Q:
        for r in GRID_R:
            p = load_scenario('transport', 'tremor_q0.1_r10', {'kf.q': q, 'kf.r': r, 'seed': seed}).params
            m = simulate(p).metrics
            out.append({'q': q, 'r': r, **{k: m[k] for k in ('rms_error_m', 'max_error_dropout_m', 'jerk_rms', 'lag_s', 'success')}})
    return out


def _path_figure(results: dict, path: Path) -> None:
    fig, axes = plt.subplots(2, 4, figsize=(17, 7.5), gridspec_kw={'height_ratios': [3, 1.3]})
    for col, (name, title) in enumerate(PATH_FIGS):
        tr = results[name].trace
        t, o = tr['t'], tr['offset']
        d0, d1 = tr['dropout']
        ee, hand, meas = tr['ee'] - o, tr['hand_true'], tr['hand_measured']
        ax = axes[0, col]
        ax.plot(meas[:, 0], meas[:, 2], '.', color='tab:red', ms=3, label='hand as measured')
        ax.plot(hand[:, 0], hand[:, 2], '--', color='0.5', label='true hand')
        ax.plot(ee[:, 0], ee[:, 2], '-', color='k', lw=1.2, label='end-effector − o')
        if np.isfinite(d0):
            sel = (t >= d0) & (t <= d1)
            ax.plot(ee[sel, 0], ee[sel, 2], '-', color='tab:orange', lw=3, alpha=0.7, label='during dropout')
        ax.set_title(title, fontsize=10)
        ax.set_xlabel('x [m]')
        ax.set_ylabel('z [m]')
        ax.set_aspect('equal')
        ax.grid(alpha=0.3)
        ax = axes[1, col]
        err = np.linalg.norm(tr['ee'] - (hand + o), axis=1)
        ax.plot(t, 100 * err, 'k-', lw=1)
        if np.isfinite(d0):
            ax.axvspan(d0, d1, color='tab:orange', alpha=0.25, label='dropout')
        ax.set_xlabel('t [s]')
        ax.set_ylabel('error [cm]')
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc='upper left')
    axes[1, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _grid_figure(grid: list[dict], direct: dict, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    x = np.array([g['jerk_rms'] for g in grid])
    y = np.array([100 * g['rms_error_m'] for g in grid])
    ratio = np.log10([g['r'] / g['q'] for g in grid])
    sc = ax.scatter(x, y, c=ratio, cmap='viridis', s=40)
    for g, xi, yi in zip(grid, x, y):
        ax.annotate(f"{g['q']:g}/{g['r']:g}", (xi, yi), fontsize=6, xytext=(3, 2), textcoords='offset points')
    ax.scatter([direct['jerk_rms']], [100 * direct['rms_error_m']], marker='x', color='tab:red', s=80,
               label='direct imitation')
    ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel('jerk RMS [m/s³] (lower = smoother)')
    ax.set_ylabel('RMS error vs true hand + o [cm]')
    ax.set_title('Q/R grid (labels q/r), tremor σ = 1 cm, 10-sample dropout')
    fig.colorbar(sc, label='log10(r / q)')
    ax.legend()
    ax.grid(alpha=0.3, which='both')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _fmt(v, scale=1.0, digits=2):
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return '—'
    if isinstance(v, bool):
        return 'yes' if v else 'no'
    return f'{v * scale:.{digits}f}'


def write_section(out_dir: Path) -> str:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    results = {n: simulate(load_scenario('transport', n).params) for n in SCENARIOS['transport']}
    grid = qr_grid()
    _path_figure(results, out_dir / 'transport_paths.png')
    _grid_figure(grid, results['direct_tremor'].metrics, out_dir / 'transport_qr_grid.png')
    lines = ['\n## Box co-transport by imitation (thesis §2.1)\n',
             'Hand path: 0.7 m up, 0.5 m along x, 0.1 m down at 0.1 m/s, sampled at 10 Hz; '
             'o = [0, 0.25, 0] m; dropout = samples 9.0-9.9 s (10 samples) on the horizontal leg. '
             'Error = ‖end-effector − (true hand + o)‖, the true hand being the intended path '
             '(tremor is unwanted motion). Jerk = third difference of the end-effector at Δt = 0.1 s. '
             'Manipulator dynamics not modelled (as in the thesis): end-effector = command. '
             'Command: `assist sim transport --scenario NAME --json`.\n',
             '![paths](transport_paths.png)\n',
             '| scenario | mode | Q | R | RMS err [cm] | max err [cm] | max err in dropout [cm] | jerk RMS [m/s³] | lag [s] | placed at [s] | success |',
             '|---|---|---|---|---|---|---|---|---|---|---|']
    for n, r in results.items():
        m = r.metrics
        lines.append(f"| {n} | {m['mode']} | {m['kf_q']:g} | {m['kf_r']:g} | {_fmt(m['rms_error_m'], 100)} | "
                     f"{_fmt(m['max_error_m'], 100)} | {_fmt(m['max_error_dropout_m'], 100)} | "
                     f"{_fmt(m['jerk_rms'], 1, 1)} | {_fmt(m['lag_s'], 1, 3)} | {_fmt(m['completion_time_s'], 1, 1)} | "
                     f"{_fmt(m['success'])} |")
    d, g = results['direct_tremor'].metrics, results['tremor_q0.1_r10'].metrics
    b, k0 = results['tremor_q0.01_r100'].metrics, results['kf_ideal_dropout'].metrics
    good = [results[n].metrics for n in ('tremor_q0.01_r1', 'tremor_q0.1_r10', 'tremor_q1_r100')]
    good_jerk = ', '.join(f"{m['jerk_rms']:.1f}" for m in good)
    good_rms = ', '.join(f"{100 * m['rms_error_m']:.1f}" for m in good)
    lag_direct = results['direct_ideal'].metrics['lag_s']
    lines += ['', '![Q/R grid](transport_qr_grid.png)\n',
              '**Thesis beside ours** (the thesis reports these results qualitatively, from animations):\n',
              f"- §2.1.3 direct imitation copies the hand one step late: ours lags {lag_direct:.2f} s "
              f"(= Δt), {100 * results['direct_ideal'].metrics['max_error_m']:.1f} cm behind at 0.1 m/s. Same.",
              f"- §2.1.4 / Fig. 2.2, KF with Q = R = 0 through 10 missing samples \"follows perfectly\": ours max error "
              f"{k0['max_error_m']:.1e} m. Same. (Q = R = 0 makes S singular; we floor P's eigenvalues at 1e-12, which "
              "gives K → I, the R → 0 limit, and the covariance is repaired each step — counted, warned once.)",
              f"- §2.1.5, the three good pairs give the smoothest path: ours jerk RMS "
              f"{good_jerk} m/s³ against {d['jerk_rms']:.1f} for direct imitation "
              f"(~{d['jerk_rms'] / g['jerk_rms']:.0f}× smoother) at RMS error {good_rms} cm. "
              "The three are nearly identical in ours because scaling Q and R together leaves the steady-state gain "
              "unchanged (only P0 = I differs); the thesis does not say whether its three differed.",
              f"- The price of smoothing: a constant-velocity filter cuts the corners; ours lags {g['lag_s']:.2f} s and is "
              f"up to {100 * g['max_error_outside_dropout_m']:.1f} cm off at the corners and the final stop (Q = 0.1, R = 10). "
              "The thesis does not quantify this.",
              f"- Fig. 2.4, Q = 0.01, R = 100 \"diverges from the reference\" when measurements are missing: ours "
              f"{100 * b['max_error_dropout_m']:.1f} cm error in the dropout vs {100 * g['max_error_dropout_m']:.1f} cm for "
              f"Q = 0.1, R = 10, and lag {b['lag_s']:.2f} s — the estimate overshoots the first corner and is still "
              "moving upward when the samples stop. Same finding; ours also "
              + ("fails" if not b['success'] else "stays within") + " the 10 cm (half-box) bound.",
              f"- Not in the thesis: direct imitation through the dropout holds the last sample, {100 * d['max_error_dropout_m']:.1f} cm "
              "behind when samples resume, so direct_tremor "
              + ("fails the half-box bound (exit code 1). " if not d['success'] else
                 "stays within the half-box bound (10 cm), just. ")
              + 
              "The thesis never ran direct imitation with a dropout.",
              '', 'Q/R grid (seed 0): the error/smoothness trade-off is set by the ratio r/q (cells on one diagonal nearly agree); '
              'r/q = 100 is the knee; r/q ≥ 10⁴ lags by more than 10 cm RMS.\n',
              '| q \\ r | ' + ' | '.join(f'{r:g}' for r in GRID_R) + ' |', '|---|' + '---|' * len(GRID_R)]
    for q in GRID_Q:
        cells = [next(x for x in grid if x['q'] == q and x['r'] == r) for r in GRID_R]
        lines.append(f'| {q:g} | ' + ' | '.join(f"{100 * c['rms_error_m']:.1f} cm / {c['jerk_rms']:.1f}" for c in cells) + ' |')
    lines.append('\n(cells: RMS error / jerk RMS in m/s³)\n')
    return '\n'.join(lines)
