"""ImitationLoop: what the imitation controller commands, when it holds, how it resumes
and when the task ends - from its input only."""
import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_common.task_status import TaskState
from assist_estimator.imitation_loop import ESTIMATE, POSE, TWIST, ImitationConfig, ImitationLoop

O = np.array([0.0, 0.25, 0.0])
RATE = 100.0
DT = 1.0 / RATE


def config(mode='kalman', **kw):
    base = dict(mode=mode, offset=tuple(O), period_s=DT, input_timeout_s=0.5, settle_s=0.5,
                tolerance_final_m=0.02, time_limit_s=30.0)
    return ImitationConfig(**{**base, **kw})


def hand_path(t, v=0.1, t_stop=5.0):
    """Moves along +z at v from the origin until t_stop, then rests."""
    return np.array([0.0, 0.0, v * min(t, t_stop)]), np.array([0.0, 0.0, v if t < t_stop else 0.0])


def run_kalman(loop, t_end, gap=None, corrupt=None):
    """Feed an estimate of hand_path every tick (none inside ``gap``; ``corrupt(t, p)`` may
    replace p), tick, and return the steps."""
    steps = []
    for k in range(int(round(t_end * RATE)) + 1):
        t = k * DT
        p, v = hand_path(t)
        if corrupt is not None:
            p = corrupt(t, p)
        if gap is None or not (gap[0] <= t < gap[1]):
            loop.estimate(t, p, v, now=t)
        steps.append(loop.tick(t, t))
    return steps


def test_waits_for_the_start_and_for_input():
    loop = ImitationLoop(config())
    s = loop.tick(0.0, None)
    assert s.state == TaskState.WAITING and s.position is None
    s = loop.tick(0.0, 0.0)
    assert s.state == TaskState.WAITING and s.position is None and 'no valid hand_estimate' in s.reason


def test_kalman_target_is_the_estimate_extrapolated_plus_offset():
    loop = ImitationLoop(config(lookahead_s=0.05))
    assert loop.estimate(1.0, [0.1, 0.0, 0.2], [0.0, 0.0, 0.1], now=1.0)
    s = loop.tick(1.02, 1.02)
    assert s.state == TaskState.RUNNING
    assert np.allclose(s.position, [0.1, 0.25, 0.2 + 0.1 * (0.02 + 0.05)])
    assert np.allclose(s.velocity, [0, 0, 0.1])


def test_hold_on_stale_lost_nan_or_implausible_input_never_moves():
    """(ported from the TargetHold test) every unusable input holds the last command, zero velocity."""
    cases = [
        ('stale', lambda lp, t: None, 0.6),
        ('track lost', lambda lp, t: lp.refuse(ESTIMATE, 'track lost'), 0.0),
        ('not finite', lambda lp, t: lp.estimate(t, [np.nan, 0, 0], [0, 0, 0], now=t), 0.0),
        ('velocity is not finite', lambda lp, t: lp.estimate(t, [0.1, 0, 0.2], [np.inf, 0, 0], now=t), 0.0),
        ('plausible box', lambda lp, t: lp.estimate(t, [10.1, 0, 0.2], [0, 0, 0], now=t), 0.0),
        ('jumps by', lambda lp, t: lp.estimate(t, [0.6, 0, 0.2], [0, 0, 0], now=t), 0.0),
        ('above the plausible', lambda lp, t: lp.estimate(t, [0.1, 0, 0.2], [5.0, 0, 0], now=t), 0.0),
    ]
    for words, bad, wait in cases:
        loop = ImitationLoop(config())
        loop.estimate(0.0, [0.1, 0.0, 0.2], [0.1, 0, 0], now=0.0)
        first = loop.tick(0.0, 0.0)
        assert first.state == TaskState.RUNNING and np.allclose(first.position, [0.1, 0.25, 0.2])
        t = 0.01 + wait
        bad(loop, t)
        held = loop.tick(t, t)                 # the very next tick
        assert held.state == TaskState.HOLDING, words
        assert words in held.reason, (words, held.reason)
        assert np.allclose(held.position, first.position) and np.allclose(held.velocity, 0)
    assert loop.guard.rejected >= 1


