"""The simulations: contract keys, determinism, escape loop, Δt convergence."""

import pytest

from assist_common.params.registry import SCENARIOS, load_scenario
from assist_common.results import finalize
from assist_planner import dressing_sim, feeding_sim


@pytest.mark.parametrize('task,mod', [('feeding', feeding_sim), ('dressing', dressing_sim)])
def test_every_scenario_has_contract_keys(task, mod):
    for name in SCENARIOS[task]:
        p = load_scenario(task, name).params
        out = finalize(task, name, p.dt, mod.simulate(p).metrics)
        assert (out['completion_time_s'] is None) == (not out['success'])


def test_deterministic():
    p = load_scenario('feeding', 'moving_hand_f2').params
    assert feeding_sim.simulate(p).metrics == feeding_sim.simulate(p).metrics


def test_escape_loop_fires_in_aligned_case_only():
    on = feeding_sim.simulate(load_scenario('feeding', 'hand_on_AB').params).metrics
    free = feeding_sim.simulate(load_scenario('feeding', 'no_obstacles').params).metrics
    assert on['success'] and on['escape_activations'] >= 1 and not on['collision']
    assert free['success'] and free['escape_activations'] == 0


def test_aligned_case_stalls_without_escape():
    p = load_scenario('feeding', 'hand_on_AB', {'planner.escape_k': 1000, 'time_limit_s': 20.0}).params
    m = feeding_sim.simulate(p).metrics
    assert not m['success'] and m['final_distance_m'] > 0.1


def test_critical_hand_fails_safely():
    m = feeding_sim.simulate(load_scenario('feeding', 'hand_critical').params).metrics
    assert not m['success'] and not m['collision'] and m['final_distance_m'] > 0.004


@pytest.mark.parametrize('task,name', [('feeding', 'no_obstacles'), ('feeding', 'hand_near_A'),
                                       ('dressing', 'static_45')])
def test_completion_time_converges_with_dt(task, name):
    mod = feeding_sim if task == 'feeding' else dressing_sim
    times = [mod.simulate(load_scenario(task, name, {'dt': dt}).params).metrics['completion_time_s']
             for dt in (0.1, 0.01, 0.002)]
    assert all(t is not None for t in times)
    assert abs(times[1] - times[2]) < abs(times[0] - times[2]) + 0.02
    assert abs(times[1] - times[2]) < 0.1


def test_moving_arm_ring_follows_axis():
    m = dressing_sim.simulate(load_scenario('dressing', 'dynamic_a1').params).metrics
    assert m['success'] and m['max_axis_distance_m'] < 0.03
    fast = dressing_sim.simulate(load_scenario('dressing', 'dynamic_a1', {'arm.shoulder_rate': 3.0}).params).metrics
    assert fast['max_axis_distance_m'] > m['max_axis_distance_m']


def test_dressing_ours_keeps_a_fast_noisy_delayed_arm_inside_the_ring_where_the_thesis_loop_touches():
    """a = 1.2 rad/s seen at 30 Hz, 50 ms late, 3 mm noise: the thesis's loop (the newest
    sample as is, β alone) lets the ring touch the arm; the filtered, fed-forward loop keeps
    it within about half the gap and still ends at the shoulder."""
    from assist_common.params.dressing import THESIS_LOOP
    over = {'measurement.in_sim': True, 'measurement.rate_hz': 30.0, 'measurement.latency_s': 0.05,
            'measurement.noise_std_m': 0.003, 'arm.shoulder_rate': 1.2, 'dt': 0.01, 'seed': 3}
    thesis = dressing_sim.simulate(load_scenario('dressing', 'dynamic_a0', {**over, **THESIS_LOOP}).params).metrics
    ours = dressing_sim.simulate(load_scenario('dressing', 'dynamic_a0', over).params).metrics
    assert thesis['collision']
    assert ours['success'] and not ours['collision'] and ours['max_axis_distance_m'] < 0.02
    assert ours['final_distance_DT_m'] <= 0.001


def test_dressing_ours_does_not_leap_at_the_noise_of_a_young_track():
    """A slow swing (a = 0.47 rad/s: the forearm's tip at about 0.07 m/s) seen at 30 Hz, 80 ms
    late, with 3.7 mm of noise, over its first second, 20 noise seeds: acting on the estimate
    as if exact, the ring leaps at the first samples' noisy velocity (up to 1.5 m/s); acting
    only beyond one σ of it, the ring moves at less than half that, and never leaves the gap."""
    over = {'measurement.in_sim': True, 'dt': 0.01, 'arm.elbow_angle_deg': 63.5, 'arm.shoulder_rate': 0.47,
            'measurement.rate_hz': 29.5, 'measurement.latency_s': 0.08, 'measurement.noise_std_m': 0.0037,
            'time_limit_s': 1.0}

    def runs(k: float):
        out = [dressing_sim.simulate(load_scenario('dressing', 'dynamic_a0', {
            **over, 'seed': seed, 'planner.confidence_sigma': k}).params).metrics for seed in range(20)]
        return sorted(m['peak_speed_mps'] for m in out), max(m['max_axis_distance_m'] for m in out)
    exact_speeds, _ = runs(0.0)
    speeds, worst = runs(1.0)
    assert speeds[10] < 0.5 * exact_speeds[10]
    assert worst < 0.03
