"""Run bookkeeping of a planner node (no ROS): the state of each tick, the step it may
take, and the logs the final metrics are computed from.

:meth:`PlannerRun.tick` takes the node clock's time ``now`` [s], the task time ``t`` [s]
(None before ``/assist/start`` / ``~/start``) and the input guard's hold reason
(:meth:`assist_common.input_guard.InputGuard.hold_reason`, None when every input is
fresh and valid), and returns a :class:`Tick`:

1. the step Δt = min(max(now − now_prev, 0), ``max_step_s``) [s]
   (:func:`assist_common.clamp.elapsed`), 0 on the first tick.
   It is measured from the previous tick *whatever its state*, so the first step after
   a hold (or a late tick) never integrates the time the planner stood still, and no
   step exceeds ``max_step_s``;
2. the state, first match:

   - ``done`` / ``failed``: the run has ended (they stay, with their reason);
   - ``stopped``: an operator's stop holds the graph (``stop_reason``,
     :class:`~assist_common.graph_stop.StopLatch`): no step, and no time limit while stopped;
   - ``waiting``: t is None or t < 0;
   - ``failed``: t > ``time_limit_s`` (the run ends here: metrics are computed);
   - ``holding``: the guard gave a reason (it becomes the tick's reason);
   - ``running``: the planner may take one Euler step of Δt (Δt = 0: no step). The
     controller may then mark the tick ``blocked`` (:meth:`block`: the goal is not
     reachable now; it still takes its step, which holds safely) with its reason; the
     next tick starts from the rules above again.

While running the node :meth:`record` s the samples the metrics need (task time first:
a sample at the same t as the last recorded one replaces it, an earlier one is dropped,
so a clock that did not advance between ticks, e.g. under ``use_sim_time``, leaves no
repeated time in the logs, and the last X of every t is kept) and ends the run with :meth:`finish` when its controller says so; ``metrics`` (the
``metrics_fn`` of the logs) is then computed once. ``holding``, ``blocked``, ``stopped`` and ``running`` are
the only states a run can leave; ``blocked_s`` sums the task time of blocked ticks.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

from assist_common.clamp import elapsed
from assist_common.task_status import TaskState

MetricsFn = Callable[[Mapping[str, list]], dict]


@dataclass(frozen=True)
class Tick:
    state: TaskState
    reason: str
    t: float | None
    dt: float                   # [s] the step this tick may take (0 unless running)

    @property
    def running(self) -> bool:
        return self.state is TaskState.RUNNING


class PlannerRun:
    def __init__(self, time_limit_s: float, max_step_s: float, metrics_fn: MetricsFn | None = None):
        if not max_step_s > 0.0:
            raise ValueError(f'max_step_s must be > 0, got {max_step_s}')
        self.time_limit_s, self.max_step_s = float(time_limit_s), float(max_step_s)
        self.metrics_fn = metrics_fn
        self.state = TaskState.WAITING
        self.reason = 'waiting for /assist/start'
        self.t: float | None = None
        self.ticks = 0
        self.logs: dict[str, list] = {}
        self.metrics: dict | None = None
        self.blocked_s = 0.0
        self._last_now: float | None = None

    # -- ticks -----------------------------------------------------------------------
    def tick(self, now: float, t: float | None, hold_reason: str | None,
             stop_reason: str | None = None) -> Tick:
        """``stop_reason``: why the graph is stopped (None: it is not)."""
        dt = 0.0 if self._last_now is None else elapsed(now, self._last_now, self.max_step_s)
        self._last_now = now
        self.ticks += 1
        self.t = t
        if self.state.terminal:
            pass
        elif stop_reason is not None:
            self.state, self.reason = TaskState.STOPPED, stop_reason
        elif t is None or t < 0.0:
            self.state, self.reason = TaskState.WAITING, 'waiting for /assist/start'
        elif t > self.time_limit_s:
            self.finish(TaskState.FAILED, f'time limit {self.time_limit_s:g} s reached')
        elif hold_reason is not None:
            self.state, self.reason = TaskState.HOLDING, hold_reason
        else:
            self.state, self.reason = TaskState.RUNNING, ''
        return Tick(self.state, self.reason, t, dt if self.state is TaskState.RUNNING else 0.0)

    def block(self, reason: str, dt: float = 0.0) -> None:
        """Mark this running tick ``blocked`` with ``reason`` (``dt``: its step, added to
        ``blocked_s``); no effect in any other state."""
        if self.state is TaskState.RUNNING:
            self.state, self.reason = TaskState.BLOCKED, reason
            self.blocked_s += dt

    def finish(self, state: TaskState, reason: str) -> None:
        """End the run (``done`` or ``failed``) and compute the metrics of the logs once."""
        if not state.terminal:
            raise ValueError(f'finish() takes done or failed, got {state.value}')
        if self.state.terminal:
            return
        self.state, self.reason = state, reason
        if self.metrics_fn is not None and self.logs.get('t'):
            self.metrics = self.metrics_fn(self.logs)

    # -- logs ------------------------------------------------------------------------
    def record(self, t: float, **samples: Any) -> bool:
        """Append one sample per key (``t`` plus ``samples``); at the last recorded t the
        sample replaces the last one; False (dropped) when t lies before it."""
        ts = self.logs.setdefault('t', [])
        if ts and t < ts[-1]:
            return False
        if ts and t == ts[-1]:
            for key, value in samples.items():
                self.logs[key][-1] = value
            return True
        ts.append(t)
        for key, value in samples.items():
            self.logs.setdefault(key, []).append(value)
        return True

    @property
    def ended(self) -> bool:
        return self.state.terminal