def test_a_refused_sample_holds_until_three_good_ones():
    loop = ImitationLoop(config())
    for k in range(10):
        loop.estimate(k * DT, [0, 0, 0], [0, 0, 0], now=k * DT)
        assert loop.tick(k * DT, k * DT).state == TaskState.RUNNING
    t = 10 * DT
    assert not loop.estimate(t, [0.0, 0.0, 10.0], [0, 0, 0], now=t)     # a 10 m jump: refused
    assert loop.tick(t, t).state == TaskState.HOLDING
    states = []
    for k in range(11, 16):
        t = k * DT
        assert loop.estimate(t, [0, 0, 0], [0, 0, 0], now=t)
        states.append(loop.tick(t, t).state)
    assert states == [TaskState.HOLDING] * 2 + [TaskState.RUNNING] * 3
    assert loop.task_status(loop.tick(t, t)).rejected_inputs == 1


def test_resume_after_a_hold_ramps_instead_of_jumping():
    """A 0.5 s gap in the estimate (stale after 0.5 s... here: refused at its start) while
    the hand moves at 0.1 m/s: without the ramp the target would step ~5 cm in one tick."""
    loop = ImitationLoop(config(resume_speed_mps=0.3))
    corrupt = lambda t, p: p + [0, 0, 10.0] if 2.0 <= t < 2.01 else p      # one refused sample
    steps = run_kalman(loop, 4.0, gap=(2.01, 2.5), corrupt=corrupt)
    pos = np.array([s.position for s in steps])
    held = [s.t for s in steps if s.state == TaskState.HOLDING]
    assert held and min(held) == pytest.approx(2.0) and max(held) >= 2.5
    jumps = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    assert jumps.max() <= 0.3 * DT + 1e-12                               # never more than v_max·Δt
    gap_at_resume = 0.1 * (max(held) - 2.0)
    assert gap_at_resume > 0.04                                          # what a jump would have been
    ramping = [s.t for s in steps if s.ramping]
    assert ramping and min(ramping) > max(held)
    after = [s for s in steps if s.t > max(ramping)]
    assert all(np.allclose(s.position, hand_path(s.t)[0] + O) for s in after)
    # the gap (~5 cm) closes at 0.2 m/s in ~0.25 s
    assert max(ramping) - min(ramping) == pytest.approx(gap_at_resume / 0.2, abs=0.05)


def test_ends_when_the_hand_has_stopped_not_before_and_only_once():
    loop = ImitationLoop(config())
    steps = run_kalman(loop, 8.0)                                          # path ends at 5 s
    done = [s for s in steps if s.state == TaskState.DONE]
    assert done, steps[-1].reason
    t_done = done[0].t
    assert 5.0 + 0.5 < t_done <= 5.0 + 2 * 0.5 + 0.1
    assert 'box placed' in done[0].reason
    assert all(s.state != TaskState.DONE for s in steps if s.t < t_done)
    # after done: the last target, zero velocity, state kept
    assert all(np.allclose(s.position, done[0].position) and np.allclose(s.velocity, 0) for s in done[1:])
    assert loop.task_status(done[-1]).values['done_at_s'] == pytest.approx(t_done)


def test_never_ends_without_motion_and_fails_at_the_time_limit():
    loop = ImitationLoop(config(time_limit_s=3.0))
    steps = []
    for k in range(400):
        t = k * DT
        loop.estimate(t, [0.0, 0.0, 0.0], [0, 0, 0], now=t)
        steps.append(loop.tick(t, t))
    assert not any(s.state == TaskState.DONE for s in steps)
    failed = [s for s in steps if s.state == TaskState.FAILED]
    assert failed and failed[0].t > 3.0 and 'time limit' in failed[0].reason
    assert np.allclose(failed[-1].position, O) and np.allclose(failed[-1].velocity, 0)


def test_direct_mode_is_the_previous_sample_and_holds_on_a_bad_twist():
    loop = ImitationLoop(config('direct'))
    assert loop.streams == (POSE, TWIST)
    for k in range(5):
        t = 0.1 * k
        loop.pose(t, [0, 0, 0.01 * k], now=t)
        loop.twist(t, [0, 0, 0.1], now=t)
        s = loop.tick(t, t)
        assert s.state == TaskState.RUNNING
        assert np.allclose(s.position, [0, 0.25, 0.01 * max(k - 1, 0)])   # eqs. 2.1, 2.3
    t = 0.5
    loop.pose(t, [0, 0, 0.05], now=t)
    assert not loop.twist(t, [0, 0, 10.0], now=t)                          # 10 m/s: implausible
    s = loop.tick(t, t)
    assert s.state == TaskState.HOLDING and 'hand_twist' in s.reason
    assert np.allclose(s.position, [0, 0.25, 0.03])


