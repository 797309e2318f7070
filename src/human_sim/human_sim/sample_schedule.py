"""Which measurement samples are due for publication at a task time (no ROS).

Sample k of the person's measurement is taken at task time t_k = k / rate_hz and published
once, as soon as the task time t (now − t0 of ``/assist/start``) reaches it, stamped
t0 + t_k. Nothing is due before the start (t < 0).

A start heard late (its stamp already more than ``max_backlog_s`` in the past at the first
call, e.g. a ``~/start`` service call elsewhere, or human_sim joining a running task) does
not flood the graph with the whole backlog: the samples older than ``max_backlog_s`` are
skipped (they would arrive stale for every consumer), the newer ones are published at once.
"""
from __future__ import annotations

import math


class SampleSchedule:
    def __init__(self, rate_hz: float, max_backlog_s: float = 1.0):
        if not rate_hz > 0:
            raise ValueError(f'rate_hz must be > 0, got {rate_hz}')
        if not max_backlog_s >= 0:
            raise ValueError(f'max_backlog_s must be >= 0, got {max_backlog_s}')
        self.rate_hz = float(rate_hz)
        self.max_backlog_s = float(max_backlog_s)
        self.next: int | None = None     # first sample not yet handed out
        self.skipped = 0                 # samples left out because the start was heard late

    def _count_until(self, t: float) -> int:
        """Number of samples with t_k <= t (sample 0 at t = 0)."""
        return math.floor(t * self.rate_hz + 1e-9) + 1 if t >= 0 else 0

    def due(self, t: float) -> range:
        """The sample indices k to publish now, at task time ``t`` [s], each once, in order."""
        if t < 0:
            return range(0)
        if self.next is None:
            self.next = self._count_until(t - self.max_backlog_s)
            self.skipped = self.next
        end = self._count_until(t)
        out = range(self.next, end)
        self.next = max(self.next, end)
        return out
