"""Which inputs a control tick may act on (no ROS): one guard for every node's streams.

Each stream (``'head'``, ``'target'``, ``'joint_states'`` ...) has a :class:`StreamSpec`.
:meth:`InputGuard.accept` takes a sample (stamp [s] of the node's clock, value) and refuses
it, with the reason, when

- a number in it (or the stamp) is not finite;
- its stamp lies more than ``future_tolerance_s`` ahead of now, is older than the
  stream's ``timeout_s``, or goes back against the newest accepted one;
- it leaves the stream's ``box`` (``lo <= value <= hi`` elementwise), or it moved from the
  newest accepted value by more than ``max_speed * Δt + jump_tol`` (Δt between stamps);

(messages refused earlier, for a wrong frame or a bad quaternion, are counted with
:meth:`InputGuard.reject`). The safety policy (docs/safety.md) is in
:meth:`InputGuard.hold_reason`: a tick must hold when a required stream has no accepted
sample, its newest one is older than ``timeout_s``, or **any** stream refused a sample
and has not since delivered ``resume_after`` good ones in a row.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np


@dataclass(frozen=True)
class StreamSpec:
    """timeout_s: a sample older than this is stale [s]; required: the tick holds without it;
    max_speed: plausible rate of change of the value [unit/s] (None: unchecked) with
    jump_tol [unit] on top; box: (lo, hi) bounds of the value (None: unbounded)."""

    timeout_s: float
    required: bool = True
    max_speed: float | None = None
    jump_tol: float = 0.0
    box: tuple[Sequence[float], Sequence[float]] | None = None

    def __post_init__(self):
        if not (self.timeout_s > 0 and math.isfinite(self.timeout_s)):
            raise ValueError(f'timeout_s must be > 0, got {self.timeout_s}')


class _Stream:
    __slots__ = ('spec', 'value', 'stamp', 'good_run', 'fault', 'lo', 'hi', 'numbers')

    def __init__(self, spec: StreamSpec):
        self.spec = spec
        self.value: Any = None
        self.stamp: float | None = None
        self.good_run = 0
        self.fault: str | None = None
        self.numbers: np.ndarray | None = None      # the accepted value's numbers (jump check)
        self.lo = self.hi = None
        if spec.box is not None:
            self.lo, self.hi = (np.asarray(b, float).ravel() for b in spec.box)


def _numbers(value: Any) -> np.ndarray | None:
    if isinstance(value, np.ndarray) and value.dtype == np.float64:
        return value.ravel()
    try:
        return np.asarray(value, float).ravel()
    except (TypeError, ValueError):
        return None


class InputGuard:
    def __init__(self, streams: Mapping[str, StreamSpec | float], future_tolerance_s: float = 0.05,
                 resume_after: int = 3):
        self.streams = {n: _Stream(s if isinstance(s, StreamSpec) else StreamSpec(float(s)))
                        for n, s in streams.items()}
        self.future_tol = future_tolerance_s
        self.resume_after = max(1, int(resume_after))
        self.rejected = 0
        self.last_reject: str | None = None

    # -- samples ---------------------------------------------------------------------
    def accept(self, name: str, stamp_s: float, value: Any, now_s: float,
               numbers: Iterable[float] | None = None) -> bool:
        """Store the sample if valid (True); else count it, remember why and return False."""
        s = self.streams[name]
        arr = _numbers(value if numbers is None else
                       (numbers if isinstance(numbers, np.ndarray) else list(numbers)))
        reason = self._check(s, stamp_s, arr, now_s)
        if reason is not None:
            self.reject(name, reason)
            return False
        s.value, s.stamp, s.numbers = value, stamp_s, arr
        s.good_run += 1
        if s.fault is not None and s.good_run >= self.resume_after:
            s.fault = None
        return True

    def reject(self, name: str, reason: str) -> None:
        """Count a refused sample of ``name``; the stream holds the tick until it recovers."""
        s = self.streams[name]
        s.good_run = 0
        s.fault = f'{name}: {reason}'
        self.rejected += 1
        self.last_reject = s.fault

    def _check(self, s: _Stream, stamp: float, arr: np.ndarray | None, now: float) -> str | None:
        if not math.isfinite(stamp):
            return 'stamp is not finite'
        if arr is not None and not np.isfinite(arr).all():
            return 'value is not finite'
        if stamp > now + self.future_tol:
            return f'stamp is {stamp - now:.3f} s in the future'
        if now - stamp > s.spec.timeout_s:
            return f'stamp is {now - stamp:.3f} s old (timeout {s.spec.timeout_s} s)'
        if s.stamp is not None and stamp < s.stamp:
            return f'stamp goes back by {s.stamp - stamp:.3f} s'
        if arr is not None and s.lo is not None:
            if arr.shape != s.lo.shape:
                return f'value has {arr.size} numbers, expected {s.lo.size}'
            if (arr < s.lo).any() or (arr > s.hi).any():
                return f'value {np.round(arr, 3).tolist()} outside the plausible box'
        if arr is not None and s.spec.max_speed is not None and s.numbers is not None:
            last = s.numbers
            if last.shape != arr.shape:
                return f'value has {arr.size} numbers, the stream had {last.size}'
            d = arr - last
            jump = math.sqrt(float(d @ d))
            allowed = s.spec.max_speed * max(stamp - s.stamp, 0.0) + s.spec.jump_tol
            if jump > allowed:
                return f'jumps by {jump:.3f} in {stamp - s.stamp:.3f} s (allowed {allowed:.3f})'
        return None

    # -- reading ---------------------------------------------------------------------
    def value(self, name: str) -> Any:
        return self.streams[name].value

    def stamp(self, name: str) -> float | None:
        return self.streams[name].stamp

    def age(self, name: str, now_s: float) -> float:
        st = self.streams[name].stamp
        return math.inf if st is None else now_s - st

    def fresh(self, name: str, now_s: float) -> bool:
        """A valid sample newer than the timeout and no fault pending on the stream."""
        s = self.streams[name]
        return s.fault is None and s.stamp is not None and now_s - s.stamp <= s.spec.timeout_s

    def fresh_value(self, name: str, now_s: float) -> Any:
        return self.streams[name].value if self.fresh(name, now_s) else None

    def hold_reason(self, now_s: float) -> str | None:
        """Why a tick at ``now_s`` must hold, or None (see module doc)."""
        for name, s in self.streams.items():
            if s.fault is not None:
                return f'{s.fault} (resumes after {self.resume_after} good samples)'
            if not s.spec.required:
                continue
            if s.stamp is None:
                return f'no valid {name} yet'
            if now_s - s.stamp > s.spec.timeout_s:
                return f'{name} is stale: newest valid sample {now_s - s.stamp:.2f} s old > {s.spec.timeout_s} s'
        return None
