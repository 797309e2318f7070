"""Direct imitation of the hand by the end-effector across the box (thesis §2.1.3).

Eqs. 2.1-2.4 (one-step lag, no filter), for samples k = 0, 1, ...:

    x_EE(0) = x(0) + o,    x_EE(k) = x(k-1) + o          [m]      eq. 2.1, eq. 2.3
    ẋ_EE(0) = ẋ(0),        ẋ_EE(k) = ẋ(k-1)              [m/s]    eq. 2.2, eq. 2.4

(the thesis prints "+ o" in the velocity equations too; a constant offset does not
change a velocity, so it is left out). ``o`` is the constant hand-to-end-effector
offset across the box. Filtered imitation (eqs. 2.15-2.16, x_EE = x̂ + o with x̂ the
tracker's estimate) needs no state of its own: see
:class:`~assist_estimator.imitation_loop.ImitationLoop`, which also holds on unusable
input, ramps back after a hold and decides the end of the task
(:mod:`~assist_estimator.placement`).
"""
from __future__ import annotations

import numpy as np


class DirectImitation:
    """Eqs. 2.1-2.4: the target is the previous sample plus the offset."""

    def __init__(self, offset) -> None:
        self.offset = np.asarray(offset, float).reshape(3)
        self._prev: tuple[float, np.ndarray, np.ndarray] | None = None
        self._last: tuple[float, np.ndarray, np.ndarray] | None = None

    def add_sample(self, t: float, position, velocity=None) -> None:
        """Sample k taken at ``t`` [s]; velocity (m/s) zero when not measured."""
        v = np.zeros(3) if velocity is None else np.asarray(velocity, float).reshape(3)
        self._prev = self._last
        self._last = (float(t), np.asarray(position, float).reshape(3).copy(), v.copy())

    @property
    def last_sample_time(self) -> float | None:
        return None if self._last is None else self._last[0]

    def hand(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(x(k-1), ẋ(k-1)) (eq. 2.3, eq. 2.4), or (x(0), ẋ(0)) after the first sample
        (eq. 2.1, eq. 2.2); None before it."""
        s = self._prev if self._prev is not None else self._last
        return None if s is None else (s[1], s[2])

    def target(self) -> tuple[np.ndarray, np.ndarray] | None:
        h = self.hand()
        return None if h is None else (h[0] + self.offset, h[1])    # + o (eq. 2.1, eq. 2.3)
