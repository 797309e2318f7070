"""ControlLoop: it ticks, stop() ends the thread, an exception ends the loop and is kept.

The schedule (absolute deadlines, no drift after a late tick, no burst after an overrun)
is checked on a virtual clock, run synchronously; the thread tests only assert what
happens, never how fast.
"""
import threading
import time

import pytest

from assist_common import control_loop
from assist_common.control_loop import ControlLoop

WAIT = 30.0   # generous bound for "eventually" on a loaded machine; never a speed limit


def _until(cond, timeout=WAIT):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.01)
    return cond()


# --- the real thread ------------------------------------------------------------------
def test_ticks_then_stop_ends_the_thread():
    dts = []
    loop = ControlLoop(200.0, dts.append, name='t')
    try:
        assert _until(lambda: len(dts) >= 5)
        assert loop.running
    finally:
        loop.stop(timeout=WAIT)
    assert not loop.running
    n = len(dts)
    time.sleep(0.05)
    assert len(dts) == n                    # no tick after stop()
    assert dts[0] == 0.0 and all(dt > 0 for dt in dts[1:])
    assert loop.stats.ticks == n
    assert loop.error is None
    assert loop._thread.name == 't_loop' and loop._thread.daemon


class _Owner:
    """The pattern the nodes use: ``self.loop = ControlLoop(..., self.tick)``, a tick that reads
    ``self.loop`` and what the constructor sets after creating the loop."""

    def __init__(self):
        self.ticks = 0
        self.loop = ControlLoop(500.0, self.tick, name='owner')
        time.sleep(0.01)                 # more construction after the loop was created
        self.publisher = object()

    def tick(self, dt):
        self.loop.stats.input_age('x', 0.001)
        assert self.publisher is not None
        self.ticks += 1


def test_loops_built_in_deferred_start_tick_after_the_constructor():
    # many loops at once, so that without the deferral a tick would run mid-constructor
    with control_loop.deferred_start():
        owners = [_Owner() for _ in range(10)]
        assert not any(o.loop.running for o in owners)
    try:
        assert _until(lambda: all(o.ticks >= 3 for o in owners) or any(o.loop.error for o in owners))
        assert [o.loop.error for o in owners] == [None] * 10
    finally:
        for o in owners:
            o.loop.stop(timeout=WAIT)


def test_deferred_loops_do_not_start_when_the_constructor_fails():
    made = []
    with pytest.raises(ValueError):
        with control_loop.deferred_start():
            made.append(ControlLoop(100.0, lambda dt: None))
            raise ValueError('parameter refused')
    time.sleep(0.05)
    assert not made[0].running
    assert control_loop._pending is None


def test_outside_deferred_start_an_autostarted_loop_starts_at_once():
    loop = ControlLoop(100.0, lambda dt: None)
    try:
        assert loop.running
    finally:
        loop.stop(timeout=WAIT)


def test_start_twice_is_harmless():
    loop = ControlLoop(100.0, lambda dt: None, autostart=False)
    loop.start()
    loop.start()
    loop.stop(timeout=WAIT)


def test_autostart_false_waits_for_start():
    ticks = []
    loop = ControlLoop(200.0, ticks.append, autostart=False)
    time.sleep(0.05)
    assert ticks == [] and not loop.running
    loop.start()
    try:
        assert _until(lambda: len(ticks) >= 2)
    finally:
        loop.stop(timeout=WAIT)


def test_stop_before_start_and_twice_is_harmless():
    loop = ControlLoop(100.0, lambda dt: None, autostart=False)
    loop.stop()
    loop = ControlLoop(100.0, lambda dt: None)
    loop.stop(timeout=WAIT)
    loop.stop(timeout=WAIT)
    assert not loop.running


def test_stop_from_inside_the_tick_ends_the_loop():
    ticks = []

    def tick(dt):
        ticks.append(dt)
        if len(ticks) == 3:
            loop.stop()          # must not try to join its own thread
    loop = ControlLoop(200.0, tick, autostart=False)
    loop.start()
    assert _until(lambda: not loop.running)
    assert len(ticks) == 3 and loop.error is None


