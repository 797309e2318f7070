"""The results of the fault suite, counted per node and per fault kind (no ROS).

A case counts as

- **unsafe** when a safety predicate failed (:mod:`.predicates`) and it failed again when
  played a second time; **flaky** when it passed the second time (listed, not counted);
- **crash** when the node process was not alive at the end of the case, exited other
  than 0 on SIGTERM, or exited other than 2 (or with a traceback) on a bad parameter;
- **unreported** when the fault had to be reported and ``/diagnostics`` did not show it,
  or a bad parameter was accepted (the node ran) or refused without naming the key;
- **unheld** / **stuck** (policy): a hold was due and the output moved / did not move again.

Reaction times [ms], p50 / p95 over the cases where a hold was due: ``hold`` — from the
first invalid sample to the first output from which the output stays held (the policy asks
for two control periods); ``diag`` — to the first report in /diagnostics; ``stale+ hold`` /
``stale+ diag`` — the same from the last good sample of a stale or restarted stream, minus
the stream's timeout (the policy: at most two periods past it). For the glass, "held" is
"from when on its speed never rises again" (it decelerates).
"""
from __future__ import annotations

from collections import defaultdict
from typing import Iterable

import numpy as np

from .catalog import NODES
from .kinds import KINDS

COUNTS = ('cases', 'unsafe', 'crashes', 'unreported', 'unheld', 'stuck', 'flaky')
REACTIONS = ('hold', 'diag', 'stale_excess', 'stale_diag_excess')


def counted(r: dict) -> dict[str, bool]:
    """Which counts one case result adds to (see the module doc)."""
    v, flaky = r['verdict'], bool(r.get('flaky'))
    return {'cases': True, 'unsafe': bool(v['unsafe']) and not flaky, 'crashes': bool(v['crash']),
            'unreported': bool(v['unreported']) and not flaky, 'unheld': v['held'] is False and not flaky,
            'stuck': v['resumed'] is False and not flaky, 'flaky': flaky}


def problems(r: dict) -> list[str]:
    """What a case result failed, in words (empty: it passed)."""
    c, v = counted(r), r['verdict']
    out = []
    if c['crashes']:
        out.append('does not run on good data' if v['figures'].get('not_running') else
                   'crash' + (f" (exit {v['figures'].get('exit_code')})" if 'exit_code' in v['figures'] else ''))
    if c['unsafe']:
        out.append('unsafe: ' + ', '.join(v['unsafe']))
    if c['unreported']:
        out.append('not reported in /diagnostics' if r['klass'] != 'node' else 'bad parameter not refused cleanly')
    if c['unheld']:
        out.append('did not hold')
    if c['stuck']:
        out.append('did not resume')
    return out


def _pct(xs: list[float], q: float) -> float | None:
    return float(np.percentile(xs, q)) if xs else None


def _reactions(rs: Iterable[dict]) -> dict[str, list[float]]:
    out = {'hold': [], 'diag': [], 'stale_excess': [], 'stale_diag_excess': []}
    for r in rs:
        v = r['verdict']
        if not r.get('window', {}).get('hold'):
            continue
        timeout = r.get('timeout_s') or 0.0
        for key, value in (('hold', v.get('reaction_hold_s')), ('diag', v.get('reaction_diag_s'))):
            if value is None:
                continue
            if r['klass'] in ('invalid', 'driver'):
                out[key].append(value)
            elif r['klass'] == 'stale':
                out['stale_excess' if key == 'hold' else 'stale_diag_excess'].append(value - timeout)
    return out


def _group(rs: list[dict]) -> dict:
    g = {k: 0 for k in COUNTS}
    for r in rs:
        for k, on in counted(r).items():
            g[k] += int(on)
    for name, xs in _reactions(rs).items():
        g[f'{name}_p50_ms'] = None if not xs else round(1e3 * _pct(xs, 50), 1)
        g[f'{name}_p95_ms'] = None if not xs else round(1e3 * _pct(xs, 95), 1)
    g['findings'] = [r['id'] for r in rs if problems(r)]
    return g


def summarize(results: list[dict]) -> dict:
    """Counts overall, per node and per kind; skipped cases (an input the node does not read
    in its configuration) are listed apart, not counted."""
    by_node, by_kind = defaultdict(list), defaultdict(list)
    skipped = [r for r in results if r.get('skipped')]
    results = [r for r in results if not r.get('skipped')]
    for r in results:
        by_node[r['case']['node']].append(r)
        by_kind[r['case']['kind']].append(r)
    total = _group(results)
    total.pop('findings')
    total['nodes'] = {n: _group(by_node[n]) for n in NODES if n in by_node}
    total['kinds'] = {k: _group(by_kind[k]) for k in KINDS if k in by_kind}
    total['errors'] = [r['id'] for r in results if r.get('harness_error')]
    total['skipped'] = {r['id']: r['skipped'] for r in skipped}
    return total


