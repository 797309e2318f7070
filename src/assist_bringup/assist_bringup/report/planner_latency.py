"""`assist report`, planner part: the latency study (measurement rate, latency, prediction).

The sim tables and figure are recomputed by this run (:mod:`assist_planner.latency_study`).
The graph runs of the same study are not (a graph run takes ~40 s, and single runs on a
loaded machine do not compare): they are measurements, read from
``data/planner_graph_runs.yaml`` with the commands and the conditions they were taken under.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402

from assist_planner import latency_study  # noqa: E402

GRAPH_RUNS_FILE = 'planner_graph_runs.yaml'


#: Δt of the latency study: the planners' rate in the graph (100 Hz), and the thesis's step.
STUDY_DTS = (0.01, 0.1)
def _cell(o) -> str:
    return f"{'✓' if o.success else '✗'} {o.clearance_m * 1000:.1f}"


def section(out: Path) -> list[str]:
    """Tables, figure and findings of :mod:`assist_planner.latency_study`, then the graph
    runs of the same study (:func:`graph_runs`)."""
    L = latency_study
    res = {dt: L.sweep(dt) for dt in STUDY_DTS}
    key = {dt: {(c.scenario, c.rate_hz, c.latency_s, c.predict): o for c, o in r.items()} for dt, r in res.items()}
    lines = ['\n### Latency-aware planning: measurement rate, latency and prediction\n',
             '`assist sim` with `measurement.in_sim: true`: the planner sees what human_sim publishes — samples at '
             'the rate below, each published the added latency after its stamp (the time it was taken) — instead of '
             'the truth at every step; the metrics are against the truth. *As measured*: '
             '`planner.predict_obstacles: false`, the newest sample used as if it had no age (the thesis had no '
             'latency). *Predicted* (the default): each obstacle moved from its stamp to the step time, C + v τ — the '
             'hands with their measured twist, the dressing axis with the velocity of its last two samples '
             '(`assist_estimator.person_state`). The planner holds until the first sample arrives. Cells: '
             '✓ success / ✗ failure, and the clearance in mm — feeding: the spoon point from the hand surface; '
             'dressing: 30 mm (ring − arm radius) − max ‖X − T‖ on the true axis; negative = collision. '
             'One case: `assist sim feeding --scenario moving_hand_f3 --set human.measurement.in_sim=true '
             '--set human.measurement.rate_hz=15 --set human.measurement.latency_s=0.02 [--set '
             'planner.predict_obstacles=false] --dt 0.01` (dressing: `measurement.*`).\n']
    head = ('| scenario | rate Hz | 0 ms as measured | 0 ms predicted | 20 ms as measured | 20 ms predicted '
            '| 50 ms as measured | 50 ms predicted |\n|---|---|---|---|---|---|---|---|')
    for dt in STUDY_DTS:
        k = key[dt]
        title = 'the planners\' rate in the graph' if dt == 0.01 else 'the thesis\'s step'
        lines.append(f'\n#### Δt = {dt} s ({title})\n')
        lines.append(head)
        for name in L.FEEDING + L.DRESSING:
            for rate in L.RATES:
                cells = [_cell(k[name, rate, lat, pred]) for lat in L.LATENCIES for pred in (False, True)]
                lines.append(f'| {name} | {rate:g} | ' + ' | '.join(cells) + ' |')
    # findings, from the numbers above
    lines.append('\n**Findings** (counted from the tables):\n')
    for dt in STUDY_DTS:
        k = key[dt]
        for task, names in (('feeding', L.FEEDING), ('dressing', L.DRESSING)):
            n = len(names) * len(L.RATES) * len(L.LATENCIES)
            ok = {pred: sum(k[c[0], c[1], c[2], pred].success for c in
                            [(nm, r, la) for nm in names for r in L.RATES for la in L.LATENCIES]) for pred in (False, True)}
            lost = [f'{nm} {r:g} Hz {la * 1000:g} ms' for nm in names for r in L.RATES for la in L.LATENCIES
                    if k[nm, r, la, False].success and not k[nm, r, la, True].success]
            fail_pred = sorted({nm for nm in names for r in L.RATES for la in L.LATENCIES
                                if not k[nm, r, la, True].success})
            lines.append(f'- Δt = {dt} s, {task}: {ok[False]} of {n} cases succeed as measured, {ok[True]} of {n} '
                         f'predicted' + (f'; prediction loses {", ".join(lost)}' if lost else '')
                         + (f'; failures with prediction remain in {", ".join(fail_pred)}' if fail_pred else
                            '; with prediction every case succeeds') + '.')
    k1 = key[0.1]
    never = [nm for nm in ('moving_hand_f4', 'dynamic_a1.5')
             if not any(k1[nm, r, la, pr].success for r in L.RATES for la in L.LATENCIES for pr in (False, True))]
    if never:
        lines.append(f'- **Prediction cannot save {" and ".join(never)} at the thesis\'s Δt = 0.1 s**: they fail in '
                     'every combination, also at 0 ms (30 Hz samples taken at the very step time), because they '
                     'collide with the truth at every step too — as in the thesis (Tables 1.6 and 1.8). Their cause '
                     'is not the age of the measurement (the Euler step against a fast obstacle; for a1.5 its start, '
                     'below), and prediction only removes the age.')
    k0 = key[STUDY_DTS[0]]
    saved = [nm for nm in ('moving_hand_f4', 'dynamic_a1.5')
             if all(k0[nm, r, la, True].success for r in L.RATES for la in L.LATENCIES)]
    if saved:
        lines.append(f'- At Δt = {STUDY_DTS[0]} s (the graph\'s planner rate) {" and ".join(saved)} succeed with '
                     'prediction at every rate and latency above (with the truth they pass at this step '
                     'too: their failure at 0.1 s is partly the step, see the Δt table).')
    lines.append('- At Δt = 0.1 s the 10 Hz rows are the same for 20 and 50 ms: at every step the newest sample is '
                 'the previous one, 0.1 s old.')
    early = [o.worst_t_s for c, o in res[0.1].items() if c.task == 'dressing' and c.predict and not o.success]
    if early:
        lines.append(f'- Every dressing failure left with prediction at Δt = 0.1 s has its largest ‖X − T‖ at '
                     f't ≤ {max(early):.1f} s, as a1.5\'s collision with the truth at every step does: the arm '
                     'moves fastest at t = 0 (ξ̇ = a ξ_max) while the ring starts from rest at A, and until a second '
                     'sample gives the axis a velocity it is used as measured (at Δt = 0.1 s for a whole step on a '
                     'sample up to 0.1 s old).')
    lines.append('- The remaining error of the prediction is that of constant velocity over τ (≤ latency + one '
                 'sample period): ½ a τ², ≤ 5.5 mm for the f = 4 hand (a ≤ 1.6 m/s²) at 30 Hz and 50 ms, plus half a '
                 'sample period of lag for the axis velocity taken from two samples.')
    # figure at the graph's rate
    dt = STUDY_DTS[0]
    k = key[dt]
    fig, axs = plt.subplots(2, 5, figsize=(14, 5.5), sharex=True)
    colors = dict(zip(L.RATES, ('tab:blue', 'tab:orange', 'tab:red')))
    lat_ms = [la * 1000 for la in L.LATENCIES]
    for row, names in enumerate((L.FEEDING, L.DRESSING)):
        for col in range(5):
            ax = axs[row, col]
            if col >= len(names):
                ax.axis('off')
                continue
            nm = names[col]
            for r in L.RATES:
                for pred, ls in ((False, '--'), (True, '-')):
                    ax.plot(lat_ms, [k[nm, r, la, pred].clearance_m * 1000 for la in L.LATENCIES], ls, marker='o',
                            ms=3, color=colors[r], label=f'{r:g} Hz {"predicted" if pred else "as measured"}')
            ax.axhline(0.0, color='k', lw=0.8)
            ax.set_title(nm, fontsize=9)
            ax.grid(alpha=0.3)
            if row == 1:
                ax.set_xlabel('added latency [ms]')
        axs[row, 0].set_ylabel(('hand' if row == 0 else 'ring margin') + ' clearance [mm]')
    axs[0, 0].legend(fontsize=6)
    fig.suptitle(f'assist sim, measured in the sim, Δt = {dt} s: solid = predicted, dashed = as measured',
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out / 'planner_latency.png', dpi=80)
    plt.close(fig)
    lines.append('\n![latency study](planner_latency.png)\n')
    lines += graph_runs()
    return lines


def graph_runs(path: Path | None = None) -> list[str]:
    """The graph runs' table (Markdown lines) from the measurements file: its ``source``
    (how and where they were measured) and one row per command."""
    p = Path(path) if path is not None else Path(str(resources.files(__package__))) / 'data' / GRAPH_RUNS_FILE
    data = yaml.safe_load(p.read_text())
    runs = data.get('runs') or []
    if not runs:
        return []
    lines = ['\n#### In the graph (measured, not recomputed here)\n',
             ' '.join(data['source'].split()) + '\n',
             '| command | prediction | runs succeeded | spoon–hand / ring margin mm | whole-arm clearance mm | note |',
             '|---|---|---|---|---|---|']
    for r in runs:
        lines.append(f"| `{r['command']}` | {r['prediction']} | {r['succeeded']} | {r['clearance_mm']} | "
                     f"{r['arm_clearance_mm']} | {' '.join(str(r.get('note', '')).split())} |")
    return lines
