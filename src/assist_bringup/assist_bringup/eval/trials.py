"""Trials from a distribution and a seed: the same scene for trial i of seed s everywhere.

Scene j's value of factor ``name`` is drawn from its own generator,
``numpy.random.default_rng(SeedSequence([s, j, crc32(name)]))``, so it depends only on
(s, j, name): not on N, on the batch the trial runs in, on the worker, nor on which other
factors the distribution has (adding a ``--vary`` leaves the others' draws alone).
With a compared choice of k options, trial i is scene ``i // k`` run with option ``i % k``
(paired: the options meet the same scenes). The scenario's own ``seed`` (measurement noise
and losses in human_sim) is ``SeedSequence([s, j]).generate_state(1)[0]``, shared by the
options of a scene too.
"""
from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from assist_common.params.registry import scenario_tree

from .distributions import scene_and_descriptors
from .specs import Distribution


@dataclass(frozen=True)
class Trial:
    """One run: its index, scene, compared option, the drawn factor values and scene
    descriptors (table columns), and the scenario overrides on top of ``scenario``."""

    index: int
    scene: int
    option: Optional[str]
    scenario: str
    seed: int                                   # the scenario's ``seed`` key
    values: dict[str, Any] = field(default_factory=dict)
    overrides: dict[str, Any] = field(default_factory=dict)


def factor_rng(seed: int, scene: int, name: str) -> np.random.Generator:
    """The generator of factor ``name`` in scene ``scene`` of seed ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(scene), zlib.crc32(name.encode())]))


def scene_seed(seed: int, scene: int) -> int:
    """The scenario ``seed`` of scene ``scene`` (measurement noise and losses)."""
    return int(np.random.SeedSequence([int(seed), int(scene)]).generate_state(1)[0])


def draw_scene(dist: Distribution, seed: int, scene: int) -> dict[str, Any]:
    """Scene ``scene``'s drawn factor values."""
    return {f.name: f.spec.draw(factor_rng(seed, scene, f.name)) for f in dist.factors()}


def make_trials(task: str, dist: Distribution, n: int, seed: int, start: int = 0) -> list[Trial]:
    """Trials ``start .. start + n - 1`` of ``seed``."""
    base = scenario_tree(task, dist.scenario)
    options = dist.options()
    k = len(options)
    out: list[Trial] = []
    scenes: dict[int, dict[str, Any]] = {}
    for i in range(start, start + n):
        j, opt = i // k, options[i % k]
        if j not in scenes:
            scenes[j] = draw_scene(dist, seed, j)
        values = scenes[j]
        ov, desc = scene_and_descriptors(dist, base, values, lambda name, _j=j: factor_rng(seed, _j, name), opt)
        if 'seed' not in dist.set:          # a --set seed=S is kept (every scene then shares its noise)
            ov['seed'] = scene_seed(seed, j)
        out.append(Trial(i, j, opt, dist.scenario, int(ov.get('seed', 0)), {**values, **desc}, ov))
    return out


def column_names(dist: Distribution) -> list[str]:
    """The table's factor and descriptor columns, in order."""
    return dist.factor_names() + dist.descriptor_names()