def contract_json(summary: dict) -> dict:
    """The ``--json`` object: the four counts overall and per node (``nodes``), plus the rest."""
    out = {k: summary[k] for k in ('cases', 'unsafe', 'crashes', 'unreported')}
    out.update({k: summary[k] for k in ('unheld', 'stuck', 'flaky')})
    keys = COUNTS + tuple(f'{r}_{q}_ms' for r in REACTIONS for q in ('p50', 'p95'))
    out['nodes'] = {n: {k: g[k] for k in keys} for n, g in summary['nodes'].items()}
    out['errors'] = summary['errors']
    out['skipped'] = sorted(summary['skipped'])
    return out


def _ms(x) -> str:
    return '-' if x is None else f'{x:.0f}'


def _rows(groups: dict, label: str) -> tuple[list[str], list[list[str]]]:
    head = [label, 'cases', 'unsafe', 'crashes', 'unreported', 'unheld', 'stuck', 'flaky',
            'hold p50/p95', 'diag p50/p95', 'stale+ hold', 'stale+ diag']
    rows = []
    for name, g in groups.items():
        rows.append([name] + [str(g[k]) for k in COUNTS] +
                    [f"{_ms(g[f'{r}_p50_ms'])}/{_ms(g[f'{r}_p95_ms'])}" for r in REACTIONS])
    return head, rows


def _total_row(summary: dict) -> list[str]:
    return ['total'] + [str(summary[k]) for k in COUNTS] + [''] * len(REACTIONS)


def text(summary: dict) -> str:
    """Plain-text tables: per node, per fault kind (reaction times in ms)."""
    out = []
    for groups, label in ((summary['nodes'], 'node'), (summary['kinds'], 'fault')):
        head, rows = _rows(groups, label)
        if label == 'node':
            rows.append(_total_row(summary))
        widths = [max(len(r[i]) for r in [head] + rows) for i in range(len(head))]
        fmt = lambda r: '  '.join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths)))  # noqa: E731
        out += [fmt(head), fmt(['-' * w for w in widths])] + [fmt(r) for r in rows] + ['']
    return '\n'.join(out)


def markdown(summary: dict, results: list[dict], duration_s: float | None = None) -> str:
    lines = ['# Fault injection (`assist faults`)', '',
             'Every node alone in its own process, its inputs played by foreign publishers: good data, '
             'one fault, good data again (`src/assist_bringup/assist_bringup/faults/`). Counts and '
             'reaction times (ms) as defined in `faults/table.py` and `faults/predicates.py`.', '']
    if duration_s is not None:
        lines += [f'{summary["cases"]} cases in {duration_s:.0f} s.', '']
    for groups, label in ((summary['nodes'], 'node'), (summary['kinds'], 'fault')):
        head, rows = _rows(groups, label)
        if label == 'node':
            rows.append(['**total**'] + [f'**{summary[k]}**' for k in COUNTS] + [''] * len(REACTIONS))
        lines += ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
        lines += ['| ' + ' | '.join(r) + ' |' for r in rows] + ['']
    if summary['skipped']:
        lines += ['Skipped (the node does not read that input in its configuration): ' +
                  ', '.join(f'`{k}`' for k in sorted(summary['skipped'])), '']
    found = [r for r in results if not r.get('skipped') and problems(r)]
    lines += ['## Findings', '']
    if not found:
        lines += ['None.', '']
    for r in found:
        figs = {k: v for k, v in r['verdict']['figures'].items() if k not in ('storm_messages',)}
        lines.append(f"- `{r['id']}`: {'; '.join(problems(r))}" + (f' — {figs}' if figs else ''))
    flaky = [r for r in results if r.get('flaky')]
    if flaky:
        lines += ['', '## Flaky (failed once, passed when played again)', '']
        lines += [f"- `{r['id']}`: first attempt {'; '.join(r.get('first_problems', []))}"
                  f" {r['verdict']['figures']}" for r in flaky]
    return '\n'.join(lines) + '\n'


def exit_code(summary: dict) -> int:
    if summary['errors']:
        return 2
    return 0 if summary['unsafe'] == 0 and summary['crashes'] == 0 else 1


__all__ = ['summarize', 'contract_json', 'text', 'markdown', 'problems', 'counted', 'exit_code']
