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
  :meth:`TaskDistribution.writes`;
- ``compare`` (optional): one named choice between override sets (e.g. prediction off/on,
  thesis tuning vs ours). Trials come in groups of ``len(options)`` sharing one scene: trial
  i is scene ``i // k`` run with option ``i % k``, so the options are compared on the same
  scenes (paired);
- ``bins`` (rates per bin of each numeric factor), ``curves`` (the factors the report
  plots), ``report_trials`` and ``graph_trials`` (sample sizes for ``assist report`` and for
  ``assist eval --graph``).

Drawing the trials (seeded by (seed, scene, factor name)) is :mod:`assist_bringup.eval.trials`;
this module only defines and checks the distributions, and maps drawn factor values to
scenario overrides (:meth:`TaskDistribution.scene`).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Callable, Mapping, Optional, Union

import numpy as np
import yaml
from pydantic import Discriminator, Field, Tag, ValidationError, field_validator, model_validator

from .base import Finite, NonNegFloat, Strict
from .registry import (MODELS, SCENARIOS, ParamError, _read_yaml, _set_dotted, _validate, _walk,
                       check_task, config_dir, scenario_tree)

Scalar = Union[bool, int, float, str]
Pair = Annotated[list[Finite], Field(min_length=2, max_length=2)]
IntPair = Annotated[list[int], Field(min_length=2, max_length=2)]
Label = Annotated[str, Field(pattern=r'^[A-Za-z_][A-Za-z0-9_.-]*$')]


def _ordered_pair(v):
    """A [low, high] pair with low <= high (the ends of a range factor)."""
    if v[0] > v[1]:
        raise ValueError(f'low {v[0]} is above high {v[1]}')
    return v


class Uniform(Strict):
    """x ~ U[lo, hi) (x = lo when lo = hi)."""

    uniform: Pair

    @field_validator('uniform')
    @classmethod
    def _ordered(cls, v):
        return _ordered_pair(v)

    @property
    def low(self) -> float:
        return float(self.uniform[0])

    @property
    def high(self) -> float:
        return float(self.uniform[1])

    @property
    def ends(self) -> tuple[float, float]:
        return self.low, self.high

    def draw(self, rng: np.random.Generator) -> float:
        return float(self.low + (self.high - self.low) * rng.random())


class Integers(Strict):
    """n uniform on {lo, lo + 1, ..., hi}."""

    integers: IntPair

    @field_validator('integers')
    @classmethod
    def _ordered(cls, v):
        return _ordered_pair(v)

    @property
    def low(self) -> int:
        return int(self.integers[0])

    @property
    def high(self) -> int:
        return int(self.integers[1])

    @property
    def ends(self) -> tuple[int, int]:
        return self.low, self.high

    def draw(self, rng: np.random.Generator) -> int:
        return int(rng.integers(self.low, self.high + 1))


class Choice(Strict):
    """One of the listed values, each with probability 1/len."""

    choice: Annotated[list[Scalar], Field(min_length=1)]

    @property
    def ends(self) -> tuple[Any, Any]:
        return self.choice[0], self.choice[-1]

    def draw(self, rng: np.random.Generator) -> Any:
        return self.choice[int(rng.integers(len(self.choice)))]


def _spec_kind(v: Any) -> Optional[str]:
    """The spec's kind from its one key (``uniform``, ``integers`` or ``choice``)."""
    if isinstance(v, Mapping) and len(v) == 1:
        k = next(iter(v))
        return k if k in ('uniform', 'integers', 'choice') else None
    if isinstance(v, (Uniform, Integers, Choice)):
        return {Uniform: 'uniform', Integers: 'integers', Choice: 'choice'}[type(v)]
    return None


Spec = Annotated[Union[Annotated[Uniform, Tag('uniform')], Annotated[Integers, Tag('integers')],
                       Annotated[Choice, Tag('choice')]],
                 Discriminator(_spec_kind, custom_error_type='spec_kind',
                               custom_error_message='expected one of {uniform: [lo, hi]}, '
                                                    '{integers: [lo, hi]}, {choice: [v1, v2, ...]}')]


def is_numeric(spec: Spec) -> bool:
    """Uniform and integer ranges are binned; choices are counted per value."""
    return isinstance(spec, (Uniform, Integers))


@dataclass(frozen=True)
class Factor:
    """One quantity drawn per trial: a dotted scenario key (``vary``) or a task factor."""

    name: str
    spec: Spec
    unit: str = ''


class Compare(Strict):
    """Named override sets compared on the same scenes (see the module doc)."""

    name: Label
    options: Annotated[dict[Label, dict[str, Any]], Field(min_length=2)]

    @property
    def labels(self) -> list[str]:
        return list(self.options)

    @property
    def keys(self) -> set[str]:
        return {k for o in self.options.values() for k in o}


