"""A node's control loop in its own thread, ticking to absolute deadlines.

As moveit_servo and ros2_control run theirs: the tick does not wait in the executor's
queue behind subscriptions and diagnostics, and a late tick does not shift the ones
after it (deadline k = start + k·period; after an overrun of more than one period the
schedule restarts from now instead of bursting). Subscriptions only store the newest
sample; the tick reads them. Time base: the steady clock (``time.monotonic``) for
deadlines and dt; stamps and task time come from the node's clock inside the tick.

``ControlLoop(rate_hz, tick, name)``: ``tick(dt)`` gets the steady-clock time since the
previous tick [s] (0 on the first); the first tick comes one period after the start, as an
executor timer's. Loops created inside :func:`deferred_start` (``spin_node`` builds the node
in it) start when the block ends, i.e. after the node's constructor has returned, so a tick
may read ``self.loop`` and anything the constructor sets after creating the loop; elsewhere
an autostarted loop starts at once (use ``autostart=False`` and ``start()`` after the
assignment when that matters). :attr:`stats` is a :class:`LoopStats`. ``stop()``
ends the thread (``spin_node`` calls the node's ``stop()``, which should call it).
An exception in ``tick`` is logged by the caller's ``on_error`` and ends the loop;
``error`` holds it so the node can report it and exit.

The GIL: while the executor thread runs Python (a diagnostics message, a marker array), a
loop thread that wakes at its deadline waits for the interpreter's switch interval (5 ms by
default) before it may run - two and a half periods at 500 Hz. Starting a loop lowers the
process's switch interval (:func:`sys.setswitchinterval`) to at most a quarter of its period
(0.5 ms at 500 Hz), so the wait is bounded by that instead.

Real-time scheduling, as ros2_control's controller manager (``thread_priority``, 50) and the
UR driver run their loops: with ``ASSIST_RT_PRIORITY`` = p (1..99) in the environment (the
graph description's ``realtime_priority``, passed by ``assist run`` and the launch files) the
loop thread asks for ``SCHED_FIFO`` at priority p when it starts, so a deadline wakes it ahead
of every normal process instead of after the scheduler's next slice. Where that is not
permitted (no CAP_SYS_NICE, RLIMIT_RTPRIO 0) the loop runs at normal priority and says so on
stderr; :attr:`realtime_priority` (and the
stats' ``realtime_priority``) is the priority the thread got, 0 for normal scheduling. The
kernel's real-time throttling (``sched_rt_runtime_us``) still leaves the rest of the machine a
share should a tick ever spin.

The executor thread follows at the lowest real-time priority, ``EXECUTOR_RT_PRIORITY`` (1):
:func:`~assist_common.node_main.spin_node` calls :func:`make_executor_realtime` once the node
is built, before its loops start; the middleware's threads, created with the node, keep normal
scheduling. Why, measured: the GIL has no priority inheritance. When the executor thread holds
it (a diagnostics message, a marker array) and a normal process takes its core, the loop
thread that woke at its deadline waits for a thread that is not running - up to a scheduler
slice. Feeding ``moving_hand_f2`` recorded to a bag, five runs (two with a core kept busy):
with only the loop threads on SCHED_FIFO, 4 of 5 runs had ticks more than two periods late in
``ik_node`` or ``ur_mock`` (up to 9.6 periods); with the executors at priority 1 as well, one
tick in one run (2.35 periods). Priority 1 is below every loop thread of the graph, so
another process's deadline still comes first.
"""
from __future__ import annotations

import os
import sys
import threading
import time
import weakref
from contextlib import contextmanager
from typing import Callable, Iterator

from .loop_stats import LoopStats

_pending: list['ControlLoop'] | None = None   # autostarted inside deferred_start(), not started yet

RT_PRIORITY_ENV = 'ASSIST_RT_PRIORITY'
EXECUTOR_RT_PRIORITY = 1     # SCHED_FIFO priority of the executor thread of a real-time node
_executor_priority = 0       # what make_executor_realtime() got in this process
_loops: 'weakref.WeakSet[ControlLoop]' = weakref.WeakSet()   # this process's loops, to tell them


