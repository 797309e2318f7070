"""Scene distributions: strict models, checked against the task schemas, command-line changes."""
from pathlib import Path

import pytest
import yaml

from assist_bringup.eval.distributions import distribution_from_tree, load_distribution, scene_overrides
from assist_bringup.eval.specs import Choice, Integers, Uniform
from assist_bringup.eval.vary import parse_vary, with_command_line
from assist_common.params.registry import SCENARIOS, ParamError, load_scenario, scenario_tree

TASKS = list(SCENARIOS)


def _tree(task):
    from assist_bringup.eval.distributions import distribution_path
    return yaml.safe_load(distribution_path(task).read_text())


@pytest.mark.parametrize('task', TASKS)
def test_every_task_has_a_distribution_with_a_comparison_and_curves(task):
    d = load_distribution(task)
    assert d.scenario in SCENARIOS[task]
    assert d.compare is not None and len(d.compare.labels) >= 2
    assert d.curves and set(d.curves) <= set(d.factor_names() + d.descriptor_names())


@pytest.mark.parametrize('task', TASKS)
def test_corner_scenes_validate(task):
    d = load_distribution(task)
    base = scenario_tree(task, d.scenario)
    for corner in (0, 1):
        values = {f.name: f.spec.ends[corner] for f in d.factors()}
        for opt in d.options():
            ov = scene_overrides(d, base, values, lambda n: _Half(), opt)
            load_scenario(task, d.scenario, ov)      # raises if the schema refuses


class _Half:
    def random(self, n=None):
        import numpy as np
        return np.full(n, 0.5) if n else 0.5


def test_sensing_model_keys_are_varied_where_the_task_has_them():
    f = load_distribution('feeding')
    for k in ('rate_hz', 'latency_s', 'noise_std_m', 'dropout_prob'):
        assert f'human.measurement.{k}' in f.vary
    assert f.set.get('human.measurement.in_sim') is True
    assert f.compare.keys == {'planner.predict_obstacles', 'planner.detour', 'planner.approach_limit',
                              'planner.hand_filter', 'planner.tool_body', 'planner.entry_memory_s',
                              'planner.hold_follow', 'planner.entry_speed_mps', 'planner.detour_hysteresis',
                              'planner.block_release_m'}
    d = load_distribution('dressing')
    for k in ('rate_hz', 'latency_s', 'noise_std_m', 'dropout_prob'):
        assert f'measurement.{k}' in d.vary
    assert 'arm.shoulder_rate' in d.vary and 'arm.elbow_angle_deg' in d.vary


def test_unknown_vary_key_is_named():
    tree = _tree('feeding')
    tree['vary']['human.measurement.rate_khz'] = {'uniform': [1.0, 2.0]}
    with pytest.raises(ParamError) as e:
        distribution_from_tree('feeding', tree, 'feeding.yaml')
    assert e.value.key == 'human.measurement.rate_khz'
    assert 'rate_khz' in str(e.value) and 'rate_hz' in str(e.value)     # names it, lists the valid ones


def test_unknown_key_in_a_compared_option_is_named():
    tree = _tree('glass')
    tree['compare']['options']['ours'] = {'mpc.reference_modus': 'predicted'}
    with pytest.raises(ParamError, match='mpc.reference_modus'):
        distribution_from_tree('glass', tree, 'glass.yaml')


def test_group_key_is_refused():
    tree = _tree('dressing')
    tree['vary']['arm'] = {'uniform': [0.0, 1.0]}
    with pytest.raises(ParamError, match='group'):
        distribution_from_tree('dressing', tree, 'dressing.yaml')


def test_bound_out_of_the_schema_range_is_named():
    tree = _tree('feeding')
    tree['vary']['human.measurement.dropout_prob'] = {'uniform': [0.0, 1.5]}    # schema: le 1
    with pytest.raises(ParamError) as e:
        distribution_from_tree('feeding', tree, 'feeding.yaml')
    assert e.value.key == 'human.measurement.dropout_prob' and 'high' in str(e.value)


