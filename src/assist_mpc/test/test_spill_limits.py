"""What the fill level allows the glass (spill_limits) and the reference slowed to it
(reference_governor); the glass filled near the rim carried without a spill
(glass_sim with mpc.limits: fill_level) where the thesis's tracking spills it."""
import math

import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_sim import simulate
from assist_mpc.reference_governor import ReferenceGovernor
from assist_mpc.spill_limits import from_params, move_time, spill_limits, unavoidable_spill_time

DT = 0.01


def model(level):
    return CartPendulum.from_params(load_scenario('glass', 'slow', {'glass.pendulum_length': level}).params)


def test_acceleration_is_the_smaller_of_the_spill_share_and_the_overshoot_term():
    for level in (0.10, 0.13, 0.145, 0.149):
        m = model(level)
        lim = spill_limits(m, DT, 0.5, 5, margin=0.5, overshoot_m=0.01)
        period = 2 * math.pi / m.natural_frequency
        assert lim.accel_spill_mps2 == pytest.approx(0.5 * 9.81 * math.tan(m.theta_max))
        assert lim.accel_mps2 == pytest.approx(min(lim.accel_spill_mps2, 0.01 / (period / 2) ** 2))
        assert lim.speed_mps == pytest.approx(0.45)
        assert math.tan(lim.steady_tilt_rad) <= 0.5 * math.tan(m.theta_max) + 1e-12   # half the spill tilt
    near_rim = spill_limits(model(0.149), DT, 0.5, 5)                 # spill angle 0.028 rad
    assert near_rim.accel_mps2 == pytest.approx(near_rim.accel_spill_mps2)   # the spill term binds
    assert near_rim.accel_mps2 < spill_limits(model(0.13), DT, 0.5, 5).accel_mps2


def test_infeasible_when_the_move_cannot_fit_the_time_limit_or_the_glass_is_at_the_rim():
    m = model(0.145)
    ok = spill_limits(m, DT, 0.5, 5, travel_m=2.0, time_limit_s=25.0)
    assert ok.feasible and ok.reason == ''
    short = spill_limits(m, DT, 0.5, 5, travel_m=2.0, time_limit_s=3.0)
    assert not short.feasible and 'time limit' in short.reason and short.move_time_s > 3.0
    rim = spill_limits(model(0.1495), DT, 0.5, 5, travel_m=1.0, time_limit_s=25.0)
    assert not rim.feasible and 'any motion spills' in rim.reason


def test_move_and_unavoidable_times():
    assert move_time(2.0, 0.5, 0.25) == pytest.approx(2.0 / 0.5 + 0.5 / 0.25)
    assert move_time(0.01, 0.5, 0.25) == pytest.approx(2 * math.sqrt(0.01 / 0.25))
    m = model(0.13)
    assert unavoidable_spill_time(m, 1.0) == pytest.approx(2 * math.sqrt(1.0 / (9.81 * math.tan(m.theta_max))))


def test_governor_keeps_its_speed_and_acceleration_and_never_passes_a_resting_target():
    g = ReferenceGovernor(0.45, 0.3, DT, 0.4)
    rs, vs, raw_v = [], [], []
    for k in range(1000):
        z = min(1.5 * k * DT, 1.0)                 # a hand at 1.5 m/s, stopping at 1 m
        r, v = g.step(z)
        rs.append(r)
        vs.append(v)
        raw_v.append(g.v)
    assert max(abs(v) for v in raw_v) <= 0.45 + 1e-12
    assert np.max(np.abs(np.diff(raw_v))) <= 0.3 * DT + 1e-12
    assert max(rs) <= 1.0 + 0.3 * DT ** 2 + 1e-12 and rs[-1] == pytest.approx(1.0)
    assert g.limited > 0                            # the hand was faster than the glass may go


def test_fill_level_limits_keep_a_glass_filled_near_the_rim_from_spilling():
    """Fails with the thesis's tracking: the fast reference (2 m at up to 1.5 m/s) drives a glass
    with 0.145 m of water in 0.15 m past its 0.142 rad spill angle."""
    over = {'glass.pendulum_length': 0.145, 'time_limit_s': 25.0}
    thesis = simulate(load_scenario('glass', 'fast', {**over, 'mpc.limits': 'thesis'}).params).metrics
    ours_p = load_scenario('glass', 'fast', {**over, 'mpc.limits': 'fill_level'}).params
    ours = simulate(ours_p).metrics
    assert thesis['spilled']
    assert not ours['spilled'] and ours['success']
    assert ours['theta_max_rad'] < 0.5 * ours['theta_limit_rad']
    assert ours['overshoot_m'] <= 0.02
    assert ours['max_speed_mps'] <= ours_p.mpc.v_max
    assert not ours['infeasible'] and ours['accel_limit_mps2'] == pytest.approx(from_params(ours_p, model(0.145)).accel_mps2)


def test_an_infeasible_scene_is_said_at_the_start_and_moved_slower():
    p = load_scenario('glass', 'fast', {'glass.pendulum_length': 0.145, 'time_limit_s': 4.0,
                                        'mpc.limits': 'fill_level'}).params
    m = simulate(p).metrics
    assert m['infeasible'] and 'time limit' in m['infeasible_reason']
    assert not m['spilled']
