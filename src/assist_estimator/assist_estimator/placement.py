"""When the box co-transport is over: the person has carried the box and put it down.

The controller knows the person only from its input (the measured or estimated hand),
so the end of the task is decided from that input and from its own command, with the
scenario's ``imitation.settle_s`` (w) and ``imitation.tolerance_final_m`` (tol):

- a position signal x is **still** at t when its mean over the last window and its mean
  over the window before differ by at most tol (both windows w long, the record covers
  2w since the last reset):

      ‖ mean_{s ∈ (t−w, t]} x(s) − mean_{s ∈ (t−2w, t−w]} x(s) ‖ ≤ tol          [m]

  for a constant velocity v the difference is |v|·w, so "still" means a mean speed below
  tol / w (0.04 m/s with the defaults) — means, so tremor averages out;
- the hand has **moved** once the mean of its last window lies farther than
  ``min_travel_m`` from the mean of its first window (the box was carried, not jiggled);
- the box is **placed** (:meth:`PlacementDetector.add` returns True) at the first t when
  the hand has moved, has been still for w without a break, and the commanded position
  is still as well (the end-effector target has stopped moving).

A hold (no usable input) resets the stillness record: the task cannot end on data the
controller does not have. On the thesis's path (0.1 m/s, stop at T) the hand is still
from about T + 0.55 s, so the task ends about T + 2w.
"""
from __future__ import annotations

from collections import deque

import numpy as np

_EPS = 1e-9


class RestDetector:
    """Stillness of one position signal by comparing two adjacent window means (module doc).

    The samples of the two windows are kept in two queues with their running sums, so a
    tick costs O(1) (samples move from the recent window to the older one as time passes)."""

    def __init__(self, window_s: float, tolerance_m: float) -> None:
        if not (window_s > 0 and tolerance_m > 0):
            raise ValueError('window_s and tolerance_m must be > 0')
        self.window, self.tol = float(window_s), float(tolerance_m)
        self.reset()

    def reset(self) -> None:
        self._recent: deque[tuple[float, np.ndarray]] = deque()     # s > t − w
        self._older: deque[tuple[float, np.ndarray]] = deque()      # t − 2w ≤ s ≤ t − w
        self._sum_recent = np.zeros(3)
        self._sum_older = np.zeros(3)
        self._t_first: float | None = None

    def _shift(self, t: float) -> None:
        cut = t - self.window + _EPS
        while self._recent and self._recent[0][0] <= cut:
            item = self._recent.popleft()
            self._sum_recent -= item[1]
            self._older.append(item)
            self._sum_older += item[1]
        while self._older and self._older[0][0] < t - 2 * self.window - _EPS:
            self._sum_older -= self._older.popleft()[1]

    def add(self, t: float, position) -> None:
        t = float(t)
        if self._t_first is None:
            self._t_first = t
        p = np.asarray(position, float).reshape(3).copy()
        self._recent.append((t, p))
        self._sum_recent += p
        self._shift(t)

    def covered(self, t: float) -> bool:
        return self._t_first is not None and t - self._t_first >= 2 * self.window - _EPS

    def recent_mean(self, t: float) -> np.ndarray | None:
        self._shift(t)
        return self._sum_recent / len(self._recent) if self._recent else None

    def difference(self, t: float) -> float | None:
        """‖mean of the last window − mean of the window before‖ [m]; None until covered."""
        if not self.covered(t):
            return None
        self._shift(t)
        if not self._recent or not self._older:
            return None
        return float(np.linalg.norm(self._sum_recent / len(self._recent) - self._sum_older / len(self._older)))

    def still(self, t: float) -> bool:
        d = self.difference(t)
        return d is not None and d <= self.tol


class PlacementDetector:
    """The end of the transport: hand moved, then still for ``window_s``, command still."""

    def __init__(self, window_s: float, tolerance_m: float, min_travel_m: float) -> None:
        if not min_travel_m >= 0:
            raise ValueError('min_travel_m must be >= 0')
        self.window = float(window_s)
        self.min_travel = float(min_travel_m)
        self.hand = RestDetector(window_s, tolerance_m)
        self.command = RestDetector(window_s, tolerance_m)
        self._origin_sum = np.zeros(3)
        self._origin_n = 0
        self._origin_t0: float | None = None
        self.origin: np.ndarray | None = None      # mean hand over its first window, m
        self.travel = 0.0                          # largest ‖window mean − origin‖ so far, m
        self.moved = False
        self.still_since: float | None = None

    def reset(self) -> None:
        """After a hold: stillness must be seen again on fresh input (``moved`` is kept)."""
        self.hand.reset()
        self.command.reset()
        self.still_since = None

    def _note_origin(self, t: float, hand: np.ndarray) -> None:
        if self._origin_t0 is None:
            self._origin_t0 = t
        self._origin_sum += hand
        self._origin_n += 1
        if t - self._origin_t0 >= self.window - _EPS:
            self.origin = self._origin_sum / self._origin_n

    def still_for(self, t: float) -> float:
        """How long the hand has been still without a break [s] (0 when it is not)."""
        return 0.0 if self.still_since is None else t - self.still_since

    def add(self, t: float, hand, command) -> bool:
        """One tick with fresh input: hand position and commanded position [m]. True once placed."""
        t = float(t)
        hand = np.asarray(hand, float).reshape(3)
        if self.origin is None:
            self._note_origin(t, hand)
        self.hand.add(t, hand)
        self.command.add(t, command)
        if self.origin is not None and not self.moved:
            m = self.hand.recent_mean(t)
            if m is not None:
                self.travel = max(self.travel, float(np.linalg.norm(m - self.origin)))
                self.moved = self.travel > self.min_travel
        if self.hand.still(t):
            if self.still_since is None:
                self.still_since = t
        else:
            self.still_since = None
        return (self.moved and self.still_since is not None
                and t - self.still_since >= self.window - _EPS and self.command.still(t))