def test_float_range_on_an_integer_key_is_refused():
    tree = _tree('transport')
    tree['vary']['hand.dropout_samples'] = {'uniform': [0.0, 5.0]}
    tree.pop('dropout_s')          # (it writes the same key)
    with pytest.raises(ParamError, match='hand.dropout_samples'):
        distribution_from_tree('transport', tree, 'transport.yaml')


def test_strict_models():
    tree = _tree('feeding')
    tree['vary']['human.measurement.rate_hz'] = {'uniform': ['10', 60.0]}
    with pytest.raises(ParamError):
        distribution_from_tree('feeding', tree, 'x')
    tree = _tree('feeding')
    tree['vary']['human.measurement.rate_hz'] = {'uniform': [60.0, 10.0]}
    with pytest.raises(ParamError, match='above'):
        distribution_from_tree('feeding', tree, 'x')
    tree = _tree('feeding')
    tree['vary']['human.measurement.rate_hz'] = {'unifrom': [10.0, 60.0]}
    with pytest.raises(ParamError, match='expected one of') as e:
        distribution_from_tree('feeding', tree, 'x')
    assert e.value.key == 'vary.human.measurement.rate_hz'
    tree = _tree('feeding')
    tree['bins'] = 0
    with pytest.raises(ParamError, match='bins'):
        distribution_from_tree('feeding', tree, 'x')
    tree = _tree('feeding')
    tree['hands']['colour'] = 'red'
    with pytest.raises(ParamError, match='unknown key'):
        distribution_from_tree('feeding', tree, 'x')
    tree = _tree('feeding')
    tree['hands']['count'] = {'integers': [0, 3]}       # two hands only
    with pytest.raises(ParamError, match='count'):
        distribution_from_tree('feeding', tree, 'x')


def test_a_key_both_fixed_and_varied_is_refused():
    tree = _tree('dressing')
    tree['set']['arm.shoulder_rate'] = 1.0
    with pytest.raises(ParamError, match='both'):
        distribution_from_tree('dressing', tree, 'x')
    tree = _tree('feeding')
    tree['set']['human.right_hand.center'] = [0.0, 0.4, 0.4]     # written by the hands factor
    with pytest.raises(ParamError, match='both'):
        distribution_from_tree('feeding', tree, 'x')


def test_unknown_base_scenario_and_curve():
    tree = _tree('glass')
    tree['scenario'] = 'medium'
    with pytest.raises(ParamError, match='medium'):
        distribution_from_tree('glass', tree, 'x')
    tree = _tree('glass')
    tree['curves'] = ['reference.duration_s']
    with pytest.raises(ParamError, match='not a factor'):
        distribution_from_tree('glass', tree, 'x')


def test_a_scene_refused_by_a_design_rule_is_caught_at_load():
    # transport: the dropout must end before the path does (13 s)
    tree = _tree('transport')
    tree['vary']['hand.dropout_start_s'] = {'uniform': [1.0, 12.5]}
    with pytest.raises(ParamError, match='dropout'):
        distribution_from_tree('transport', tree, 'x')


def test_file_errors(tmp_path):
    p = tmp_path / 'd.yaml'
    p.write_text('scenario: [unclosed')
    with pytest.raises(ParamError, match='YAML'):
        load_distribution('feeding', p)
    with pytest.raises(ParamError, match='not found'):
        load_distribution('feeding', tmp_path / 'none.yaml')


def test_parse_vary():
    assert parse_vary(['a.b=0:1.5', 'c=false:true', 'd=hold:predicted']) == {
        'a.b': [0, 1.5], 'c': [False, True], 'd': ['hold', 'predicted']}
    for bad in ('a.b', 'a.b=1', 'a.b=1:', '=0:1'):
        with pytest.raises(ParamError):
            parse_vary([bad])


