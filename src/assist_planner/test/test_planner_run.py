"""PlannerRun: the state of each tick, the step Δt, the logs and the metrics at the end."""
import pytest

from assist_common.task_status import TaskState
from assist_planner.planner_run import PlannerRun

T0 = 1000.0      # node-clock time of the task start [s]


def _run(time_limit_s=40.0, max_step_s=0.1, calls=None):
    def metrics(logs):
        if calls is not None:
            calls.append({k: list(v) for k, v in logs.items()})
        return {'samples': len(logs['t']), 'last_x': logs['x'][-1]}
    return PlannerRun(time_limit_s, max_step_s, metrics)


def test_waits_until_the_start_and_never_steps():
    r = _run()
    a = r.tick(T0 - 1.0, None, None)
    b = r.tick(T0 - 0.5, -0.5, None)
    assert a.state is b.state is TaskState.WAITING and 'start' in b.reason
    assert a.dt == b.dt == 0.0 and not b.running


def test_running_step_is_the_measured_time_since_the_last_tick():
    r = _run()
    r.tick(T0 - 0.01, None, None)
    a = r.tick(T0, 0.0, None)
    b = r.tick(T0 + 0.012, 0.012, None)
    assert a.running and a.dt == pytest.approx(0.01)
    assert b.running and b.dt == pytest.approx(0.012) and b.reason == ''


def test_first_tick_steps_zero_and_clock_going_back_steps_zero():
    r = _run()
    assert r.tick(T0 + 1.0, 1.0, None).dt == 0.0
    assert r.tick(T0 + 0.9, 0.9, None).dt == 0.0


def test_a_late_tick_is_capped_at_max_step():
    r = _run(max_step_s=0.05)
    r.tick(T0, 0.0, None)
    assert r.tick(T0 + 2.0, 2.0, None).dt == pytest.approx(0.05)


def test_holding_gives_the_reason_and_no_step():
    r = _run()
    r.tick(T0, 0.0, None)
    h = r.tick(T0 + 0.01, 0.01, 'head: value is not finite')
    assert h.state is TaskState.HOLDING and h.reason == 'head: value is not finite'
    assert h.dt == 0.0 and not h.running


def test_step_after_a_hold_does_not_integrate_the_hold():
    """The planner stood still during the hold: the first step after it covers one tick,
    not the time since the last running tick."""
    r = _run(max_step_s=1.0)
    r.tick(T0, 0.0, None)
    for k in range(1, 51):                                   # 0.5 s of holding at 100 Hz
        r.tick(T0 + 0.01 * k, 0.01 * k, 'stale')
    back = r.tick(T0 + 0.51, 0.51, None)
    assert back.running and back.dt == pytest.approx(0.01)


def test_time_limit_fails_once_with_the_metrics_of_the_logs():
    calls = []
    r = _run(time_limit_s=1.0, calls=calls)
    r.tick(T0, 0.0, None)
    r.record(0.0, x=(0.0, 0.0, 0.0))
    r.record(0.5, x=(1.0, 0.0, 0.0))
    f = r.tick(T0 + 1.01, 1.01, None)
    assert f.state is TaskState.FAILED and 'time limit 1 s' in f.reason and f.dt == 0.0
    assert r.metrics == {'samples': 2, 'last_x': (1.0, 0.0, 0.0)} and len(calls) == 1
    again = r.tick(T0 + 1.02, 1.02, 'stale')                  # stays failed, keeps its reason
    assert again.state is TaskState.FAILED and again.reason == f.reason and len(calls) == 1


def test_done_stays_done_whatever_the_inputs():
    r = _run()
    r.tick(T0, 0.0, None)
    r.record(0.0, x=(0.0, 0.0, 0.0))
    r.finish(TaskState.DONE, 'goal B reached')
    assert r.ended and r.metrics['samples'] == 1
    for t, hold in ((0.01, None), (0.02, 'stale'), (50.0, None)):  # even past the time limit
        k = r.tick(T0 + t, t, hold)
        assert k.state is TaskState.DONE and k.reason == 'goal B reached' and k.dt == 0.0
    r.finish(TaskState.FAILED, 'too late')                    # the first end wins
    assert r.state is TaskState.DONE


def test_finish_takes_only_terminal_states():
    with pytest.raises(ValueError):
        _run().finish(TaskState.RUNNING, 'no')


def test_no_metrics_without_logs():
    r = _run(time_limit_s=0.5)
    r.tick(T0 + 1.0, 1.0, None)
    assert r.state is TaskState.FAILED and r.metrics is None


def test_record_keeps_time_increasing_and_the_last_sample_of_each_time():
    r = _run()
    assert r.record(0.0, x=1, u=2)
    assert r.record(0.0, x=3, u=4)              # a clock that did not advance (use_sim_time)
    assert not r.record(-0.1, x=5, u=6)         # back in time: dropped
    assert r.record(0.01, x=7, u=8)
    assert r.logs == {'t': [0.0, 0.01], 'x': [3, 7], 'u': [4, 8]}


def test_the_x_that_reached_the_goal_is_in_the_metrics_when_the_clock_stood_still():
    """Under use_sim_time two ticks can read the same time: the step of the first one
    may bring X to the goal, the second one ends the run. Its X must be in the logs."""
    calls = []
    r = _run(calls=calls)
    r.tick(T0, 0.0, None)
    r.record(0.0, x=(0.0, 0.0, 0.0))                          # tick 1 steps X to 1
    k = r.tick(T0, 0.0, None)                                 # tick 2, same clock: no step
    assert k.running and k.dt == 0.0
    r.record(0.0, x=(1.0, 0.0, 0.0))
    r.finish(TaskState.DONE, 'goal B reached')
    assert calls[-1]['x'] == [(1.0, 0.0, 0.0)] and r.metrics['last_x'] == (1.0, 0.0, 0.0)


def test_max_step_must_be_positive():
    with pytest.raises(ValueError):
        PlannerRun(10.0, 0.0)


def test_a_graph_stop_holds_without_a_step_and_without_the_time_limit():
    r = _run(time_limit_s=1.0)
    r.tick(T0, 0.0, None)
    a = r.tick(T0 + 0.01, 0.01, None, stop_reason='stopped by /assist/stop')
    b = r.tick(T0 + 5.0, 5.0, None, stop_reason='stopped by /assist/stop')     # past the limit
    assert a.state is b.state is TaskState.STOPPED and a.dt == b.dt == 0.0 and 'stop' in b.reason
    assert r.tick(T0 + 5.01, 5.01, None).state is TaskState.FAILED            # the limit after it
