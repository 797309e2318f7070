"""Scene distributions for ``assist eval``: what changes from one trial to the next.

One file per task, ``config/distributions/<task>.yaml``, validated here as strictly as the
scenarios (pydantic, no unknown keys, no NaN, ranges), and checked against the task's
parameter schema: every dotted key it names must be a scenario key, and each bound must be a
value the schema accepts — otherwise :class:`~assist_common.params.registry.ParamError`
names the file and the key (``assist eval`` exits 2).

A distribution holds

- ``description``: what is compared, in words (the report quotes it);
- ``scenario``: the base scenario every trial starts from;
- ``set``: fixed overrides ``{dotted.key: value}`` applied to every trial (last: they win);
- ``vary``: scenario keys drawn per trial, ``{dotted.key: spec}`` with spec one of
  ``{uniform: [lo, hi]}`` (float, U[lo, hi)), ``{integers: [lo, hi]}`` (inclusive) or
  ``{choice: [v1, v2, ...]}`` (each equally likely);
- the task's own factors, which are not single scenario keys (feeding ``hands``: how many
  hands are in the way, where, how fast; transport ``dropout_s``: dropout length in
  seconds; glass ``reference_peak_speed_mps``), each writing the scenario keys it lists in
  :meth:`~.specs.Distribution.writes`;
- ``compare`` (optional): one named choice between override sets (e.g. prediction off/on,
  thesis tuning vs ours). Trials come in groups of ``len(options)`` sharing one scene: trial
  i is scene ``i // k`` run with option ``i % k``, so the options are compared on the same
  scenes (paired);
- ``bins`` (rates per bin of each numeric factor), ``curves`` (the factors the report
  plots), ``report_trials`` and ``graph_trials`` (sample sizes for ``assist report`` and for
  ``assist eval --graph``).

The specs and the shared keys are :mod:`.specs`, feeding's hands :mod:`.feeding_hands`,
``--set``/``--vary`` on the command line :mod:`.vary`. Drawing the trials (seeded by (seed,
scene, factor name)) is :mod:`.trials`; this module defines the other tasks' factors, loads
and checks the distributions, and maps drawn factor values to scenario overrides
(:func:`scene_and_descriptors`).
"""
from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Callable, Mapping, Optional

import numpy as np
from pydantic import ValidationError, field_validator

from assist_common.params.registry import (SCENARIOS, ParamError, _read_yaml, _set_dotted, _validate, _walk,
                                           check_task, config_dir, dotted_parent, scenario_tree)

from .feeding_hands import FeedingDistribution
from .specs import Choice, Distribution, Factor, Uniform

class DressingDistribution(Distribution):
    pass


class TransportDistribution(Distribution):
    """``dropout_s``: the dropout lasts round(dropout_s * hand.sample_rate_hz) samples (the
    trial's rate), written to ``hand.dropout_samples``."""

    dropout_s: Optional[Uniform] = None

    @field_validator('dropout_s')
    @classmethod
    def _nonneg(cls, v):
        if v is not None and v.low < 0:
            raise ValueError(f'must be >= 0 s, got {v.uniform}')
        return v

    def task_factors(self) -> list[Factor]:
        return [Factor('dropout_s', self.dropout_s, 's')] if self.dropout_s is not None else []

    def writes(self) -> set[str]:
        return {'hand.dropout_samples'} if self.dropout_s is not None else set()

    def scene(self, values, rng_for, current):
        if self.dropout_s is None:
            return {}, {}
        n = int(round(values['dropout_s'] * float(current('hand.sample_rate_hz'))))
        return {'hand.dropout_samples': n}, {}


