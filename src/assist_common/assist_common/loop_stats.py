"""Timing of a control loop, as its diagnostics report it (no ROS).

:class:`LoopStats` keeps the last ``window`` ticks' period (time between tick starts, steady
clock) and duration, and per input the age at use (now − stamp, node clock).
:meth:`LoopStats.summary` gives the figures ``/diagnostics`` carries: over the window the rate,
period mean/p99/max, duration p99 and ``age_<input>_p50/p99``; over the loop's whole life the
late ticks (``late_ticks``: started more than one period after their deadline), the very late
ones (``late_ticks_2p``: more than two periods), the largest lateness (``lateness_max_ms``) and
when it came (``lateness_max_at_s``, seconds after the first tick: start-up or task), and the
longest tick and when (``duration_max_ms``, ``duration_max_at_s``; the tick after a long one
counts as late by the overrun). Once the node knows when its task starts (``task_start``,
steady clock; :class:`~assist_common.task_clock.TaskClock` sets it for the process's loops):
the same two lateness figures from task time 0 on (``task_late_ticks_2p``,
``task_lateness_max_ms``), apart from start-up and discovery. :meth:`LoopStats.rate_ok` is the
frequency check (robot_localization style): WARN when the measured rate falls more than
``tolerance`` (5 %) below nominal.

The loop thread writes (:meth:`tick`, :meth:`input_age`) while the executor thread reads
(:meth:`summary`, :meth:`rate_hz`): the readers copy each deque and the inputs' dict in one
C call (``tuple(...)``, atomic under the GIL) before they compute, so a tick or a first age
of a new input during a summary never raises "mutated during iteration".
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np


class LoopStats:
    def __init__(self, nominal_hz: float, window: int = 2000):
        self.nominal_hz = float(nominal_hz)
        self.period_nominal = 1.0 / self.nominal_hz
        self.periods: deque[float] = deque(maxlen=window)
        self.durations: deque[float] = deque(maxlen=window)
        self.ages: dict[str, deque[float]] = {}
        self.ticks = 0
        self.late_ticks = 0             # started more than one period late (whole life)
        self.late_ticks_2p = 0          # more than two periods late (whole life)
        self.lateness_max = 0.0         # s, whole life
        self.lateness_max_at = 0.0      # s after the first tick, when it happened
        self.duration_max = 0.0         # s, the longest tick (whole life)
        self.duration_max_at = 0.0      # s after the first tick, when it began
        self.task_start: float | None = None   # steady-clock time of task time 0 (None: unknown)
        self.task_late_ticks_2p = 0     # more than two periods late, from task time 0 on
        self.task_lateness_max = 0.0    # s, from task time 0 on
        self._first_start: float | None = None
        self.realtime_priority = 0      # SCHED_FIFO priority of the loop thread (0: normal)
        self.executor_realtime_priority = 0   # ... and of the node's executor thread
        self._last_start: float | None = None
        self._window = window

    def tick(self, start: float, end: float, deadline: float | None = None) -> None:
        """One tick that began at ``start`` and ended at ``end`` (steady clock, s)."""
        if self._last_start is not None:
            self.periods.append(start - self._last_start)
        self._last_start = start
        self.durations.append(end - start)
        if self._first_start is None:
            self._first_start = start
        if end - start > self.duration_max:
            self.duration_max, self.duration_max_at = end - start, start - self._first_start
        late = 0.0 if deadline is None else max(start - deadline, 0.0)
        if late > self.lateness_max:
            self.lateness_max, self.lateness_max_at = late, start - self._first_start
        if late > self.period_nominal:
            self.late_ticks += 1
            if late > 2.0 * self.period_nominal:
                self.late_ticks_2p += 1
        if self.task_start is not None and start >= self.task_start:
            if late > self.task_lateness_max:
                self.task_lateness_max = late
            if late > 2.0 * self.period_nominal:
                self.task_late_ticks_2p += 1
        self.ticks += 1

    def input_age(self, name: str, age_s: float) -> None:
        if math.isfinite(age_s):
            self.ages.setdefault(name, deque(maxlen=self._window)).append(age_s)

    def rate_hz(self) -> float:
        periods = tuple(self.periods)
        return 1.0 / float(np.mean(periods)) if periods else 0.0

    def rate_ok(self, tolerance: float = 0.05) -> bool:
        return not self.periods or self.rate_hz() >= (1.0 - tolerance) * self.nominal_hz

    def summary(self) -> dict[str, float | int]:
        periods, durations = tuple(self.periods), tuple(self.durations)
        p = np.asarray(periods) if periods else np.zeros(1)
        d = np.asarray(durations) if durations else np.zeros(1)
        out: dict[str, float | int] = {
            'rate_hz': round(1.0 / float(p.mean()) if periods else 0.0, 2), 'nominal_hz': self.nominal_hz, 'ticks': self.ticks,
            'period_mean_ms': round(float(p.mean()) * 1e3, 3),
            'period_p99_ms': round(float(np.percentile(p, 99)) * 1e3, 3),
            'period_max_ms': round(float(p.max()) * 1e3, 3),
            'late_ticks': self.late_ticks, 'late_ticks_2p': self.late_ticks_2p,
            'lateness_max_ms': round(self.lateness_max * 1e3, 3),
            'lateness_max_at_s': round(self.lateness_max_at, 3),
            'duration_p99_ms': round(float(np.percentile(d, 99)) * 1e3, 3),
            'duration_max_ms': round(self.duration_max * 1e3, 3),
            'duration_max_at_s': round(self.duration_max_at, 3),
            'realtime_priority': self.realtime_priority,
            'executor_realtime_priority': self.executor_realtime_priority,
        }
        if self.task_start is not None:
            out['task_late_ticks_2p'] = self.task_late_ticks_2p
            out['task_lateness_max_ms'] = round(self.task_lateness_max * 1e3, 3)
        # dict.copy() is one C call that runs no Python code, so the loop thread cannot add an
        # input in the middle of it; iterating the items themselves makes a tuple per item,
        # and an allocation may run the garbage collector and with it other threads.
        for name, a in self.ages.copy().items():
            arr = np.asarray(tuple(a))
            out[f'age_{name}_p50_ms'] = round(float(np.percentile(arr, 50)) * 1e3, 2)
            out[f'age_{name}_p99_ms'] = round(float(np.percentile(arr, 99)) * 1e3, 2)
        return out
