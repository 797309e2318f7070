"""BlindMotion and the imitation loop's blind stretch: while the hand is not measured the box
follows the prediction for a bounded travel, then decelerates to rest within its limit and
holds until the hand is measured again, then ramps back."""
import numpy as np
import pytest

from assist_common.task_status import TaskState
from assist_estimator.blind_motion import BRAKING, FOLLOWING, RESTING, BlindMotion
from assist_estimator.imitation_loop import ImitationConfig, ImitationLoop

O = np.array([0.0, 0.25, 0.0])
DT = 0.01
V = np.array([0.0, 0.0, 0.1])      # the hand's 0.1 m/s along +z


def test_follows_within_the_budget_then_brakes_at_its_deceleration_and_rests():
    b = BlindMotion(travel_m=0.02, decel_mps2=1.0, period_s=DT)
    b.start(V)
    x = np.zeros(3)
    phases, speeds, xs = [], [], []
    for k in range(1, 100):
        x, v = b.step(x, V * k * DT, V)
        phases.append(b.phase)
        speeds.append(float(np.linalg.norm(v)))
        xs.append(x.copy())
    assert phases[0] == FOLLOWING and BRAKING in phases and phases[-1] == RESTING
    assert np.all(np.abs(np.diff(speeds)) <= 1.0 * DT + 1e-12)          # never harder than 1 m/s²
    travel = float(np.linalg.norm(xs[-1]))
    assert travel <= b.budget + 0.1 ** 2 / (2 * 1.0) + 1e-9          # travel_m + v²/(2a)
    assert travel >= b.budget                                          # the budget was used
    assert np.allclose(xs[-1], xs[-10])                                # at rest, held


def test_rejects_bad_limits():
    with pytest.raises(ValueError):
        BlindMotion(-0.01, 1.0, DT)
    with pytest.raises(ValueError):
        BlindMotion(0.02, 0.0, DT)


def loop(model):
    return ImitationLoop(ImitationConfig(mode='kalman', offset=tuple(O), period_s=DT, input_timeout_s=0.5,
                                         settle_s=0.5, tolerance_final_m=0.02, time_limit_s=30.0,
                                         blind_model=model, blind_after_s=0.15, blind_travel_m=0.02,
                                         blind_decel_mps2=1.0))


def run(model, gap=(2.0, 4.0), t_end=6.0):
    """The tracker's constant-velocity estimate every tick (it goes on predicting in the gap),
    the hand's samples delivered at 10 Hz outside the gap."""
    lp, steps = loop(model), []
    for k in range(int(round(t_end / DT)) + 1):
        t = k * DT
        if not (gap[0] <= t < gap[1]) and k % 10 == 0:
            lp.measured(t, now=t)
        lp.estimate(t, V * t, V, now=t)
        steps.append(lp.tick(t, t))
    return steps


def test_dropout_bounded_blind_travel_deceleration_and_hold_then_resume():
    steps = run('bounded')
    at = {round(s.t, 2): s for s in steps}
    start = at[2.0].position                          # the last sample's command (sample at 1.9 s + 0.1)
    inside = [s for s in steps if 2.3 <= s.t < 4.0]
    travel = max(float(np.linalg.norm(s.position - start)) for s in inside)
    assert travel <= 0.02 + 0.1 * 0.15 + 0.1 ** 2 / 2.0 + 1e-9     # budget (+ the 0.15 s before blind) + braking
    assert all(s.state == TaskState.HOLDING for s in steps if 2.5 <= s.t < 4.0)
    assert all(np.allclose(s.velocity, 0) for s in steps if 2.5 <= s.t < 4.0)
    rest = [s.position for s in steps if 2.5 <= s.t < 4.0]
    assert np.allclose(rest[0], rest[-1])                          # holds still until the hand is back
    back = [s for s in steps if 4.0 <= s.t < 5.0]
    assert back[0].state == TaskState.RUNNING and back[1].ramping  # resumes by the ramp, no jump
    cmds = np.array([s.position for s in steps])
    assert np.max(np.linalg.norm(np.diff(cmds, axis=0), axis=1)) <= 0.3 * DT + 1e-9
    assert np.allclose(steps[-1].position, V * 6.0 + O, atol=1e-9)  # caught up with the hand


def test_thesis_constant_velocity_keeps_moving_blind():
    """The compared option: the box goes on with the prediction through the whole gap."""
    steps = run('constant_velocity')
    at = {round(s.t, 2): s for s in steps}
    assert np.linalg.norm(at[3.99].position - at[2.0].position) == pytest.approx(0.1 * 1.99, abs=1e-9)
    assert all(s.state == TaskState.RUNNING for s in steps if 2.0 <= s.t < 4.0)
