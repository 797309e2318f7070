"""Curves of an eval: success (and collision or spill, and for feeding and dressing the
robot-caused contacts) rate per bin of a factor, one line per compared option with its 95 %
Wilson band on success; histograms of the task's distributions.

``success_vs_<factor>.png`` (dots in the factor's name become ``-``) and ``hist_<column>.png``
are written into the output folder; :func:`markdown` links them relatively.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from .specs import Distribution

from .table import DISTRIBUTIONS, EVENT, ran

COLORS = ('tab:blue', 'tab:orange', 'tab:green', 'tab:red', 'tab:purple')


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(plt, fig, path: Path) -> Path:
    """Lay out ``fig``, write it to ``path`` (its folder made), close it; the path."""
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def curve_file(name: str) -> str:
    return f"success_vs_{name.replace('.', '-')}.png"


def hist_file(col: str) -> str:
    return f'hist_{col}.png'


def _x(entries: list[dict[str, Any]]) -> tuple[np.ndarray, list[str], bool]:
    numeric = all(isinstance(e['lo'], (int, float)) and not isinstance(e['lo'], bool) for e in entries)
    if numeric:
        return np.array([(float(e['lo']) + float(e['hi'])) / 2 for e in entries]), [], True
    return np.arange(len(entries), dtype=float), [e['bin'] for e in entries], False


def plot_factor(task: str, dist: Distribution, summary: dict[str, Any], name: str, path: Path,
                title: Optional[str] = None) -> Path:
    """Success (solid), collision/spill (dashed) and robot-caused contact (dotted) rate per
    bin of ``name``."""
    plt = _plt()
    entries = summary['bins'][name]
    x, labels, numeric = _x(entries)
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ev = EVENT.get(task)
    series = ([(o, [e['by_option'][o] for e in entries]) for o in dist.compare.labels]
              if dist.compare else [('all', entries)])
    for i, (label, vals) in enumerate(series):
        c = COLORS[i % len(COLORS)]
        n = np.array([v['n'] for v in vals])
        ok = n > 0
        p = np.array([v['success_rate'] if v['n'] else np.nan for v in vals], float)
        lo = np.array([v['success_ci95'][0] for v in vals])
        hi = np.array([v['success_ci95'][1] for v in vals])
        name_o = f"{dist.compare.name} = {label}" if dist.compare else 'success'
        ax.plot(x[ok], p[ok], 'o-', color=c, label=f'success, {name_o}' if dist.compare else 'success')
        ax.fill_between(x[ok], lo[ok], hi[ok], color=c, alpha=0.15, linewidth=0)
        if ev:
            q = np.array([v[ev[1]] if v['n'] else np.nan for v in vals], float)
            ax.plot(x[ok], q[ok], 's--', color=c, alpha=0.8,
                    label=f"{ev[0]}, {name_o}" if dist.compare else ev[0])
        if vals and 'robot_contact_rate' in vals[0]:
            q = np.array([v['robot_contact_rate'] if v['n'] else np.nan for v in vals], float)
            ax.plot(x[ok], q[ok], '^:', color=c, alpha=0.8,
                    label=f"robot-caused contact, {name_o}" if dist.compare else 'robot-caused contact')
    ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel('rate (band: 95 % Wilson)')
    ax.set_xlabel(name)
    if not numeric:
        ax.set_xticks(x, labels)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc='best')
    n_total = sum(e['n'] for e in entries)       # trials where the factor applies
    ax.set_title(title or f'{task}: success vs {name} ({n_total} trials)', fontsize=9)
    return _save(plt, fig, path)


def plot_hist(task: str, dist: Distribution, rows: list[dict[str, Any]], col: str, unit: str,
              what: str, path: Path) -> Path:
    plt = _plt()
    good = ran(rows)
    if col == 'completion_time_s':
        good = [r for r in good if r['success']]
    groups = ([(o, [r for r in good if r['option'] == o]) for o in dist.compare.labels]
              if dist.compare else [('all', good)])
    vals_all = [float(r[col]) for r in good if r.get(col) is not None]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    if vals_all:
        edges = np.histogram_bin_edges(vals_all, bins=30)
        for i, (label, rs) in enumerate(groups):
            v = [float(r[col]) for r in rs if r.get(col) is not None]
            ax.hist(v, bins=edges, alpha=0.5, color=COLORS[i % len(COLORS)],
                    label=f'{dist.compare.name} = {label} (n {len(v)})' if dist.compare else f'n {len(v)}')
        ax.legend(fontsize=7)
    if col == 'clearance_m':
        ax.axvline(0.0, color='k', linewidth=0.8)
    ax.set_xlabel(f'{col} [{unit}]')
    ax.set_ylabel('trials')
    ax.set_title(f'{task}: {what}', fontsize=9)
    ax.grid(alpha=0.3)
    return _save(plt, fig, path)


def write_all(task: str, dist: Distribution, summary: dict[str, Any], rows: list[dict[str, Any]],
              out_dir: Path, names: Optional[Sequence[str]] = None) -> list[Path]:
    """Every factor's curve (or only ``names``) and every distribution's histogram."""
    out_dir = Path(out_dir)
    paths = [plot_factor(task, dist, summary, n, out_dir / curve_file(n))
             for n in (names if names is not None else list(summary['bins']))
             if summary['bins'].get(n)]
    paths += [plot_hist(task, dist, rows, col, unit, what, out_dir / hist_file(col))
              for col, unit, what in DISTRIBUTIONS[task]]
    return paths


def markdown(task: str, dist: Distribution, summary: dict[str, Any], rel: str,
             names: Optional[Sequence[str]] = None) -> str:
    """Image links (relative folder ``rel``) for the curves and histograms written."""
    names = [n for n in (names if names is not None else list(summary['bins'])) if summary['bins'].get(n)]
    out = [f'![{task}: success vs {n}]({rel}/{curve_file(n)})' for n in names]
    out += [f'![{task}: {what}]({rel}/{hist_file(col)})' for col, _, what in DISTRIBUTIONS[task]]
    return '\n'.join(out) + '\n'