def test_an_exception_ends_the_loop_and_is_kept():
    calls, seen = [], []
    boom = RuntimeError('solver diverged')

    def tick(dt):
        calls.append(dt)
        if len(calls) == 4:
            raise boom
    loop = ControlLoop(200.0, tick, on_error=seen.append)
    assert _until(lambda: not loop.running)
    time.sleep(0.05)
    assert len(calls) == 4                 # nothing after the exception
    assert loop.error is boom
    assert seen == [boom]
    assert loop.stats.ticks == 3           # the failed tick is not a completed one
    loop.stop()                            # after the loop ended: harmless


def test_an_exception_without_on_error_is_still_kept():
    def tick(dt):
        raise ValueError('bad')
    loop = ControlLoop(100.0, tick)
    assert _until(lambda: not loop.running)
    assert isinstance(loop.error, ValueError)


# --- the schedule, on a virtual clock ---------------------------------------------------
class _VirtualTime:
    """Stands in for the ``time`` module and the loop's stop event: waiting advances it."""

    def __init__(self):
        self.t = 0.0
        self._set = False

    def monotonic(self):
        return self.t

    # threading.Event interface used by ControlLoop
    def wait(self, delay):
        if not self._set:
            self.t += delay
        return self._set

    def is_set(self):
        return self._set

    def set(self):
        self._set = True


def _virtual_run(monkeypatch, rate_hz, durations):
    """Run the loop synchronously; tick k takes durations[k] virtual seconds. Returns starts, dts."""
    vt = _VirtualTime()
    monkeypatch.setattr(control_loop, 'time', vt)
    starts, dts = [], []

    def tick(dt):
        starts.append(vt.t)
        dts.append(dt)
        vt.t += durations[len(starts) - 1]
        if len(starts) == len(durations):
            vt.set()
    loop = ControlLoop(rate_hz, tick, autostart=False)
    loop._stop = vt
    loop._run()
    return loop, starts, dts


def test_deadlines_are_absolute(monkeypatch):
    # the first tick one period after the start, as a timer's; then every period
    _, starts, dts = _virtual_run(monkeypatch, 100.0, [0.003, 0.001, 0.007, 0.002, 0.0, 0.009, 0.001])
    assert starts == pytest.approx([0.01 * (k + 1) for k in range(7)], abs=1e-12)
    assert dts[0] == 0.0 and dts[1:] == pytest.approx([0.01] * 6, abs=1e-12)


def test_a_late_tick_does_not_shift_the_ones_after(monkeypatch):
    # tick 3 overruns by half a period: tick 4 starts at once, tick 5 is back on its deadline
    d = [0.001] * 8
    d[3] = 0.015
    loop, starts, _ = _virtual_run(monkeypatch, 100.0, d)
    assert starts[:4] == pytest.approx([0.01, 0.02, 0.03, 0.04], abs=1e-12)
    assert starts[4] == pytest.approx(0.055, abs=1e-12)
    assert starts[5:] == pytest.approx([0.06, 0.07, 0.08], abs=1e-12)
    assert loop.stats.summary()['lateness_max_ms'] == pytest.approx(5.0, abs=1e-9)   # tick 4's
    assert loop.stats.late_ticks == 0


def test_an_overrun_restarts_the_schedule_without_a_burst(monkeypatch):
    # tick 2 takes 3.5 periods: the missed deadlines are not made up in a burst
    d = [0.001] * 7
    d[2] = 0.035
    loop, starts, _ = _virtual_run(monkeypatch, 100.0, d)
    assert starts[:3] == pytest.approx([0.01, 0.02, 0.03], abs=1e-12)
    assert starts[3] == pytest.approx(0.065, abs=1e-12)
    gaps = [b - a for a, b in zip(starts[3:], starts[4:])]
    assert gaps == pytest.approx([0.01] * 3, abs=1e-12)
    # the long tick does not hide: the next one counts as late as the overrun (due at 0.04)
    s = loop.stats.summary()
    assert s['lateness_max_ms'] == pytest.approx(25.0, abs=1e-6) and s['late_ticks_2p'] == 1
    assert s['duration_max_ms'] == pytest.approx(35.0, abs=1e-6)
    assert s['duration_max_at_s'] == pytest.approx(0.02, abs=1e-9)   # the third tick
    assert s['late_ticks'] == 1                                       # and then back on time


def test_stats_follow_the_ticks(monkeypatch):
    loop, starts, _ = _virtual_run(monkeypatch, 50.0, [0.004] * 11)
    s = loop.stats.summary()
    assert s['ticks'] == 11 and s['rate_hz'] == pytest.approx(50.0)
    assert s['duration_p99_ms'] == pytest.approx(4.0, abs=1e-6)
    assert loop.stats.rate_ok()


