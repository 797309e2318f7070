"""LoopStats on synthetic ticks: summary figures, the 5 % rate check, late ticks, input ages."""
import math

import numpy as np
import pytest

from assist_common.loop_stats import LoopStats


def _run(stats: LoopStats, starts, duration=0.001, deadlines=None):
    for i, s in enumerate(starts):
        stats.tick(s, s + duration, None if deadlines is None else deadlines[i])


def test_summary_of_a_perfect_100_hz_loop():
    st = LoopStats(100.0)
    starts = [10.0 + 0.01 * k for k in range(101)]
    _run(st, starts, duration=0.002, deadlines=starts)
    s = st.summary()
    assert s['ticks'] == 101 and s['nominal_hz'] == 100.0
    assert s['rate_hz'] == pytest.approx(100.0, abs=0.01)
    assert s['period_mean_ms'] == pytest.approx(10.0, abs=1e-3)
    assert s['period_p99_ms'] == pytest.approx(10.0, abs=1e-3)
    assert s['period_max_ms'] == pytest.approx(10.0, abs=1e-3)
    assert s['duration_p99_ms'] == pytest.approx(2.0, abs=1e-3)
    assert s['late_ticks'] == 0 and s['late_ticks_2p'] == 0 and s['lateness_max_ms'] == 0.0
    assert st.rate_ok()


def test_one_long_period_shows_in_max_not_in_mean():
    st = LoopStats(100.0)
    starts = list(np.arange(200) * 0.01)
    starts = starts[:100] + [s + 0.05 for s in starts[100:]]   # one gap of 60 ms
    _run(st, starts)
    s = st.summary()
    assert s['period_max_ms'] == pytest.approx(60.0, abs=1e-3)
    assert s['period_mean_ms'] == pytest.approx(10.0 + 50.0 / 199, abs=1e-3)
    assert s['period_p99_ms'] < s['period_max_ms'] + 1e-9


@pytest.mark.parametrize('rate, ok', [(100.0, True), (95.5, True), (94.5, False), (50.0, False), (120.0, True)])
def test_rate_ok_threshold_is_five_percent_below_nominal(rate, ok):
    st = LoopStats(100.0)
    _run(st, [k / rate for k in range(50)])
    assert st.rate_hz() == pytest.approx(rate, rel=1e-9)
    assert st.rate_ok() is ok


def test_rate_ok_with_another_tolerance():
    st = LoopStats(100.0)
    _run(st, [k / 85.0 for k in range(50)])
    assert not st.rate_ok()
    assert st.rate_ok(tolerance=0.2)


def test_no_ticks_yet():
    st = LoopStats(50.0)
    assert st.rate_hz() == 0.0
    assert st.rate_ok()                  # nothing measured yet: not a failure
    s = st.summary()
    assert s['ticks'] == 0 and s['rate_hz'] == 0.0 and s['late_ticks'] == 0


def test_one_tick_has_no_period():
    st = LoopStats(50.0)
    st.tick(1.0, 1.001)
    assert st.rate_hz() == 0.0 and st.summary()['ticks'] == 1


def test_late_ticks_count_only_beyond_one_period():
    st = LoopStats(100.0)                       # period 10 ms
    deadlines = [0.01 * k for k in range(5)]
    lateness = [0.0, 0.005, 0.0099, 0.0101, 0.030]
    _run(st, [d + l for d, l in zip(deadlines, lateness)], deadlines=deadlines)
    s = st.summary()
    assert s['late_ticks'] == 2 and s['late_ticks_2p'] == 1     # only the 30 ms one beyond 2 periods
    assert s['lateness_max_ms'] == pytest.approx(30.0, abs=1e-3)


