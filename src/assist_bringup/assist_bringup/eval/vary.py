"""Command-line changes of a scene distribution: ``--set K=V`` and ``--vary K=LO:HI``.

:func:`parse_vary` reads ``--vary`` items; :func:`with_command_line` applies both to a
distribution and checks the result against the task's schema again (ParamError naming the
key otherwise).
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import yaml

from assist_common.params.registry import ParamError, scenario_tree

from .distributions import check_against_schema, check_tree, distribution_model, key_exists
from .specs import Distribution

#: Task-factor field -> ({factor name: attribute path}) so ``--vary NAME=LO:HI`` can set them.
_TASK_FACTOR_FIELDS: dict[str, dict[str, tuple[str, ...]]] = {
    'feeding': {'hands.count': ('hands', 'count'), 'hands.speed_mps': ('hands', 'speed_mps'),
                'hands.frequency': ('hands', 'frequency')},
    'dressing': {},
    'transport': {'dropout_s': ('dropout_s',)},
    'glass': {'reference_peak_speed_mps': ('reference_peak_speed_mps',)},
}


def parse_vary(items: list[str]) -> dict[str, list[Any]]:
    """``--vary K=LO:HI`` (or ``K=A:B:C`` for a choice of non-numbers) -> {K: [values]}."""
    out: dict[str, list[Any]] = {}
    for item in items:
        key, sep, raw = item.partition('=')
        key = key.strip()
        parts = raw.split(':')
        if not sep or not key or len(parts) < 2 or any(not p.strip() for p in parts):
            raise ParamError('--vary', item, 'expected KEY=LO:HI')
        try:
            out[key] = [yaml.safe_load(p) for p in parts]
        except yaml.YAMLError as exc:
            raise ParamError('--vary', key, f'bound is not valid YAML: {exc}') from None
    return out


def _spec_for(key: str, values: list[Any], default: Any) -> dict[str, Any]:
    nums = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    if nums:
        if len(values) != 2:
            raise ParamError('--vary', key, f'a numeric range needs exactly LO:HI, got {len(values)} values')
        if any(isinstance(v, float) and not math.isfinite(v) for v in values):
            raise ParamError('--vary', key, 'bounds must be finite numbers')
        if isinstance(default, int) and not isinstance(default, bool):
            if not all(isinstance(v, int) for v in values):
                raise ParamError('--vary', key, f'is an integer key; bounds must be integers, got {values}')
            return {'integers': values}
        return {'uniform': [float(v) for v in values]}
    return {'choice': values}


def with_command_line(task: str, dist: Distribution, sets: Mapping[str, Any],
                      varies: Mapping[str, list[Any]], source: str = 'distribution') -> Distribution:
    """The distribution with ``--set`` and ``--vary`` applied, rechecked against the schema.

    ``--set K=V`` fixes K for every trial: K leaves ``vary``; a compared key ends the
    comparison; applied last, it also wins over a task factor writing K.
    ``--vary K=LO:HI`` draws K per trial (uniform, or integers for an integer key, or a
    choice for booleans/strings ``K=A:B``): K may be a scenario key (it leaves ``set``) or
    one of the task factors (its range is replaced). Unknown keys raise ParamError naming them."""
    tree = dist.model_dump(exclude_defaults=False)
    base = scenario_tree(task, dist.scenario)
    task_fields = _TASK_FACTOR_FIELDS[task]
    for key, values in varies.items():
        if key in task_fields:
            node = tree
            path = task_fields[key]
            for part in path[:-1]:
                if node.get(part) is None:
                    raise ParamError('--vary', key, f'the distribution has no {part!r} block to vary')
                node = node[part]
            spec = _spec_for(key, values, 0 if key == 'hands.count' else 0.0)
            node[path[-1]] = spec
            continue
        key_exists(task, base, key, '--vary', 'vary')
        if dist.compare and key in dist.compare.keys:
            raise ParamError('--vary', key, f'is the compared key (compare: {dist.compare.name}); '
                             'use --set to fix it instead')
        default = base
        for part in key.split('.'):
            default = default[part]
        tree['set'].pop(key, None)
        tree['vary'][key] = _spec_for(key, values, default)
    for key, value in sets.items():
        if key in task_fields:
            raise ParamError('--set', key, 'is a factor of the distribution, not a scenario key; '
                             f'use --vary {key}=V:V to fix it')
        key_exists(task, base, key, '--set', 'set')
        tree['vary'].pop(key, None)
        if dist.compare is not None and key in dist.compare.keys:
            tree['compare'] = None
        tree['set'][key] = value
        tree['curves'] = [c for c in tree['curves'] if c != key]      # a fixed key has no curve
    written = dist.writes()
    # a --set key written by a task factor stays in `set` (applied last, it wins): allow the overlap
    fixed_by_cli = set(sets) & written
    checked = distribution_model(task, {**tree, 'set': {k: v for k, v in tree['set'].items() if k not in fixed_by_cli}},
                     source + ' with --set/--vary')
    check_against_schema(task, checked, source + ' with --set/--vary')
    if fixed_by_cli:
        checked = checked.model_copy(update={'set': dict(tree['set'])})
        for k in fixed_by_cli:
            check_tree(task, base, {k: sets[k]}, '--set')
    return checked