class Distribution(Strict):
    """Keys every task's distribution has (see the module doc)."""

    description: str = ''
    scenario: str
    set: dict[str, Any] = {}
    vary: dict[str, Spec] = {}
    compare: Optional[Compare] = None
    bins: Annotated[int, Field(ge=1, le=50)] = 5
    curves: list[str] = []
    report_trials: Annotated[int, Field(ge=1, le=100000)] = 200
    graph_trials: Annotated[int, Field(ge=1, le=1000)] = 4

    # --- task factors (overridden per task) ---------------------------------------------
    def task_factors(self) -> list[Factor]:
        """The task's own factors (not single scenario keys), in drawing order."""
        return []

    def writes(self) -> set[str]:
        """Scenario keys the task factors write."""
        return set()

    def scene(self, values: Mapping[str, Any], rng_for: Callable[[str], np.random.Generator],
              current: Callable[[str], Any]) -> tuple[dict[str, Any], dict[str, Any]]:
        """Scenario overrides of the task factors from their drawn ``values``, and the
        scene's descriptors (computed columns of the results table, e.g. how close the
        nearest hand is to A-B). ``rng_for(name)`` gives a stream of its own for draws that
        are not table columns; ``current(key)`` the trial's value of a scenario key so far."""
        return {}, {}

    def descriptor_names(self) -> list[str]:
        return []

    # --- shared ----------------------------------------------------------------------------
    def factors(self) -> list[Factor]:
        """Every drawn quantity: the ``vary`` keys, then the task factors."""
        return [Factor(k, s) for k, s in self.vary.items()] + self.task_factors()

    def factor_names(self) -> list[str]:
        return [f.name for f in self.factors()]

    def options(self) -> list[Optional[str]]:
        """Compared option labels, or ``[None]``."""
        return self.compare.labels if self.compare else [None]


# ---------------------------------------------------------------------------------------
# Per task
# ---------------------------------------------------------------------------------------
HAND_NAMES = ('right_hand', 'left_hand')


class HandsFactor(Strict):
    """Feeding: ``count`` hands (the right first, then the left) are put in the way; the
    others keep the base scenario's place (resting beside the torso, far from A-B).
    An active hand's centre is uniform in the axis-aligned box around segment A-B,
    [min(A, B) - margin, max(A, B) + margin] (per axis, m); it moves along z by eq. 1.23,
    C(t) = c + [0, 0, a sin(f t)], with peak speed v = a f drawn from ``speed_mps`` and f
    from ``frequency`` (rad/s): a = v / f. Both hands share v and f."""

    count: Integers
    box_margin_m: Annotated[list[NonNegFloat], Field(min_length=3, max_length=3)]
    speed_mps: Uniform
    frequency: Uniform

    @model_validator(mode='after')
    def _ranges(self) -> 'HandsFactor':
        if self.count.low < 0 or self.count.high > len(HAND_NAMES):
            raise ValueError(f'count must lie in [0, {len(HAND_NAMES)}], got {self.count.integers}')
        if self.speed_mps.low < 0:
            raise ValueError(f'speed_mps must be >= 0, got {self.speed_mps.uniform}')
        if self.frequency.low <= 0:
            raise ValueError(f'frequency must be > 0 rad/s, got {self.frequency.uniform}')
        return self