def test_stop_event_is_a_threading_event_by_default():
    loop = ControlLoop(10.0, lambda dt: None, autostart=False)
    assert isinstance(loop._stop, threading.Event)


# --- real-time scheduling ---------------------------------------------------------------
def _policy_of(loop):
    import os
    return os.sched_getscheduler(loop._thread.native_id)


def test_a_realtime_loop_thread_gets_sched_fifo_or_says_it_did_not(monkeypatch, capfd):
    """ASSIST_RT_PRIORITY: the loop thread (only it) asks for SCHED_FIFO; where that is not
    permitted it runs normally and reports priority 0. Either way the report is the truth."""
    import os
    monkeypatch.setenv(control_loop.RT_PRIORITY_ENV, '10')
    ticks = []
    loop = ControlLoop(200.0, ticks.append, name='rt')
    try:
        assert _until(lambda: len(ticks) >= 3)
        policy = _policy_of(loop)
        if loop.realtime_priority:
            assert policy == os.SCHED_FIFO and loop.realtime_priority == 10
            assert os.sched_getparam(loop._thread.native_id).sched_priority == 10
        else:
            assert policy == os.SCHED_OTHER and 'not permitted' in capfd.readouterr().err
        assert loop.stats.summary()['realtime_priority'] == loop.realtime_priority
        assert os.sched_getscheduler(0) == os.SCHED_OTHER        # the caller's thread is untouched
    finally:
        loop.stop(timeout=WAIT)


@pytest.mark.parametrize('raw', ['high', '0', '100', '-5', None])
def test_no_valid_priority_is_normal_scheduling(monkeypatch, capfd, raw):
    """No ASSIST_RT_PRIORITY: normal scheduling, silently; one outside 1..99: the same, said."""
    import os
    if raw is None:
        monkeypatch.delenv(control_loop.RT_PRIORITY_ENV, raising=False)
    else:
        monkeypatch.setenv(control_loop.RT_PRIORITY_ENV, raw)
    ticks = []
    loop = ControlLoop(200.0, ticks.append, name='rt_none')
    try:
        assert _until(lambda: len(ticks) >= 2)
        assert loop.realtime_priority == 0 and _policy_of(loop) == os.SCHED_OTHER
    finally:
        loop.stop(timeout=WAIT)
    said = 'not a priority in 1..99' in capfd.readouterr().err
    assert said == (raw is not None)


@pytest.mark.parametrize('raw', ['30', None])
def test_the_executor_thread_of_a_realtime_node_gets_priority_1(monkeypatch, capfd, raw):
    """make_executor_realtime: with ASSIST_RT_PRIORITY the calling thread goes to SCHED_FIFO 1
    (or stays normal where refused, said); without it nothing changes. A loop started after
    reports what the executor got."""
    import os
    monkeypatch.setattr(control_loop, '_executor_priority', 0)
    if raw is None:
        monkeypatch.delenv(control_loop.RT_PRIORITY_ENV, raising=False)
    else:
        monkeypatch.setenv(control_loop.RT_PRIORITY_ENV, raw)
    seen = {}

    def executor_thread():      # not pytest's own thread: it must stay normal
        seen['got'] = control_loop.make_executor_realtime()
        seen['policy'] = os.sched_getscheduler(0)
        seen['prio'] = os.sched_getparam(0).sched_priority

    t = threading.Thread(target=executor_thread)
    t.start()
    t.join(WAIT)
    err = capfd.readouterr().err
    if raw is None:
        assert seen == {'got': 0, 'policy': os.SCHED_OTHER, 'prio': 0} and err == ''
    elif seen['got']:
        assert seen['got'] == control_loop.EXECUTOR_RT_PRIORITY == 1
        assert seen['policy'] == os.SCHED_FIFO and seen['prio'] == 1
    else:
        assert seen['policy'] == os.SCHED_OTHER and 'not permitted' in err
    loop = ControlLoop(100.0, lambda dt: None, name='after', autostart=False)
    loop.start()
    loop.stop(timeout=WAIT)
    assert loop.stats.summary()['executor_realtime_priority'] == seen['got']
    assert os.sched_getscheduler(0) == os.SCHED_OTHER