def test_direct_mode_holds_when_the_samples_stop():
    loop = ImitationLoop(config('direct'))
    loop.pose(0.0, [0, 0, 0], now=0.0)
    loop.twist(0.0, [0, 0, 0], now=0.0)
    assert loop.tick(0.0, 0.0).state == TaskState.RUNNING
    assert loop.tick(0.49, 0.49).state == TaskState.RUNNING
    s = loop.tick(0.51, 0.51)
    assert s.state == TaskState.HOLDING and 'stale' in s.reason


def test_config_from_scenario_parameters():
    p = load_scenario('transport', 'tremor_q0.1_r10').params
    cfg = ImitationConfig.from_params(p, hand_max_speed_mps=1.5)
    assert cfg.mode == 'kalman' and cfg.period_s == pytest.approx(1 / p.imitation.rate_hz)
    assert cfg.settle_s == p.imitation.settle_s and cfg.hand_max_speed_mps == 1.5
    with pytest.raises(ValueError):
        config(mode='other')
    with pytest.raises(ValueError):
        config(resume_speed_mps=0.0)


def run_direct(loop, t_end, gap=None, v=0.1, rate=10.0):
    """Feed measured pose + twist of hand_path at ``rate`` (none inside ``gap``), tick at RATE."""
    steps, every = [], int(round(RATE / rate))
    for k in range(int(round(t_end * RATE)) + 1):
        t = k * DT
        if k % every == 0 and (gap is None or not (gap[0] <= t < gap[1])):
            p, vel = hand_path(t, v)
            loop.pose(t, p, now=t)
            loop.twist(t, vel, now=t)
        steps.append(loop.tick(t, t))
    return steps


@pytest.mark.parametrize('gap', [(2.05, 2.9), (2.05, 3.5)])
def test_direct_mode_ramps_back_after_a_stale_stream(gap):
    """The fault suite's stale and restart cases: the measured hand stops for longer than
    the input timeout while the hand goes on. On resume the target must ramp (the first
    sample back would otherwise target the last one before the gap, end the ramp at once,
    and the next one would step ~4-9 cm in one tick)."""
    loop = ImitationLoop(config('direct', resume_speed_mps=0.3))
    steps = run_direct(loop, 5.0, gap=gap)
    pos = np.array([s.position for s in steps])
    held = [s.t for s in steps if s.state == TaskState.HOLDING]
    assert held and 'stale' in steps[int(round(held[0] * RATE))].reason
    jumps = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    resume = int(round(max(held) * RATE))
    ramp_end = max(k for k, s in enumerate(steps) if s.ramping)
    assert ramp_end > resume + 10
    assert jumps[resume:ramp_end].max() <= 0.3 * DT + 1e-9            # ramped back, no step
    assert jumps[ramp_end:].max() <= 0.1 * 0.1 + 1e-9                 # then one sample's motion a step
    last = steps[-1]
    assert last.state == TaskState.RUNNING and not last.ramping
    assert np.allclose(last.position, hand_path(4.9)[0] + O)          # plain imitation again (eq. 2.3)


def test_a_graph_stop_holds_the_target_and_the_command_ramps_back_after_it():
    loop = ImitationLoop(config(resume_speed_mps=0.3))
    steps = []
    for k in range(int(round(3.0 * RATE)) + 1):
        t = k * DT
        p, v = hand_path(t)
        loop.estimate(t, p, v, now=t)
        steps.append(loop.tick(t, t, 'stopped' if 1.0 <= t < 1.5 else None))
    stopped = [s for s in steps if s.state == TaskState.STOPPED]
    assert stopped and all(np.array_equal(s.position, stopped[0].position) for s in stopped)
    assert all(np.array_equal(s.velocity, np.zeros(3)) for s in stopped)
    pos = np.array([s.position for s in steps])
    assert np.linalg.norm(np.diff(pos, axis=0), axis=1).max() <= 0.3 * DT + 1e-12   # no jump after


def test_replan_from_the_arm_ramps_from_there():
    loop = ImitationLoop(config(resume_speed_mps=0.3))
    run_kalman(loop, 1.0)
    arm = loop.command + [0.0, 0.05, 0.0]
    loop.replan_from(arm)
    p, v = hand_path(1.0 + DT)
    loop.estimate(1.0 + DT, p, v, now=1.0 + DT)
    s = loop.tick(1.0 + DT, 1.0 + DT)
    assert s.ramping and np.linalg.norm(s.position - arm) <= 0.3 * DT + 1e-12