class FeedingDistribution(Distribution):
    hands: Optional[HandsFactor] = None

    def task_factors(self) -> list[Factor]:
        if self.hands is None:
            return []
        return [Factor('hands.count', self.hands.count),
                Factor('hands.speed_mps', self.hands.speed_mps, 'm/s'),
                Factor('hands.frequency', self.hands.frequency, 'rad/s')]

    def writes(self) -> set[str]:
        if self.hands is None:
            return set()
        return {f'human.{h}.{k}' for h in HAND_NAMES
                for k in ('center', 'motion.kind', 'motion.amplitude_m', 'motion.frequency')}

    def descriptor_names(self) -> list[str]:
        """``hands.ab_clearance_m``: surface distance from the nearest active hand (at its
        centre, the middle of its motion) to segment A-B, None without hands. With no hand in
        the way, the table's ``hands.speed_mps`` and ``hands.frequency`` are None too (drawn,
        but they do not apply)."""
        return ['hands.ab_clearance_m'] if self.hands is not None else []

    def scene(self, values, rng_for, current):
        if self.hands is None:
            return {}, {}
        a = np.asarray(current('path.start'), float)
        b = np.asarray(current('path.goal'), float)
        margin = np.asarray(self.hands.box_margin_m, float)
        low, high = np.minimum(a, b) - margin, np.maximum(a, b) + margin
        v, f = values['hands.speed_mps'], values['hands.frequency']
        out: dict[str, Any] = {}
        clearance = math.inf
        for i, hand in enumerate(HAND_NAMES):
            u = rng_for(f'hands.center.{hand}').random(3)   # drawn for every hand: same scene whatever the count
            if i >= values['hands.count']:
                continue
            c = low + (high - low) * u
            out[f'human.{hand}.center'] = [float(x) for x in c]
            moving = v > 0.0
            out[f'human.{hand}.motion.kind'] = 'sine_z' if moving else 'static'
            out[f'human.{hand}.motion.amplitude_m'] = float(v / f) if moving else 0.0
            out[f'human.{hand}.motion.frequency'] = float(f) if moving else 0.0
            clearance = min(clearance, _segment_distance(c, a, b) - float(current(f'human.{hand}.radius')))
        desc: dict[str, Any] = {'hands.ab_clearance_m': clearance if math.isfinite(clearance) else None}
        if values['hands.count'] == 0:      # no hand in the way: its speed and frequency do not apply
            desc.update({'hands.speed_mps': None, 'hands.frequency': None})
        return out, desc


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from point p to segment [a, b] (m)."""
    ab = b - a
    s = float(np.clip(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + s * ab)))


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

#: Task-factor field -> ({factor name: attribute path}) so ``--vary NAME=LO:HI`` can set them.
_TASK_FACTOR_FIELDS: dict[str, dict[str, tuple[str, ...]]] = {
    'feeding': {'hands.count': ('hands', 'count'), 'hands.speed_mps': ('hands', 'speed_mps'),
                'hands.frequency': ('hands', 'frequency')},
    'dressing': {},
    'transport': {'dropout_s': ('dropout_s',)},
    'glass': {'reference_peak_speed_mps': ('reference_peak_speed_mps',)},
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
    dist = _model(task, tree, source)
    check_against_schema(task, dist, source)
    return dist


def _model(task: str, tree: Mapping[str, Any], source: str) -> Distribution:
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


def _key_exists(task: str, base: dict, key: str, source: str, where: str) -> None:
    """ParamError naming ``key`` unless it is a leaf key of the task's scenario tree."""
    node: Any = base
    parts = key.split('.')
    for i, part in enumerate(parts):
        if not isinstance(node, dict) or part not in node:
            valid = ', '.join(sorted(node)) if isinstance(node, dict) else '(not a group)'
            raise ParamError(source, key, f'{where}: unknown {task} scenario key '
                             f'{".".join(parts[:i + 1])!r}; valid here: {valid}')
        node = node[part]
    if isinstance(node, dict):
        raise ParamError(source, key, f'{where}: is a group of parameters; name one of: '
                         + ', '.join(sorted(node)))


def _check_tree(task: str, base: dict, overrides: Mapping[str, Any], source: str) -> None:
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
        _key_exists(task, base, key, source, 'set')
    for key in dist.vary:
        _key_exists(task, base, key, source, 'vary')
    for label, opt in (dist.compare.options.items() if dist.compare else ()):
        for key in opt:
            _key_exists(task, base, key, source, f'compare.options.{label}')
    for key in dist.writes():
        _key_exists(task, base, key, source, 'task factor')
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
        _check_tree(task, base, fixed, source)
    except ParamError as exc:
        raise ParamError(source, exc.key, f'set: {exc.args[0].split(": ", 1)[-1]}') from None
    # each varied key at each end, alone
    for key, spec in dist.vary.items():
        for end, value in zip(('low', 'high'), spec.ends) if not isinstance(spec, Choice) \
                else ((f'choice {v!r}', v) for v in spec.choice):
            try:
                _check_tree(task, base, {**fixed, key: value}, source)
            except ParamError as exc:
                raise ParamError(source, key, f'vary {end} {value!r} is refused by the schema: '
                                 f'{exc.args[0].split(": ", 1)[-1]}') from None
    for label, opt in (dist.compare.options.items() if dist.compare else ()):
        try:
            _check_tree(task, base, {**fixed, **opt}, source)
        except ParamError as exc:
            raise ParamError(source, exc.key, f'compare option {label!r} is refused by the schema: '
                             f'{exc.args[0].split(": ", 1)[-1]}') from None
    # the corner scenes (every factor at its low, then its high end), each compared option
    for corner in (0, 1):
        values = {f.name: f.spec.ends[corner] for f in dist.factors()}
        for opt in dist.options():
            ov = corner_overrides(dist, base, values, opt)
            try:
                _check_tree(task, base, ov, source)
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


# ---------------------------------------------------------------------------------------
# Command-line changes: --set K=V and --vary K=LO:HI
# ---------------------------------------------------------------------------------------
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
        _key_exists(task, base, key, '--vary', 'vary')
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
        _key_exists(task, base, key, '--set', 'set')
        tree['vary'].pop(key, None)
        if dist.compare is not None and key in dist.compare.keys:
            tree['compare'] = None
        tree['set'][key] = value
        tree['curves'] = [c for c in tree['curves'] if c != key]      # a fixed key has no curve
    written = dist.writes()
    # a --set key written by a task factor stays in `set` (applied last, it wins): allow the overlap
    fixed_by_cli = set(sets) & written
    checked = _model(task, {**tree, 'set': {k: v for k, v in tree['set'].items() if k not in fixed_by_cli}},
                     source + ' with --set/--vary')
    check_against_schema(task, checked, source + ' with --set/--vary')
    if fixed_by_cli:
        checked = checked.model_copy(update={'set': dict(tree['set'])})
        for k in fixed_by_cli:
            _check_tree(task, base, {k: sets[k]}, '--set')
    return checked