def requested_rt_priority() -> int:
    """The SCHED_FIFO priority asked for in ``ASSIST_RT_PRIORITY`` (0: none, or not valid,
    said on stderr)."""
    raw = os.environ.get(RT_PRIORITY_ENV, '').strip()
    if not raw:
        return 0
    try:
        prio = int(raw)
    except ValueError:
        prio = -1
    if not 1 <= prio <= 99:
        print(f'{RT_PRIORITY_ENV}={raw!r} is not a priority in 1..99; normal scheduling',
              file=sys.stderr, flush=True)
        return 0
    return prio


def _make_realtime(priority: int) -> int:
    """SCHED_FIFO at ``priority`` for the calling thread; the priority got (0: not permitted)."""
    if priority <= 0 or not hasattr(os, 'sched_setscheduler'):
        return 0
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))   # 0: this thread
    except OSError as exc:
        print(f'SCHED_FIFO {priority} not permitted here ({exc.strerror}); the loop runs at '
              f'normal priority', file=sys.stderr, flush=True)
        return 0
    return priority


def make_executor_realtime() -> int:
    """With ``ASSIST_RT_PRIORITY`` set (a real-time node), put the calling thread - the
    executor's - on ``SCHED_FIFO`` at :data:`EXECUTOR_RT_PRIORITY`; the priority got (0: none
    asked for, or not permitted, said on stderr). The process's loops report it as
    ``executor_realtime_priority``."""
    global _executor_priority
    if requested_rt_priority() <= 0:
        return 0
    _executor_priority = _make_realtime(EXECUTOR_RT_PRIORITY)
    for loop in list(_loops):
        loop.stats.executor_realtime_priority = _executor_priority
    return _executor_priority


def mark_task_start(at: float) -> None:
    """Task time 0 is at steady-clock time ``at`` [s]: every loop of this process counts its
    task-phase lateness from then on (:class:`~assist_common.loop_stats.LoopStats`)."""
    for loop in list(_loops):
        loop.stats.task_start = float(at)


@contextmanager
def deferred_start() -> Iterator[None]:
    """Autostarted loops created in the block start when it ends without an exception."""
    global _pending
    outer, _pending = _pending, []
    ok = False
    try:
        yield
        ok = True
    finally:
        mine, _pending = _pending, outer
        if ok:
            for loop in mine:
                loop.start()


class ControlLoop:
    def __init__(self, rate_hz: float, tick: Callable[[float], None], name: str = 'control',
                 on_error: Callable[[BaseException], None] | None = None, autostart: bool = True):
        self.period = 1.0 / float(rate_hz)
        self.rt_requested = requested_rt_priority()
        self.tick_fn = tick
        self.stats = LoopStats(rate_hz)
        self.stats.executor_realtime_priority = _executor_priority
        _loops.add(self)
        self.error: BaseException | None = None
        self._on_error = on_error
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f'{name}_loop', daemon=True)
        if autostart:
            if _pending is not None:
                _pending.append(self)
            else:
                self.start()

    def start(self) -> None:
        if self._thread.ident is None:   # once
            if sys.getswitchinterval() > self.period / 4:
                sys.setswitchinterval(self.period / 4)
            self._thread.start()

    def _run(self) -> None:
        self.stats.realtime_priority = _make_realtime(self.rt_requested)
        t_start = time.monotonic()
        k = 1   # the first tick one period after the start, as a timer's
        last = None
        missed = None   # after a restart: the deadline the next tick had, for its lateness
        while not self._stop.is_set():
            deadline = t_start + k * self.period
            delay = deadline - time.monotonic()
            if delay > 0 and self._stop.wait(delay):
                break
            start = time.monotonic()
            dt = 0.0 if last is None else start - last
            last = start
            try:
                self.tick_fn(dt)
            except BaseException as exc:  # noqa: BLE001 - reported, then the loop ends
                self.error = exc
                if self._on_error is not None:
                    self._on_error(exc)
                return
            self.stats.tick(start, time.monotonic(), deadline if missed is None else missed)
            missed = None
            k += 1
            if time.monotonic() - (t_start + k * self.period) > self.period:
                # overrun: restart the schedule, no burst; the tick that runs now is as late as
                # the overrun (a long tick must not hide in the next one's lateness)
                missed = t_start + k * self.period
                t_start, k = time.monotonic(), 0

    def stop(self, timeout: float = 1.0) -> None:
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    @property
    def realtime_priority(self) -> int:
        """The SCHED_FIFO priority the loop thread got (0: normal scheduling, or not started)."""
        return self.stats.realtime_priority

    @property
    def running(self) -> bool:
        return self._thread.is_alive()
