"""Trials: trial i of seed s is the same scene whatever N, batch or other factors; paired options."""
import numpy as np
import pytest

from assist_bringup.eval.trials import draw_scene, factor_rng, make_trials, scene_seed
from assist_bringup.eval.distributions import load_distribution
from assist_bringup.eval.vary import with_command_line
from assist_common.params.registry import load_scenario


@pytest.fixture(scope='module')
def feeding():
    return load_distribution('feeding')


def test_same_trials_whatever_n_and_start(feeding):
    a = make_trials('feeding', feeding, 30, seed=3)
    b = make_trials('feeding', feeding, 12, seed=3, start=10)
    assert [t.overrides for t in a[10:22]] == [t.overrides for t in b]
    assert a == make_trials('feeding', feeding, 30, seed=3)


def test_seeds_differ(feeding):
    a = make_trials('feeding', feeding, 10, seed=0)
    b = make_trials('feeding', feeding, 10, seed=1)
    assert [t.values for t in a] != [t.values for t in b]
    assert len({t.seed for t in a}) == 5          # one scenario seed per scene


def test_options_are_paired_on_the_same_scene(feeding):
    trials = make_trials('feeding', feeding, 8, seed=0)
    assert [t.option for t in trials] == ['thesis', 'ours'] * 4
    assert [t.scene for t in trials] == [0, 0, 1, 1, 2, 2, 3, 3]
    for a, b in zip(trials[0::2], trials[1::2]):
        assert a.values == b.values and a.seed == b.seed
        diff = {k for k in a.overrides if a.overrides[k] != b.overrides.get(k)}
        thesis, ours = feeding.compare.options['thesis'], feeding.compare.options['ours']
        assert diff == {k for k in thesis if thesis[k] != ours[k]} and 'planner.detour' in diff


def test_adding_a_factor_leaves_the_others_draws_alone(feeding):
    more = with_command_line('feeding', feeding, {}, {'planner.gamma_max': [0.08, 0.12]})
    a, b = draw_scene(feeding, 5, 7), draw_scene(more, 5, 7)
    assert {k: b[k] for k in a} == a and 'planner.gamma_max' in b


def test_factor_streams_are_independent_and_reproducible():
    x = factor_rng(1, 2, 'a').random(4)
    assert np.array_equal(x, factor_rng(1, 2, 'a').random(4))
    assert not np.array_equal(x, factor_rng(1, 2, 'b').random(4))
    assert not np.array_equal(x, factor_rng(1, 3, 'a').random(4))
    assert scene_seed(1, 2) == scene_seed(1, 2) != scene_seed(1, 3)


def test_draws_stay_in_their_ranges_and_every_trial_validates(feeding):
    trials = make_trials('feeding', feeding, 200, seed=11)
    for f in feeding.factors():
        vals = [t.values[f.name] for t in trials if t.values[f.name] is not None]
        lo, hi = f.spec.ends
        assert min(vals) >= lo and max(vals) <= hi
    counts = {t.values['hands.count'] for t in trials}
    assert counts == {0, 1, 2}
    for t in trials:          # without a hand in the way, its speed does not apply
        assert (t.values['hands.speed_mps'] is None) == (t.values['hands.count'] == 0)
        assert (t.values['hands.ab_clearance_m'] is None) == (t.values['hands.count'] == 0)
    for t in trials[:40]:
        load_scenario('feeding', t.scenario, t.overrides)


def test_set_seed_is_kept(feeding):
    d = with_command_line('feeding', feeding, {'seed': 42}, {})
    assert {t.seed for t in make_trials('feeding', d, 6, seed=0)} == {42}


@pytest.mark.parametrize('task', ['dressing', 'transport', 'glass'])
def test_other_tasks_draw_valid_scenes(task):
    d = load_distribution(task)
    for t in make_trials(task, d, 20, seed=2):
        load_scenario(task, t.scenario, t.overrides)


def test_task_factors_write_their_keys():
    tr = make_trials('transport', load_distribution('transport'), 6, seed=0)
    for t in tr:
        assert t.overrides['hand.dropout_samples'] == round(t.values['dropout_s'] * t.overrides['hand.sample_rate_hz'])
    gl = make_trials('glass', load_distribution('glass'), 6, seed=0)
    for t in gl:
        v = 1.875 * t.overrides['reference.x_final_m'] / t.overrides['reference.duration_s']
        assert v == pytest.approx(t.values['reference_peak_speed_mps'])
        assert t.overrides['reference.kind'] == 'smooth'