class GlassDistribution(Distribution):
    """``reference_peak_speed_mps``: a smooth (quintic) reference whose peak speed is v:
    duration T = 1.875 |x_f| / v (human_sim.glass_reference), written to
    ``reference.kind: smooth`` and ``reference.duration_s``."""

    reference_peak_speed_mps: Optional[Uniform] = None

    @field_validator('reference_peak_speed_mps')
    @classmethod
    def _positive(cls, v):
        if v is not None and v.low <= 0:
            raise ValueError(f'must be > 0 m/s, got {v.uniform}')
        return v

    def task_factors(self) -> list[Factor]:
        v = self.reference_peak_speed_mps
        return [Factor('reference_peak_speed_mps', v, 'm/s')] if v is not None else []

    def writes(self) -> set[str]:
        return {'reference.kind', 'reference.duration_s'} if self.reference_peak_speed_mps else set()

    def scene(self, values, rng_for, current):
        if self.reference_peak_speed_mps is None:
            return {}, {}
        xf = abs(float(current('reference.x_final_m')))
        return {'reference.kind': 'smooth',
                'reference.duration_s': max(1.875 * xf / values['reference_peak_speed_mps'], 1e-3)}, {}


DISTRIBUTIONS: dict[str, type[Distribution]] = {
    'feeding': FeedingDistribution,
    'dressing': DressingDistribution,
    'transport': TransportDistribution,
    'glass': GlassDistribution,
}


# ---------------------------------------------------------------------------------------
# Loading and checking
# ---------------------------------------------------------------------------------------
def distribution_path(task: str) -> Path:
    return config_dir() / 'distributions' / f'{task}.yaml'


def load_distribution(task: str, path: str | Path | None = None) -> Distribution:
    """The task's distribution (default file, or ``path``), validated and checked against
    the task's schema; raises :class:`ParamError`."""
    check_task(task)
    p = Path(path) if path is not None else distribution_path(task)
    return distribution_from_tree(task, _read_yaml(p), str(p))


def distribution_from_tree(task: str, tree: Mapping[str, Any], source: str) -> Distribution:
    """Validate a distribution tree (as read from YAML) and check it against the schema."""
    dist = distribution_model(task, tree, source)
    check_against_schema(task, dist, source)
    return dist


def distribution_model(task: str, tree: Mapping[str, Any], source: str) -> Distribution:
    """The task's distribution model of ``tree``; pydantic errors become ParamError."""
    check_task(task)
    try:
        return DISTRIBUTIONS[task].model_validate(dict(tree))
    except ValidationError as exc:
        err = exc.errors()[0]
        loc: list[str] = []
        for part in map(str, err['loc']):       # a spec's tag repeats its key: ('integers', 'integers')
            if not loc or part != loc[-1]:
                loc.append(part)
        msg = err['msg'].removeprefix('Value error, ')
        if err['type'] == 'missing':
            msg = 'missing key'
        elif err['type'] == 'extra_forbidden':
            msg = 'unknown key'
        elif err['type'] == 'spec_kind':
            msg = f"{msg}, got {err.get('input')!r}"
        elif err['type'] != 'value_error':
            msg = f"{msg} (got {err.get('input')!r})"
        raise ParamError(source, '.'.join(loc), msg) from None


def key_exists(task: str, base: dict, key: str, source: str, where: str) -> None:
    """ParamError naming ``key`` unless it is a leaf key of the task's scenario tree."""
    parent, part = dotted_parent(base, key, source, f'{where}: unknown {task} scenario key', '(not a group)')
    node = parent[part]
    if isinstance(node, dict):
        raise ParamError(source, key, f'{where}: is a group of parameters; name one of: '
                         + ', '.join(sorted(node)))


def check_tree(task: str, base: dict, overrides: Mapping[str, Any], source: str) -> None:
    tree = copy.deepcopy(base)
    for k, v in overrides.items():
        _set_dotted(tree, k, v, source)
    _validate(task, tree, source)


