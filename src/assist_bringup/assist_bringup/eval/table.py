"""The results table (CSV, one row per trial) and its summary.

Columns: ``trial, scene, option, seed, valid, error, success, completion_time_s``, then the
distribution's factors and scene descriptors (:func:`assist_bringup.eval.trials.column_names`),
then the task's metrics (:data:`assist_bringup.eval.worker.METRICS`), then ``cpu_s``.
Floats are written with ``repr`` (round-trip exact), None as an empty cell.

The summary counts only rows that ran (``valid`` and no ``error``): success rate with its 95 %
Wilson interval, collision rate (feeding, dressing: any contact of the arm or tool, judged
where the replayed arm is, :mod:`.arm_check`) or spill rate (glass); for feeding and dressing
also ``robot_contact_rate`` (trials with a robot-caused contact, :mod:`.contacts`),
``person_contact_rate``, ``failure_causes`` ({cause: failed trials}, :mod:`.causes`) and
``solvable_success_rate`` (success over the scenes the causes' criterion counts as
solvable, with ``solvable_n``) and ``planned_collision_rate`` (the sim's own criterion on the
planned tcp point, the collision rate before the arm was modelled); the clearance and
completion-time distributions (quantiles over the successful runs for the time), the same per
compared option, and rates per bin of every factor (equal-width bins over its range; integers
and choices per value), per option too.
"""
from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Iterable, Optional, Sequence

from .specs import Choice, Distribution, Integers

from . import carry_causes
from .causes import CAUSES
from .stats import bin_edges, bin_index, quantiles, rate
from .trials import column_names
from .worker import HEAD, METRICS

#: The event counted beside success, per task (contract: collision_rate / spill_rate).
EVENT: dict[str, tuple[str, str]] = {'feeding': ('collision', 'collision_rate'),
                                     'dressing': ('collision', 'collision_rate'),
                                     'glass': ('spilled', 'spill_rate')}
#: Distributions reported per task: (column, unit, what it is).
DISTRIBUTIONS: dict[str, tuple[tuple[str, str, str], ...]] = {
    'feeding': (('clearance_m', 'm', 'smallest clearance to a hand or the head (negative: inside)'),
                ('arm_clearance_m', 'm', 'whole-arm clearance (links and spoon) to the person, where the arm is'),
                ('completion_time_s', 's', 'completion time of the successful runs')),
    'dressing': (('clearance_m', 'm', "ring's margin to the arm (allowed minus largest axis distance)"),
                 ('arm_clearance_m', 'm', "the robot's links' clearance to the person's arm, where the arm is"),
                 ('completion_time_s', 's', 'completion time of the successful runs')),
    'transport': (('max_error_m', 'm', 'largest end-effector error against the hand + offset'),
                  ('max_error_dropout_m', 'm', 'largest error inside the dropout'),
                  ('completion_time_s', 's', 'completion time of the successful runs')),
    'glass': (('theta_max_rad', 'rad', 'largest slosh angle'),
              ('overshoot_m', 'm', 'overshoot beyond the final reference'),
              ('completion_time_s', 's', 'completion time of the successful runs')),
}
MAX_VALUES_PER_BIN = 10     # integer factors with at most this many values are counted per value


def columns(task: str, dist: Distribution) -> list[str]:
    return list(HEAD) + column_names(dist) + list(METRICS[task]) + ['cpu_s']


def _cell(v: Any) -> str:
    if v is None:
        return ''
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return '[' + ', '.join(_cell(x) for x in v) + ']'
    return str(v)


def write_csv(path: Path, cols: Sequence[str], rows: Iterable[dict[str, Any]]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='') as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([_cell(r.get(c)) for c in cols])
    return path


def _parse(s: str) -> Any:
    if s == '':
        return None
    if s in ('True', 'False'):
        return s == 'True'
    try:
        return int(s)
    except ValueError:
        pass
    try:
        return float(s)
    except ValueError:
        return s


def read_csv(path: Path) -> list[dict[str, Any]]:
    """Rows with typed values (bool, int, float, None, str); ``option`` and ``error`` stay text."""
    with Path(path).open(newline='') as f:
        rows = list(csv.DictReader(f))
    keep = ('option', 'error')
    return [{k: (v if k in keep else _parse(v)) for k, v in r.items()} for r in rows]


