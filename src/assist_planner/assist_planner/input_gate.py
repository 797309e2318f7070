"""Which inputs a planner tick may act on (no ROS): every required stream present and fresh.

``InputGate(required, timeout_s)`` keeps the newest accepted sample of each stream
(value and stamp [s]). :meth:`accept` refuses non-finite values and stamps that are in
the future, older than the timeout or out of order (counted in ``rejected`` with the
last reason); :meth:`hold_reason` at tick time returns why the planner must hold
(a stream never received, or its newest sample older than ``timeout_s``), or None.
"""
from __future__ import annotations

import math
from typing import Any, Iterable


class InputRejected(ValueError):
    pass


class InputGate:
    def __init__(self, required: Iterable[str], timeout_s: float, future_tolerance_s: float = 0.05):
        self.required = tuple(required)
        self.timeout_s, self.future_tol = timeout_s, future_tolerance_s
        self.values: dict[str, Any] = {}
        self.stamps: dict[str, float] = {}
        self.rejected = 0
        self.last_reject: str | None = None

    def accept(self, name: str, stamp_s: float, value: Any, now_s: float, finite_values: Iterable[float] = ()) -> None:
        try:
            if not math.isfinite(stamp_s):
                raise InputRejected(f'{name}: stamp is not finite')
            if any(not math.isfinite(v) for v in finite_values):
                raise InputRejected(f'{name}: value is not finite')
            if stamp_s > now_s + self.future_tol:
                raise InputRejected(f'{name}: stamp is {stamp_s - now_s:.3f} s in the future')
            if now_s - stamp_s > self.timeout_s:
                raise InputRejected(f'{name}: stamp is {now_s - stamp_s:.3f} s old (timeout {self.timeout_s} s)')
            last = self.stamps.get(name)
            if last is not None and stamp_s < last:
                raise InputRejected(f'{name}: stamp goes back by {last - stamp_s:.3f} s (out of order)')
        except InputRejected as exc:
            self.reject(str(exc))
            raise
        self.values[name], self.stamps[name] = value, stamp_s

    def reject(self, reason: str) -> None:
        """Count a sample refused elsewhere (wrong frame, bad quaternion, ...)."""
        self.rejected += 1
        self.last_reject = reason

    def hold_reason(self, now_s: float) -> str | None:
        for name in self.required:
            st = self.stamps.get(name)
            if st is None:
                return f'no valid {name} yet' + (f' (last rejected: {self.last_reject})' if self.last_reject else '')
            if now_s - st > self.timeout_s:
                return (f'{name} is stale: newest valid sample {now_s - st:.2f} s old > {self.timeout_s} s'
                        + (f' (last rejected: {self.last_reject})' if self.last_reject else ''))
        return None