def check_against_schema(task: str, dist: Distribution, source: str) -> None:
    """Every key named must be a scenario key; every bound and option must validate; the
    fixed, varied, compared and task-written keys must not overlap; the scenes at all-low
    and all-high factor values must validate. Raises :class:`ParamError`."""
    if dist.scenario not in SCENARIOS[task]:
        raise ParamError(source, 'scenario', f'unknown {task} scenario {dist.scenario!r}; valid: '
                         + ', '.join(SCENARIOS[task]))
    base = scenario_tree(task, dist.scenario)
    for key in dist.set:
        key_exists(task, base, key, source, 'set')
    for key in dist.vary:
        key_exists(task, base, key, source, 'vary')
    for label, opt in (dist.compare.options.items() if dist.compare else ()):
        for key in opt:
            key_exists(task, base, key, source, f'compare.options.{label}')
    for key in dist.writes():
        key_exists(task, base, key, source, 'task factor')
    task_names = {f.name for f in dist.task_factors()}
    scenario_keys = {k for k, _ in _walk(base)}
    if task_names & scenario_keys:
        raise ParamError(source, sorted(task_names & scenario_keys)[0], 'a task factor may not be named like a scenario key')
    groups = {'set': set(dist.set), 'vary': set(dist.vary),
              'compare': dist.compare.keys if dist.compare else set(), 'task factors': dist.writes()}
    names = list(groups)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            both = groups[a] & groups[b]
            if both:
                raise ParamError(source, sorted(both)[0], f'is in both {a} and {b}')
    for name in dist.curves:
        if name not in dist.factor_names() + dist.descriptor_names():
            raise ParamError(source, 'curves', f'{name!r} is not a factor of this distribution; '
                             'factors: ' + ', '.join(dist.factor_names() + dist.descriptor_names()))
    fixed = dict(dist.set)
    try:
        check_tree(task, base, fixed, source)
    except ParamError as exc:
        raise ParamError(source, exc.key, f'set: {exc.args[0].split(": ", 1)[-1]}') from None
    # each varied key at each end, alone
    for key, spec in dist.vary.items():
        for end, value in zip(('low', 'high'), spec.ends) if not isinstance(spec, Choice) \
                else ((f'choice {v!r}', v) for v in spec.choice):
            try:
                check_tree(task, base, {**fixed, key: value}, source)
            except ParamError as exc:
                raise ParamError(source, key, f'vary {end} {value!r} is refused by the schema: '
                                 f'{exc.args[0].split(": ", 1)[-1]}') from None
    for label, opt in (dist.compare.options.items() if dist.compare else ()):
        try:
            check_tree(task, base, {**fixed, **opt}, source)
        except ParamError as exc:
            raise ParamError(source, exc.key, f'compare option {label!r} is refused by the schema: '
                             f'{exc.args[0].split(": ", 1)[-1]}') from None
    # the corner scenes (every factor at its low, then its high end), each compared option
    for corner in (0, 1):
        values = {f.name: f.spec.ends[corner] for f in dist.factors()}
        for opt in dist.options():
            ov = corner_overrides(dist, base, values, opt)
            try:
                check_tree(task, base, ov, source)
            except ParamError as exc:
                raise ParamError(source, exc.key, f'the scene with every factor at its '
                                 f'{"low" if corner == 0 else "high"} end is refused by the schema: '
                                 f'{exc.args[0].split(": ", 1)[-1]}') from None


def corner_overrides(dist: Distribution, base: dict, values: Mapping[str, Any],
                     option: Optional[str]) -> dict[str, Any]:
    """The overrides of one scene from factor ``values`` (no randomness left but the task
    factors' own streams, here fixed at 0.5): used for the schema checks."""
    class _Half:
        def random(self, n=None):
            return np.full(n, 0.5) if n is not None else 0.5
    return scene_overrides(dist, base, values, lambda name: _Half(), option)


def scene_overrides(dist: Distribution, base: dict, values: Mapping[str, Any],
                    rng_for: Callable[[str], Any], option: Optional[str]) -> dict[str, Any]:
    """Scenario overrides of one trial, in order: ``vary`` values, task factors, the compared
    option, ``set`` (fixed keys win). ``base`` is the base scenario's tree."""
    ov, _ = scene_and_descriptors(dist, base, values, rng_for, option)
    return ov


def scene_and_descriptors(dist: Distribution, base: dict, values: Mapping[str, Any],
                          rng_for: Callable[[str], Any], option: Optional[str]
                          ) -> tuple[dict[str, Any], dict[str, Any]]:
    ov: dict[str, Any] = {k: values[k] for k in dist.vary}

    def current(key: str) -> Any:
        if key in dist.set:
            return dist.set[key]
        if key in ov:
            return ov[key]
        node: Any = base
        for part in key.split('.'):
            node = node[part]
        return node
    extra, desc = dist.scene(values, rng_for, current)
    ov.update(extra)
    if option is not None and dist.compare is not None:
        ov.update(dist.compare.options[option])
    ov.update(dist.set)
    return ov, desc