def ran(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows that count: valid scenes whose simulation did not raise."""
    return [r for r in rows if r.get('valid') and not r.get('error')]


def _rates(task: str, rows: list[dict[str, Any]]) -> dict[str, Any]:
    s = rate(r['success'] for r in rows)
    out = {'n': s.n, 'success_rate': s.rate, 'success_ci95': list(s.ci95)}
    if task in EVENT:
        col, key = EVENT[task]
        e = rate(r.get(col) for r in rows)
        out[key] = e.rate
        out[key.replace('_rate', '_ci95')] = list(e.ci95)
    if task in CAUSES:
        rc = rate(r.get('robot_contact') for r in rows)
        out['robot_contact_rate'] = rc.rate
        out['robot_contact_ci95'] = list(rc.ci95)
        out['person_contact_rate'] = rate(r.get('contact') == 'person' for r in rows).rate
        out['planned_collision_rate'] = rate(r.get('planned_collision') for r in rows).rate
        causes = {c: 0 for c in CAUSES[task]}
        for r in rows:
            if not r['success'] and r.get('cause'):
                causes[r['cause']] = causes.get(r['cause'], 0) + 1
        out['failure_causes'] = causes
        sol = rate(r['success'] for r in rows if r.get('solvable'))
        out['solvable_n'] = sol.n
        out['solvable_success_rate'] = sol.rate
        out['solvable_success_ci95'] = list(sol.ci95)
    if task in carry_causes.CAUSES:
        out.update(_carry_rates(task, rows))
    return out


def _carry_rates(task: str, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Transport and glass: failure causes (:mod:`.carry_causes`) and the solvable scenes' success."""
    causes = {c: 0 for c in carry_causes.CAUSES[task]}
    for r in rows:
        if not r['success'] and r.get('cause'):
            causes[r['cause']] = causes.get(r['cause'], 0) + 1
    sol = rate(r['success'] for r in rows if r.get('solvable'))
    out = {'failure_causes': causes, 'solvable_n': sol.n, 'solvable_success_rate': sol.rate,
           'solvable_success_ci95': list(sol.ci95)}
    for col, _, _ in DISTRIBUTIONS[task]:
        if col != 'completion_time_s':
            out[col] = quantiles(r.get(col) for r in rows)
    if task == 'glass':
        out['overshoot_within_2cm_rate'] = rate(r.get('overshoot_m') is not None and r['overshoot_m'] <= 0.02
                                                for r in rows).rate
    else:
        tol = carry_causes.TRANSPORT_HALF_SIDE_M
        out['error_within_half_side_rate'] = rate(r.get('max_error_m') is not None and r['max_error_m'] <= tol
                                                  for r in rows).rate
    return out


def factor_bins(dist: Distribution, rows: list[dict[str, Any]], name: str,
                spec=None) -> list[dict[str, Any]]:
    """[{label, lo, hi, rows}] for factor ``name``: equal-width bins over its range (or the
    observed range for a scene descriptor), one per value for choices and small integer ranges."""
    vals = [r.get(name) for r in rows]
    if spec is None:
        spec = next((f.spec for f in dist.factors() if f.name == name), None)
    if isinstance(spec, Choice) or (isinstance(spec, Integers) and spec.high - spec.low + 1 <= MAX_VALUES_PER_BIN):
        values = list(spec.choice) if isinstance(spec, Choice) else list(range(spec.low, spec.high + 1))
        return [{'label': str(v), 'lo': v, 'hi': v, 'rows': [r for r in rows if r.get(name) == v]}
                for v in values]
    if spec is not None:
        lo, hi = float(spec.ends[0]), float(spec.ends[1])
    else:
        finite = [float(v) for v in vals if v is not None]
        if not finite:
            return []
        lo, hi = min(finite), max(finite)
    edges = bin_edges(lo, hi, dist.bins)
    out = [{'label': f'[{edges[i]:.4g}, {edges[i + 1]:.4g}' + (']' if i == len(edges) - 2 else ')'),
            'lo': float(edges[i]), 'hi': float(edges[i + 1]), 'rows': []} for i in range(len(edges) - 1)]
    for r in rows:
        v = r.get(name)
        if v is not None:
            out[bin_index(float(v), edges)]['rows'].append(r)
    return out


def paired(task: str, dist: Distribution, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Each option against the first on the scenes where both ran: how many scenes only one
    of them succeeded in, and the mean difference (option − first) of the task's first
    distribution column (clearance, error or slosh angle)."""
    labels = dist.compare.labels
    col = DISTRIBUTIONS[task][0][0]
    by_scene: dict[int, dict[str, dict[str, Any]]] = {}
    for r in rows:
        by_scene.setdefault(r['scene'], {})[r['option']] = r
    out = {}
    for o in labels[1:]:
        pairs = [(s[labels[0]], s[o]) for s in by_scene.values() if labels[0] in s and o in s]
        diffs = [b[col] - a[col] for a, b in pairs if a.get(col) is not None and b.get(col) is not None]
        out[f'{o}_vs_{labels[0]}'] = {
            'scenes': len(pairs),
            'both_succeed': sum(1 for a, b in pairs if a['success'] and b['success']),
            f'only_{labels[0]}': sum(1 for a, b in pairs if a['success'] and not b['success']),
            f'only_{o}': sum(1 for a, b in pairs if b['success'] and not a['success']),
            f'mean_delta_{col}': float(sum(diffs) / len(diffs)) if diffs else None,
        }
    return out


def summarize(task: str, dist: Distribution, rows: list[dict[str, Any]], *, seed: int,
              table: Optional[str] = None) -> dict[str, Any]:
    """The summary of a results table (see the module doc); the first keys are the contract's."""
    good = ran(rows)
    head = _rates(task, good)
    out: dict[str, Any] = {'task': task, 'trials': len(rows), 'seed': seed,
                           'success_rate': head['success_rate'], 'success_ci95': head['success_ci95']}
    if task in EVENT:
        key = EVENT[task][1]
        out[key] = head[key]
        out[key.replace('_rate', '_ci95')] = head[key.replace('_rate', '_ci95')]
    out['table'] = table
    for key in ('robot_contact_rate', 'robot_contact_ci95', 'person_contact_rate', 'planned_collision_rate',
                'failure_causes', 'solvable_success_rate', 'solvable_success_ci95', 'solvable_n'):
        if key in head:
            out[key] = head[key]
    out['scenario'] = dist.scenario
    out['ran'] = len(good)
    out['invalid'] = sum(1 for r in rows if not r.get('valid'))
    out['errors'] = sum(1 for r in rows if r.get('valid') and r.get('error'))
    if dist.compare is not None:
        out['compare'] = dist.compare.name
        out['by_option'] = {o: _rates(task, [r for r in good if r['option'] == o]) for o in dist.compare.labels}
    if dist.compare is not None:
        out['paired'] = paired(task, dist, good)
    for col, unit, _ in DISTRIBUTIONS[task]:
        src = [r for r in good if r['success']] if col == 'completion_time_s' else good
        out[col] = quantiles(r.get(col) for r in src)
    bins: dict[str, list[dict[str, Any]]] = {}
    for name in column_names(dist):
        entries = []
        for b in factor_bins(dist, good, name):
            e = {'bin': b['label'], 'lo': b['lo'], 'hi': b['hi'], **_rates(task, b['rows'])}
            if dist.compare is not None:
                e['by_option'] = {o: _rates(task, [r for r in b['rows'] if r['option'] == o])
                                  for o in dist.compare.labels}
            entries.append(e)
        bins[name] = entries
    out['bins'] = bins
    out['cpu_s_per_trial'] = quantiles(r.get('cpu_s') for r in rows)['mean']
    return out


def _pct(x: Optional[float]) -> str:
    return '–' if x is None else f'{100 * x:.1f} %'


def _ci(ci: Sequence[float]) -> str:
    return f'[{100 * ci[0]:.1f}, {100 * ci[1]:.1f}] %'


def causes_markdown(task: str, summary: dict[str, Any]) -> str:
    """The failure causes (:mod:`.causes`) as a table: failed trials per cause, all and per option."""
    opts = list(summary.get('by_option', {}))
    cols = [('all', summary)] + [(f"`{o}`", summary['by_option'][o]) for o in opts]
    lines = ['Failure causes (one per failed trial; criteria in docs/evaluation.md):', '',
             '| cause |' + ''.join(f' {c} |' for c, _ in cols), '|---|' + '---|' * len(cols)]
    total = {c: sum(r.get('failure_causes', {}).values()) for c, r in cols}
    for cause in {**CAUSES, **carry_causes.CAUSES}[task]:
        lines.append(f'| `{cause}` |' + ''.join(f" {r.get('failure_causes', {}).get(cause, 0)} |" for _, r in cols))
    lines.append('| failed |' + ''.join(f" {total[c]} of {r.get('n', r.get('ran'))} |" for c, r in cols))
    return '\n'.join(lines) + '\n'


def markdown(task: str, dist: Distribution, summary: dict[str, Any]) -> str:
    """Tables of a summary: headline, per option, distributions, rates per bin."""
    ev = EVENT.get(task)
    lines = [f"**{summary['ran']} trials ran** of {summary['trials']} (seed {summary['seed']}, base scenario "
             f"`{summary['scenario']}`; {summary['invalid']} scenes refused by the schema, "
             f"{summary['errors']} simulator errors).", '']
    arm = task in CAUSES
    hdr = ('| | n | success | 95 % (Wilson) |' + (f' {ev[1].replace("_", " ")} |' if ev else '')
           + (' robot-caused | person-caused | success of the solvable (n) |' if arm else ''))
    lines += [hdr, '|---|---|---|---|' + ('---|' if ev else '') + ('---|---|---|' if arm else '')]

    def row(label, r):
        s = f"| {label} | {r['n']} | {_pct(r['success_rate'])} | {_ci(r['success_ci95'])} |"
        s += f" {_pct(r[ev[1]])} |" if ev else ''
        if arm:
            s += (f" {_pct(r['robot_contact_rate'])} | {_pct(r['person_contact_rate'])} | "
                  f"{_pct(r['solvable_success_rate'])} ({r['solvable_n']}) |")
        return s
    lines.append(row('all', {'n': summary['ran'], **summary}))
    for o, r in summary.get('by_option', {}).items():
        lines.append(row(f"{summary['compare']} = `{o}`", r))
    for name, p in summary.get('paired', {}).items():
        d = {k: v for k, v in p.items() if k.startswith('mean_delta_')}
        lines += ['', f"Paired ({name.replace('_vs_', ' vs ')}, same scenes): {p['scenes']} scenes, both succeed in "
                  f"{p['both_succeed']}, " + ', '.join(f"{k.replace('_', ' ')}: {v}" for k, v in p.items()
                                                     if k.startswith('only_'))
                  + ''.join(f"; mean Δ`{k.removeprefix('mean_delta_')}` {v:+.4g}" for k, v in d.items() if v is not None)
                  + '.']
    if arm or task in carry_causes.CAUSES:
        lines += ['', causes_markdown(task, summary)]
    lines += ['', '| distribution | unit | n | p5 | p25 | median | p75 | p95 |', '|---|---|---|---|---|---|---|---|']
    for col, unit, what in DISTRIBUTIONS[task]:
        q = summary[col]
        f = (lambda v: '–' if v is None else f'{v:.4g}')
        lines.append(f"| {what} (`{col}`) | {unit} | {q['n']} | {f(q['p5'])} | {f(q['p25'])} | "
                     f"{f(q['p50'])} | {f(q['p75'])} | {f(q['p95'])} |")
    opts = dist.compare.labels if dist.compare else []
    for name, entries in summary['bins'].items():
        lines += ['', f'Success rate per bin of `{name}`:', '',
                  '| bin | n | success | 95 % |' + ''.join(f' `{o}` |' for o in opts)
                  + (f' {ev[1].replace("_", " ")} |' if ev else ''),
                  '|---|---|---|---|' + '---|' * len(opts) + ('---|' if ev else '')]
        for e in entries:
            cells = ''.join(f" {_pct(e['by_option'][o]['success_rate'])} (n {e['by_option'][o]['n']}) |" for o in opts)
            lines.append(f"| {e['bin']} | {e['n']} | {_pct(e['success_rate'])} | {_ci(e['success_ci95'])} |{cells}"
                         + (f" {_pct(e[ev[1]])} |" if ev else ''))
    return '\n'.join(lines) + '\n'
