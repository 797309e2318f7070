"""Feeding's task factor: the hands put in the way of the spoon's path A-B (geometry, m).

``hands`` in ``feeding.yaml`` (:class:`HandsFactor`): how many hands are in the way, where
(uniform in the box around segment A-B), how fast they move; :class:`FeedingDistribution`
writes them to the scenario's ``human.<hand>`` keys and describes each scene by the surface
distance of the nearest active hand to A-B (``hands.ab_clearance_m``).
"""
from __future__ import annotations

import math
from typing import Annotated, Any, Optional

import numpy as np
from pydantic import Field, model_validator

from assist_common.params.base import NonNegFloat, Strict

from .specs import Distribution, Factor, Integers, Uniform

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
