"""Imitation of the hand by the end-effector across the box (thesis §2.1.3-2.1.4).

Direct imitation, eqs. 2.1-2.4 (one-step lag, no filter), for samples k = 0, 1, ...:

    x_EE(0) = x(0) + o,    x_EE(k) = x(k-1) + o          [m]
    ẋ_EE(0) = ẋ(0),        ẋ_EE(k) = ẋ(k-1)              [m/s]

(the thesis prints "+ o" in the velocity equations too; a constant offset does not
change a velocity, so it is left out). Filtered imitation, eqs. 2.15-2.16:
x_EE(k) = x̂ + o with x̂ the tracker's estimate (posterior, or prediction when no
sample came). ``o`` is the constant hand-to-end-effector offset across the box.

:class:`TargetHold` turns a candidate hand state into a command, or holds the last
command (zero velocity) when the input is unusable (stale, lost, none yet): the
robot never moves toward the person on old data. :class:`SettleDetector` says when
the task is over: the hand path has ended and the commanded position has stopped
moving (mean over one window vs the window before, within a tolerance).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Command:
    position: np.ndarray       # end-effector target, m (world)
    velocity: np.ndarray       # feed-forward velocity, m/s
    holding: bool
    reason: str = ''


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
        """(x(k-1), ẋ(k-1)), or (x(0), ẋ(0)) after the first sample; None before it."""
        s = self._prev if self._prev is not None else self._last
        return None if s is None else (s[1], s[2])

    def target(self) -> tuple[np.ndarray, np.ndarray] | None:
        h = self.hand()
        return None if h is None else (h[0] + self.offset, h[1])


class TargetHold:
    """Command = hand + offset, or hold the last command when the input is unusable."""

    def __init__(self, offset, input_timeout_s: float) -> None:
        if not input_timeout_s > 0:
            raise ValueError('input_timeout_s must be > 0')
        self.offset = np.asarray(offset, float).reshape(3)
        self.timeout = float(input_timeout_s)
        self.last: Command | None = None

    def command(self, hand_position, hand_velocity, input_age_s: float, usable: bool = True,
                reason: str = '') -> Command | None:
        """``input_age_s``: how old the hand state is [s]. Returns None while nothing was
        ever commanded and nothing usable has arrived."""
        ok = (usable and hand_position is not None and np.isfinite(input_age_s)
              and input_age_s <= self.timeout)
        if ok:
            p = np.asarray(hand_position, float).reshape(3)
            v = np.zeros(3) if hand_velocity is None else np.asarray(hand_velocity, float).reshape(3)
            ok = bool(np.all(np.isfinite(p)) and np.all(np.isfinite(v)))
            if not ok:
                reason = 'hand state not finite'
        if ok:
            self.last = Command(p + self.offset, v, False)
            return self.last
        if not reason:
            reason = ('no hand state yet' if hand_position is None
                      else f'hand state {input_age_s:.2f} s old (timeout {self.timeout:.2f} s)')
        if self.last is None:
            return None
        return Command(self.last.position, np.zeros(3), True, reason)


class SettleDetector:
    """Done when t ≥ ``path_end_s`` + 2·``window_s`` and the mean commanded position of
    the last ``window_s`` differs from the window before by ≤ ``tolerance_m``."""

    def __init__(self, path_end_s: float, window_s: float, tolerance_m: float) -> None:
        self.path_end, self.window, self.tol = float(path_end_s), float(window_s), float(tolerance_m)
        self._buf: deque[tuple[float, np.ndarray]] = deque()

    def add(self, t: float, position) -> bool:
        self._buf.append((float(t), np.asarray(position, float).reshape(3)))
        while self._buf and self._buf[0][0] < t - 2 * self.window:
            self._buf.popleft()
        return self.done(t)

    def done(self, t: float) -> bool:
        if t < self.path_end + 2 * self.window or len(self._buf) < 2:
            return False
        cut = t - self.window
        recent = [p for s, p in self._buf if s > cut]
        older = [p for s, p in self._buf if s <= cut]
        if not recent or not older:
            return False
        return float(np.linalg.norm(np.mean(recent, axis=0) - np.mean(older, axis=0))) <= self.tol
