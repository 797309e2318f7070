"""`assist report`, planner part: tables beside the thesis's (Tables 1.4–1.8, §1.3.7),
a Δt convergence table, and PNG figures (scene + trajectory per scenario, 1-D field
profiles, Δt convergence). Every number is recomputed by this run."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from assist_common.params.dressing import THESIS_LOOP as DRESSING_THESIS_LOOP  # noqa: E402
from assist_common.params.registry import SCENARIOS, load_scenario  # noqa: E402
from assist_common.results import finalize  # noqa: E402

from assist_planner import dressing_sim, feeding_sim  # noqa: E402

from . import planner_latency  # noqa: E402
from assist_planner.profiles import beta_parabola, beta_sigmoid_attract, gamma_double_trapezoid, sigma_1d, vectorized  # noqa: E402

DTS = (0.1, 0.01, 0.002)
#: thesis values: (success, completion time s or None, collision, extra)
THESIS_FEEDING = {
    'no_obstacles': ('yes', 9.7, '-', ''), 'hand_near_A': ('yes', 15.9, 'no', '< b'),
    'hand_on_AB': ('yes', 15.4, 'no', '< b'), 'hand_near_B': ('yes', 13.7, 'no', '< b'),
    'hand_critical': ('no', None, 'no', '44.62 mm'), 'two_hands': ('yes', 13.5, 'no', '< b'),
    'moving_hand_f1': ('yes', 10.0, 'no', ''), 'moving_hand_f2': ('yes', 13.4, 'no', ''),
    'moving_hand_f3': ('no', None, 'yes', ''), 'moving_hand_f4': ('no', None, 'yes', ''),
}
THESIS_DRESSING = {
    'static_0': ('yes', 8.7, 'no'), 'static_45': ('yes', 9.1, 'no'), 'static_90': ('yes', 9.7, 'no'),
    'dynamic_a0': ('yes', 9.1, 'no'), 'dynamic_a0.5': ('yes', 8.9, 'no'), 'dynamic_a1': ('yes', 8.7, 'no'),
    'dynamic_a1.39': ('yes', 8.5, 'no'), 'dynamic_a1.5': ('no', None, 'yes'),
}


def _yn(b) -> str:
    return 'yes' if b else 'no'


def _t(v) -> str:
    return '-' if v is None else f'{v:.1f}'


def _run(task: str, name: str, dt: float, overrides: dict | None = None):
    p = load_scenario(task, name, {'dt': dt, **(overrides or {})}).params
    r = (feeding_sim if task == 'feeding' else dressing_sim).simulate(p)
    return p, r, finalize(task, name, dt, r.metrics)


def _sphere(ax, c, r, color, alpha=0.25):
    u, v = np.mgrid[0:2 * np.pi:18j, 0:np.pi:10j]
    ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                    c[2] + r * np.cos(v), color=color, alpha=alpha, linewidth=0)


def _finish_3d(fig, ax, path: Path, title: str, lims, view) -> None:
    """Axes limits ``lims`` = (x, y, z) ranges [m], labels, ``title``, camera ``view`` =
    (elevation, azimuth) [deg]; then write ``fig`` to ``path`` and close it."""
    (x0, x1), (y0, y1), (z0, z1) = lims
    ax.set_xlim(x0, x1), ax.set_ylim(y0, y1), ax.set_zlim(z0, z1)
    ax.set_xlabel('x [m]'), ax.set_ylabel('y [m]'), ax.set_zlabel('z [m]')
    ax.set_title(title, fontsize=9)
    ax.view_init(*view)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _feeding_figure(path: Path, name: str, p, tr) -> None:
    fig = plt.figure(figsize=(5, 4.5))
    ax = fig.add_subplot(projection='3d')
    _sphere(ax, p.human.head.center, p.human.head.radius, 'tan')
    for key, col in (('right_hand', 'orange'), ('left_hand', 'purple')):
        c = tr[key]
        _sphere(ax, c[-1], p.human.right_hand.radius, col, 0.2)
        if np.ptp(c[:, 2]) > 0:
            ax.plot(c[:, 0], c[:, 1], c[:, 2], color=col, lw=0.8, ls=':')
    e = tr['ee']
    ax.plot(e[:, 0], e[:, 1], e[:, 2], 'k.', ms=2)
    esc = tr['escaping']
    if esc.any():
        ax.plot(e[esc, 0], e[esc, 1], e[esc, 2], 'r.', ms=4, label='escape loop active')
        ax.legend(loc='upper left', fontsize=7)
    ax.scatter(*tr['start'], color='green', s=30)
    ax.scatter(*tr['goal'], color='red', s=30)
    _finish_3d(fig, ax, path, f'feeding/{name}, Δt = {p.dt} s',
               ((-0.3, 0.3), (0.0, 0.8), (0.1, 0.8)), (20, -20))


def _dressing_figure(path: Path, name: str, p, tr) -> None:
    from assist_planner.arm_axis import ArmAxis
    fig = plt.figure(figsize=(5, 4.5))
    ax = fig.add_subplot(projection='3d')
    arms = tr['arm']
    for i in np.linspace(0, len(arms) - 1, 4 if np.ptp(arms) > 0 else 1).astype(int):
        axis = ArmAxis.from_points(arms[i])
        pts = np.array([axis.point_at(s) for s in np.linspace(0, axis.length, 40)])
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color='tan', lw=6, alpha=0.4)
    e = tr['ee']
    ax.plot(e[:, 0], e[:, 1], e[:, 2], 'k.', ms=2)
    from scipy.spatial.transform import Rotation
    phi = np.linspace(0, 2 * np.pi, 30)
    for i in np.linspace(0, len(e) - 1, 6).astype(int):
        R = Rotation.from_quat(tr['quat'][i]).as_matrix()
        ring = e[i] + p.ring.radius * (np.outer(np.cos(phi), R[:, 1]) + np.outer(np.sin(phi), R[:, 2]))
        ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], 'r-', lw=0.8)
    _finish_3d(fig, ax, path, f'dressing/{name}, Δt = {p.dt} s',
               ((-0.1, 0.6), (-0.35, 0.35), (-0.2, 0.5)), (25, -60))


def _profiles_figure(out: Path) -> tuple[str, str]:
    fp = load_scenario('feeding', 'no_obstacles').params.planner
    pos = np.linspace(0.7, 0.1, 600)
    f = sigma_1d(pos, 0.7, 0.18, 0.45, 0.075, 0.1, fp.gamma_min, fp.gamma_max, fp.s_a, fp.s_c,
                 fp.beta_max, fp.theta_beta, fp.w_eps, fp.eps_cap)
    fig, axs = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
    for ax, key, col, title in zip(axs.ravel(), ('gamma', 'beta', 'epsilon', 'sigma'), 'brgk',
                                   ('γ (Fig. 1.7)', 'β, hand at y = 0.45 (Fig. 1.8)', 'ε (Fig. 1.9)',
                                    'σ = −γ + β + ε (Fig. 1.10)')):
        ax.plot(pos, f[key], col)
        for x, c in ((0.18, 'y'), (0.1, 'c'), (0.45, 'm')):
            ax.axvline(x, color=c, lw=0.8)
        ax.set_title(title, fontsize=9)
        ax.set_ylim(-0.15, 0.3)
        ax.invert_xaxis()
        ax.grid(alpha=0.3)
    for ax in axs[1]:
        ax.set_xlabel('y along A→B→head centre [m] (A = 0.7, B = 0.18, head surface = 0.1)')
    fig.tight_layout()
    fig.savefig(out / 'planner_feeding_fields.png', dpi=80)
    plt.close(fig)
    dp = load_scenario('dressing', 'static_0').params
    pl = dp.planner
    s = np.linspace(0, 1, 800)
    x = np.linspace(0, 0.05, 400)
    gap = dp.ring.radius - dp.arm.radius
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.2))
    axs[0].plot(s, vectorized(gamma_double_trapezoid)(s, pl.gamma_min, pl.gamma_max, pl.s_a, pl.s_c, pl.s_d), 'b')
    axs[0].set_xlabel('s'), axs[0].set_ylabel('γ [m/s]'), axs[0].set_title('dressing γ (Fig. 1.19)', fontsize=9)
    axs[1].plot(x, vectorized(beta_parabola)(x, pl.beta_max, gap), 'r', label='β₂ parabola (used)')
    axs[1].plot(x, vectorized(beta_sigmoid_attract)(x, pl.beta_max, pl.theta_beta), 'g', label='β₁ sigmoid')
    axs[1].axvline(gap, color='k', lw=0.8)
    axs[1].set_xlabel('‖T − X‖ [m]'), axs[1].legend(fontsize=8), axs[1].set_title('dressing β (Fig. 1.20)', fontsize=9)
    for ax in axs:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / 'planner_dressing_fields.png', dpi=80)
    plt.close(fig)
    return 'planner_feeding_fields.png', 'planner_dressing_fields.png'


def write_section(out_dir: Path) -> str:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res: dict[tuple[str, str, float], dict] = {}
    for task in ('feeding', 'dressing'):
        for name in SCENARIOS[task]:
            for dt in DTS:
                p, r, m = _run(task, name, dt)
                res[task, name, dt] = m
                if task == 'dressing' and dt == 0.1:
                    res[task, name, 'thesis'] = _run(task, name, dt, DRESSING_THESIS_LOOP)[2]
                if dt == 0.1:
                    (_feeding_figure if task == 'feeding' else _dressing_figure)(
                        out / f'planner_{task}_{name}.png', name, p, r.trace)
    ff, df = _profiles_figure(out)
    L = ['\n## Potential-field planner: feeding and dressing (thesis §1.3–1.4)\n',
         'Computed by `assist sim feeding|dressing` (`assist_planner.feeding_sim` / `dressing_sim`), '
         'ground-truth person, Δt = 0.1 s unless stated. Ours beside the thesis\'s.\n',
         'Parameters (task defaults): feeding γ_min = 0.02 m/s (the text; Table 1.3 says 0.01 — with 0.01 the '
         'design rule ε(B) < γ_min fails), γ_max = 0.1, s_a = s_d = 0.25, s_c = 0.5, β_max = 0.2 m/s, θ_β = 44, '
         'W_ε = 200000 (ε capped at 1 m/s), b = 4 mm, escape k = 10 × 0.1 s, r = 0.3, escape speed 0.5 γ_max; '
         'dressing γ_min = 0.01, γ_max = 0.1, s_a = s_d = 0.05, s_c = 0.4, β₂ with a = 0.2/0.03² = 222.2, '
         'ring 0.08 m, arm 0.05 m, elbow arc radius 0.05 m (not given by the thesis).\n']

    def frow(name):
        m, th = res['feeding', name, 0.1], THESIS_FEEDING[name]
        return (f"| {name} | {th[0]} / {_yn(m['success'])} | {_t(th[1])} / {_t(m['completion_time_s'])} "
                f"| {th[2]} / {_yn(m['collision'])} | {th[3] or '-'} / {m['final_distance_m'] * 1000:.1f} mm "
                f"| {m['min_clearance_hand_m'] * 1000:.1f} | {m['min_clearance_head_m'] * 1000:.1f} "
                f"| {m['escape_activations']} | {m['path_length_m']:.3f} | {m['rms_jerk_mps3']:.3f} "
                f"| {m['peak_speed_mps']:.3f} |")
    head = ('| scenario | success (thesis / ours) | time s (thesis / ours) | collision (thesis / ours) '
            '| ‖B − X‖ (thesis / ours) | min hand clearance mm | min head clearance mm | escapes '
            '| path m | RMS jerk m/s³ | peak speed m/s |\n|---|---|---|---|---|---|---|---|---|---|---|')
    for title, names in (('Table 1.4 — feeding, no obstacles', ['no_obstacles']),
                         ('Table 1.5 — one static hand', ['hand_near_A', 'hand_on_AB', 'hand_near_B', 'hand_critical']),
                         ('§1.3.7 — both hands', ['two_hands']),
                         ('Table 1.6 — right hand oscillating, eq. 1.23', [f'moving_hand_f{i}' for i in range(1, 5)])):
        L += [f'\n### {title}\n', head] + [frow(n) for n in names]

    def drow(name):
        m, th, tl = res['dressing', name, 0.1], THESIS_DRESSING[name], res['dressing', name, 'thesis']
        return (f"| {name} | {th[0]} / {_yn(tl['success'])} / {_yn(m['success'])} "
                f"| {_t(th[1])} / {_t(tl['completion_time_s'])} / {_t(m['completion_time_s'])} "
                f"| {th[2]} / {_yn(tl['collision'])} / {_yn(m['collision'])} "
                f"| {tl['max_axis_distance_m'] * 1000:.2f} / {m['max_axis_distance_m'] * 1000:.2f} "
                f"| {m['final_distance_DT_m'] * 1000:.3f} | {m['path_length_m']:.3f} | {m['peak_speed_mps']:.3f} |")
    dhead = ('Each cell: the thesis / our run of the thesis\'s loop (`--set` the overrides of '
             '`assist_common.params.dressing.THESIS_LOOP`) / ours (the arm\'s velocity at T fed forward: '
             'on the truth the fast arm does not drag the ring to the gap\'s edge).\n\n'
             '| scenario | success | time s | collision '
             '| max ‖X − T‖ mm (limit 30; thesis loop / ours) | ‖D − T‖ mm | path m | peak speed m/s |'
             '\n|---|---|---|---|---|---|---|---|')
    L += ['\n### Table 1.7 — static dressing (the thesis titles it "Static Assistive Feeding")\n', dhead]
    L += [drow(n) for n in ('static_0', 'static_45', 'static_90')]
    L += ['\n### Table 1.8 — dynamic dressing, α = 45°, ξ = 15° sin(a t), X₀ = A\n', dhead]
    L += [drow(n) for n in SCENARIOS['dressing'][3:]]

    L += ['\n### Δt convergence (completion time s; `assist sim ... --dt S`)\n',
          '| task/scenario | Δt = 0.1 | 0.01 | 0.002 | success at 0.1 / 0.01 / 0.002 |\n|---|---|---|---|---|']
    for task in ('feeding', 'dressing'):
        for name in SCENARIOS[task]:
            ms = [res[task, name, dt] for dt in DTS]
            L.append(f"| {task}/{name} | " + ' | '.join(_t(m['completion_time_s']) for m in ms)
                     + ' | ' + ' / '.join(_yn(m['success']) for m in ms) + ' |')
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.2))
    for ax, task in zip(axs, ('feeding', 'dressing')):
        for name in SCENARIOS[task]:
            ts = [res[task, name, dt]['completion_time_s'] for dt in DTS]
            ax.plot([d for d, t in zip(DTS, ts) if t is not None], [t for t in ts if t is not None], 'o-',
                    label=name, ms=3)
        ax.set_xscale('log'), ax.set_xlabel('Δt [s]'), ax.set_ylabel('completion time [s]')
        ax.set_title(task, fontsize=9), ax.legend(fontsize=6), ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / 'planner_dt_convergence.png', dpi=80)
    plt.close(fig)

    L += planner_latency.section(out)

    L += ['\n### Where ours differs from the thesis, and why\n',
          '- **No obstacles** (10.0 s vs 9.7 s): with γ_min = 0.02 and b = 4 mm the γ profile alone gives '
          '≈10 s at Δt = 0.1 s; the thesis\'s exact stopping rule/rounding is not given. We did not tune.',
          '- **Hand near B / on AB** finish faster than in the thesis (see table). The hand positions are the '
          'thesis\'s; the escape direction and its end are our choice (thesis-notes), so the detour around the '
          'hand differs. hand_on_AB uses 0.45 for z ((A_z + B_z)/2; the thesis prints 0.425).',
          '- **Critical hand**: fails as in the thesis, without collision; our final ‖B − X‖ differs from '
          '44.62 mm because the escape loop keeps trying (several activations) and moves the equilibrium.',
          '- **Moving hand f = 3**: the thesis reports a collision; ours passes with a few mm of clearance at '
          'Δt = 0.1 s (see the Δt table for other steps). The collision test is the end-effector point '
          'entering the hand sphere (thesis-notes); the thesis may have used the gripper\'s size.',
          '- **Dressing, bent arm**: our times barely grow with α (thesis 8.7 / 9.1 / 9.7 s). Our s is the arc '
          'length along ABCD with a 0.05 m elbow arc, which is *shorter* than the 0.6 m of two straight parts, '
          'and γ depends only on s; the thesis\'s curve and its T at the elbow are not specified enough to '
          'reproduce its slowdown. The success / collision pattern of Table 1.8 (a = 1.39 passes, 1.5 collides) '
          'is reproduced, but a = 1.5 only exceeds the 30 mm limit by a fraction of a millimetre at Δt = 0.1 s, '
          'so this threshold is sensitive to details (start point, arc radius).',
          '- At Δt = 0.01 s and 0.002 s moving_hand_f4 and dynamic_a1.5 succeed: the Δt = 0.1 s failures are '
          'partly discretisation (the thesis notes that smaller steps tolerate faster motion).',
          '- The thesis\'s eq. 1.35 axis v × x rotates x away from v; we use x × v (tested).',
          '\n### Figures\n',
          f'![feeding fields]({ff}) ![dressing fields]({df})\n',
          '![Δt convergence](planner_dt_convergence.png)\n']
    L.append(' '.join(f'![{t}/{n}](planner_{t}_{n}.png)' for t in ('feeding', 'dressing') for n in SCENARIOS[t]))
    return '\n'.join(L) + '\n'