def test_command_line_vary_and_set():
    d = load_distribution('dressing')
    d2 = with_command_line('dressing', d, {'arm.shoulder_rate': 0.5},
                           {'arm.shoulder_amplitude_deg': [5, 25], 'ring.radius': [0.07, 0.09]})
    assert 'arm.shoulder_rate' not in d2.vary and d2.set['arm.shoulder_rate'] == 0.5
    assert isinstance(d2.vary['arm.shoulder_amplitude_deg'], Uniform)
    assert d2.vary['arm.shoulder_amplitude_deg'].ends == (5.0, 25.0)
    assert 'arm.shoulder_rate' in d.vary       # the original is unchanged


def test_command_line_integer_and_choice_and_factor():
    t = with_command_line('transport', load_distribution('transport'), {},
                          {'kf.max_consecutive_rejections': [1, 9], 'dropout_s': [0.5, 1.0]})
    assert isinstance(t.vary['kf.max_consecutive_rejections'], Integers)
    assert t.dropout_s.ends == (0.5, 1.0)
    f = with_command_line('feeding', load_distribution('feeding'), {}, {'planner.use_tracker': [False, True],
                                                                        'hands.count': [1, 1]})
    assert isinstance(f.vary['planner.use_tracker'], Choice)
    assert f.hands.count.ends == (1, 1)


def test_command_line_unknown_keys_are_named():
    d = load_distribution('feeding')
    with pytest.raises(ParamError) as e:
        with_command_line('feeding', d, {}, {'human.nose.center': [0, 1]})
    assert e.value.key == 'human.nose.center'
    with pytest.raises(ParamError) as e:
        with_command_line('feeding', d, {'planner.gamma_mid': 0.05}, {})
    assert e.value.key == 'planner.gamma_mid'
    with pytest.raises(ParamError, match='integer'):
        with_command_line('feeding', d, {}, {'planner.escape_k': [1.5, 4]})
    with pytest.raises(ParamError, match='refused'):
        with_command_line('feeding', d, {}, {'human.measurement.rate_hz': [0.0, 30.0]})   # rate must be > 0


def test_command_line_set_on_the_compared_key_ends_the_comparison():
    d = with_command_line('feeding', load_distribution('feeding'), {'planner.predict_obstacles': False}, {})
    assert d.compare is None and d.options() == [None]
    with pytest.raises(ParamError, match='compared'):
        with_command_line('feeding', load_distribution('feeding'), {}, {'planner.predict_obstacles': [False, True]})


def test_command_line_set_wins_over_a_task_factor():
    d = with_command_line('feeding', load_distribution('feeding'), {'human.right_hand.center': [0.0, 0.45, 0.45]}, {})
    base = scenario_tree('feeding', d.scenario)
    values = {f.name: f.spec.ends[1] for f in d.factors()}
    ov = scene_overrides(d, base, values, lambda n: _Half(), d.options()[0])
    assert ov['human.right_hand.center'] == [0.0, 0.45, 0.45]


def test_hands_factor_places_hands_in_the_box_around_ab():
    import numpy as np
    d = load_distribution('feeding')
    base = scenario_tree('feeding', d.scenario)
    a, b = np.array(base['path']['start']), np.array(base['path']['goal'])
    m = np.array(d.hands.box_margin_m)
    values = {'hands.count': 1, 'hands.speed_mps': 0.2, 'hands.frequency': 2.0,
              **{k: s.ends[0] for k, s in d.vary.items()}}

    class Corner:
        def random(self, n):
            return np.ones(n) * 0.999999
    ov = scene_overrides(d, base, values, lambda n: Corner(), None)
    c = np.array(ov['human.right_hand.center'])
    assert np.allclose(c, np.maximum(a, b) + m, atol=1e-5)
    assert 'human.left_hand.center' not in ov                  # one hand: the left one rests
    assert ov['human.right_hand.motion.kind'] == 'sine_z'
    assert ov['human.right_hand.motion.amplitude_m'] == pytest.approx(0.1)    # v / f
    values['hands.speed_mps'] = 0.0
    ov = scene_overrides(d, base, values, lambda n: Corner(), None)
    assert ov['human.right_hand.motion.kind'] == 'static'
