"""The sampling specs of a scene distribution, and the keys every task's distribution has.

A ``vary`` entry (and each task factor) is drawn per trial from one spec:

- ``{uniform: [lo, hi]}`` (:class:`Uniform`): a float, x ~ U[lo, hi) (x = lo when lo = hi);
- ``{integers: [lo, hi]}`` (:class:`Integers`): an integer, lo..hi inclusive;
- ``{choice: [v1, v2, ...]}`` (:class:`Choice`): each value equally likely.

:class:`Distribution` holds the keys every task's distribution file has (see
:mod:`assist_bringup.eval.distributions`); the task models add their own factors
(:meth:`Distribution.task_factors`) and map drawn values to scenario overrides
(:meth:`Distribution.scene`). Validated strictly (pydantic: no unknown keys, no NaN,
ordered ranges).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any, Callable, Mapping, Optional, Union

import numpy as np
from pydantic import Discriminator, Field, Tag, field_validator

from assist_common.params.base import Finite, Strict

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