def test_lateness_counts_cover_the_whole_life_not_the_window():
    st = LoopStats(500.0, window=10)            # period 2 ms
    st.tick(0.0125, 0.013, deadline=0.002)      # 10.5 ms late, long before the window
    deadlines = [0.02 + 0.002 * k for k in range(50)]
    _run(st, deadlines, duration=0.0001, deadlines=deadlines)
    s = st.summary()
    assert s['lateness_max_ms'] == pytest.approx(10.5, abs=1e-3)
    assert s['lateness_max_at_s'] == 0.0                     # the first tick
    assert s['late_ticks'] == 1 and s['late_ticks_2p'] == 1
    st.tick(0.2125, 0.213, deadline=0.19)                    # 22.5 ms late, 0.2 s after the first
    assert st.summary()['lateness_max_at_s'] == pytest.approx(0.2, abs=1e-6)
    assert st.summary()['duration_max_ms'] == pytest.approx(0.5, abs=1e-6)   # the first tick's


def test_early_start_is_not_negative_lateness():
    st = LoopStats(100.0)
    st.tick(0.999, 1.0, deadline=1.0)
    assert st.summary()['lateness_max_ms'] == 0.0


def test_input_ages():
    st = LoopStats(100.0)
    for a in np.linspace(0.0, 0.1, 101):
        st.input_age('head', float(a))
    st.input_age('head', math.inf)       # no sample yet: not an age
    st.input_age('head', math.nan)
    s = st.summary()
    assert s['age_head_p50_ms'] == pytest.approx(50.0, abs=0.01)
    assert s['age_head_p99_ms'] == pytest.approx(99.0, abs=0.01)
    assert 'age_hand_p50_ms' not in s


def test_window_keeps_the_newest_ticks():
    st = LoopStats(100.0, window=10)
    _run(st, [k * 0.02 for k in range(50)])            # 50 Hz, long ago
    _run(st, [1.0 + k * 0.01 for k in range(1, 12)])   # then 100 Hz: fills the window
    assert st.ticks == 61
    assert st.rate_hz() == pytest.approx(100.0)
    assert st.rate_ok()


def test_summary_values_are_plain_numbers():
    st = LoopStats(100.0)
    _run(st, [k * 0.01 for k in range(10)])
    st.input_age('x', 0.01)
    for k, v in st.summary().items():
        assert type(v) in (int, float), (k, type(v))


def test_task_phase_lateness_counts_from_task_time_0():
    st = LoopStats(100.0)                      # period 10 ms
    st.tick(1.05, 1.051, deadline=1.0)         # 5 periods late, no task start known yet
    assert 'task_late_ticks_2p' not in st.summary()
    st.task_start = 2.0
    st.tick(1.55, 1.551, deadline=1.5)         # before task time 0: whole life only
    st.tick(2.03, 2.031, deadline=2.0)         # 3 periods late in the task
    st.tick(2.045, 2.046, deadline=2.04)
    s = st.summary()
    assert s['late_ticks_2p'] == 3 and s['task_late_ticks_2p'] == 1
    assert s['lateness_max_ms'] == pytest.approx(50.0, abs=1e-3)
    assert s['task_lateness_max_ms'] == pytest.approx(30.0, abs=1e-3)


def test_summary_while_another_thread_ticks_and_adds_inputs():
    """The executor reads the summary while the loop thread ticks and reports the first age
    of new inputs: no 'mutated during iteration', and the figures stay consistent."""
    import sys
    import threading
    import time
    st = LoopStats(100.0, window=50)
    for k in range(100):                      # enough inputs that a read spans many switches
        st.input_age(f'in{k}', 0.001)
    stop, errors = threading.Event(), []

    def writer():
        k, t = 0, 0.0
        while not stop.is_set():
            st.tick(t, t + 0.001)
            st.input_age(f'new{k}', 0.002)           # a new input at every tick
            k, t = k + 1, t + 0.01

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    th = threading.Thread(target=writer)
    th.start()
    try:
        while st.ticks < 2:                    # a rate to read
            time.sleep(0.001)
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            try:
                s = st.summary()
                assert s['rate_hz'] == pytest.approx(100.0)
            except RuntimeError as exc:
                errors.append(exc)
    finally:
        stop.set()
        th.join()
        sys.setswitchinterval(interval)
    assert not errors, errors[:1]
