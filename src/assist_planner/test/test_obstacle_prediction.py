"""Obstacles predicted to the tick time: the raw view's prediction with a measured twist, and
the sims planning on delayed measurements."""
import math

import numpy as np
import pytest

from assist_common.params.dressing import THESIS_LOOP as DRESSING_THESIS_LOOP
from assist_common.params.registry import load_scenario
from assist_estimator.person_state import RawTrack
from assist_planner import dressing_sim, feeding_sim, latency_study


def test_prediction_removes_the_lag_of_a_hand_measured_late():
    """The f = 2 rad/s hand of eq. 1.23 seen 50 ms + up to one 30 Hz period late: used as
    measured it is up to ~1.7 cm off, predicted with its twist within ½ A f² τ² (1.4 mm)."""
    f, amp = 2.0, 0.1
    z = lambda t: 0.4 + amp * math.sin(f * t)
    vz = lambda t: amp * f * math.cos(f * t)
    worst_raw = worst_pred = 0.0
    for t in np.arange(1.0, 5.0, 0.01):
        k = math.floor((t - 0.05) * 30.0)           # newest sample published by t
        ts = k / 30.0
        tr = RawTrack(1, 0.5)
        tr.update(ts, [[0.0, 0.45, z(ts)]], [[0.0, 0.0, vz(ts)]])
        worst_raw = max(worst_raw, abs(tr.p[0, 2] - z(t)))
        worst_pred = max(worst_pred, abs(tr.at(t)[0][0, 2] - z(t)))
    tau = 0.05 + 1 / 30
    assert worst_raw > 0.015 and worst_pred <= 0.5 * amp * f * f * tau * tau + 1e-9


# -- the sims on delayed measurements ------------------------------------------------------------
def _feeding(name, **over):
    return feeding_sim.simulate(load_scenario('feeding', name, over).params)


def _dressing(name, **over):
    return dressing_sim.simulate(load_scenario('dressing', name, over).params)


def test_without_in_sim_the_sim_plans_on_the_truth_whatever_the_latency():
    base = _feeding('moving_hand_f2').metrics
    assert _feeding('moving_hand_f2', **{'human.measurement.latency_s': 0.05,
                                        'human.measurement.dropout_prob': 0.5}).metrics == base
    base = _dressing('dynamic_a1').metrics
    assert _dressing('dynamic_a1', **{'measurement.latency_s': 0.05}).metrics == base


def test_in_sim_at_sample_times_without_latency_is_the_truth():
    """Δt = 0.1 s and 10 Hz: every step sees a sample taken at that very time."""
    over = {'human.measurement.in_sim': True, 'human.measurement.rate_hz': 10.0}
    seen, truth = _feeding('moving_hand_f3', **over), _feeding('moving_hand_f3')
    np.testing.assert_allclose(seen.trace['ee'], truth.trace['ee'], rtol=0, atol=1e-12)   # t_k = k/10 vs k 0.1
    np.testing.assert_allclose(seen.trace['right_hand_seen'], truth.trace['right_hand'], rtol=0, atol=1e-12)
    assert not seen.trace['holding'].any()


def test_the_planner_holds_until_the_first_sample_arrives_and_forever_without_any():
    r = _feeding('moving_hand_f2', **{'human.measurement.in_sim': True, 'human.measurement.latency_s': 0.15})
    held = r.trace['holding']
    assert held[:2].all() and not held[2:].any()                      # first sample seen at 0.15 s
    np.testing.assert_array_equal(r.trace['ee'][0], r.trace['ee'][2])
    lost = _feeding('moving_hand_f2', **{'human.measurement.in_sim': True, 'human.measurement.dropout_prob': 1.0,
                                       'time_limit_s': 5.0})
    assert lost.trace['holding'].all() and not lost.metrics['success']
    assert np.all(lost.trace['ee'] == lost.trace['ee'][0])           # never moved on no data


def test_feeding_prediction_keeps_the_clearance_the_latency_takes():
    over = {'human.measurement.in_sim': True, 'human.measurement.latency_s': 0.05}
    truth = _feeding('moving_hand_f2').metrics['min_clearance_hand_m']
    late = _feeding('moving_hand_f2', **over, **{'planner.predict_obstacles': False}).metrics
    pred = _feeding('moving_hand_f2', **over).metrics
    assert late['min_clearance_hand_m'] < truth - 0.005                # 50 ms late: ~1 cm closer
    assert abs(pred['min_clearance_hand_m'] - truth) < 0.002
    assert pred['success'] and not pred['collision']
    assert pred['completion_time_s'] == pytest.approx(_feeding('moving_hand_f2').metrics['completion_time_s'],
                                                      abs=0.2)


def test_dressing_prediction_saves_the_fast_arm_from_20_ms_of_latency():
    over = {'measurement.in_sim': True, 'measurement.latency_s': 0.02}
    late = _dressing('dynamic_a1.39', **over, **DRESSING_THESIS_LOOP).metrics
    pred = _dressing('dynamic_a1.39', **over).metrics
    assert late['collision'] and not late['success']                   # the ring leaves the 30 mm gap
    assert pred['success'] and pred['max_axis_distance_m'] < 0.03
    seen = _dressing('dynamic_a1.39', **over).trace
    assert np.isnan(seen['arm_seen'][0]).all() and seen['holding'][0]   # nothing seen at t = 0


def test_the_study_cases_cover_the_grid():
    cs = latency_study.cases()
    assert len(cs) == (len(latency_study.FEEDING) + len(latency_study.DRESSING)) * 3 * 3 * 2
    assert set(latency_study.DRESSING) == {'dynamic_a0', 'dynamic_a0.5', 'dynamic_a1', 'dynamic_a1.39',
                                           'dynamic_a1.5'}
    o = latency_study.run(latency_study.Case('dressing', 'dynamic_a0', 30.0, 0.0, True), 0.1)
    # the same arm seen at every step: the truth's margin, up to the filter's velocity estimate
    # (the truth run feeds the true velocity forward)
    assert o.success and o.clearance_m == pytest.approx(0.03 - _dressing('dynamic_a0').metrics['max_axis_distance_m'],
                                                        abs=1e-3)
