"""A log line at most once per period, decided before the logger is reached (no ROS).

Why: rclpy's ``throttle_duration_sec`` is checked only after the logger has looked up its
caller (``inspect.getframeinfo``, which reads the caller's source file): a suppressed
``warn(..., throttle_duration_sec=1.0)`` cost 0.36 ms here back to back, more right after a
loop's sleep. A node that logs each refused sample from its control loop would so run late
exactly while its input is bad. :meth:`LogThrottle.emit` decides with one clock read; the
line that goes out says how many were left out since.

``LogThrottle(period_s)``; ``emit(log, text)``: ``log`` is a logger method (``logger.warn``);
returns whether it logged.
"""
from __future__ import annotations

import time
from typing import Callable


class LogThrottle:
    def __init__(self, period_s: float, clock: Callable[[], float] = time.monotonic):
        if not period_s > 0.0:
            raise ValueError(f'period_s must be > 0, got {period_s!r}')
        self.period_s = float(period_s)
        self._clock = clock
        self._last: float | None = None
        self.suppressed = 0        # left out since the last line that went out

    def ready(self) -> bool:
        """True (and the period restarts) when a line may go out now."""
        now = self._clock()
        if self._last is not None and now - self._last < self.period_s:
            self.suppressed += 1
            return False
        self._last = now
        return True

    def emit(self, log: Callable[[str], object], text: str) -> bool:
        if not self.ready():
            return False
        line = text
        if self.suppressed:
            line += f' ({self.suppressed} more in the last {self.period_s:g} s)'
            self.suppressed = 0
        log(line)
        return True
