"""Scenario parameters: every contract scenario loads; bad files and --set values
are refused with the file and key named."""
import shutil

import pytest

from assist_common.params import registry
from assist_common.params.registry import (SCENARIOS, ParamError, flatten, load_scenario,
                                            parse_set, task_defaults)

CONTRACT_KEYS = {
    'feeding': ['human.right_hand.center', 'human.left_hand.center', 'dt'],
    'dressing': ['arm.elbow_angle_deg', 'arm.shoulder_rate', 'dt'],
    'transport': ['hand.noise_std_m', 'kf.q', 'kf.r', 'dt'],
    'glass': ['reference.x_final_m', 'dt'],
}


def test_all_28_scenarios_load():
    n = 0
    for task, names in SCENARIOS.items():
        for name in names:
            scen = load_scenario(task, name)
            assert scen.task == task and scen.name == name
            n += 1
    assert n == 28


@pytest.mark.parametrize('task', list(SCENARIOS))
def test_contract_keys_exist(task):
    keys = flatten(load_scenario(task, SCENARIOS[task][0]).params)
    for k in CONTRACT_KEYS[task]:
        assert k in keys


def test_set_overrides_and_yaml_values():
    scen = load_scenario('feeding', 'no_obstacles', parse_set(['human.right_hand.center=[0,0.45,0.4]']))
    assert scen.params.human.right_hand.center == [0.0, 0.45, 0.4]


@pytest.mark.parametrize('item,key', [
    ('human.right_hand.centre=[0,0,0]', 'human.right_hand.centre'),
    ('human.right_hand.center=[0,1]', 'human.right_hand.center'),
    ('human.right_hand.center="a"', 'human.right_hand.center'),
    ('human.head.radius=-0.1', 'human.head.radius'),
    ('dt=.nan', 'dt'),
    ('planner.gamma_min=0.2', 'planner'),
    ('planner.w_eps=100', 'planner.w_eps'),
])
def test_bad_set_names_key(item, key):
    with pytest.raises(ParamError) as exc:
        load_scenario('feeding', 'no_obstacles', parse_set([item]))
    assert key in str(exc.value)


def test_a_param_error_survives_pickling():
    """A worker process's error reaches the parent whole (multiprocessing and dask pickle it)."""
    import pickle
    with pytest.raises(ParamError) as exc:
        load_scenario('feeding', 'no_obstacles', parse_set(['planner.no_such_key=1']))
    back = pickle.loads(pickle.dumps(exc.value))
    assert type(back) is ParamError and str(back) == str(exc.value) and back.key == exc.value.key


def test_transport_dropout_longer_than_path():
    with pytest.raises(ParamError, match='hand.dropout_samples'):
        load_scenario('transport', 'kf_ideal_dropout', parse_set(['hand.dropout_samples=1000']))


def test_transport_negative_sigma():
    with pytest.raises(ParamError, match='hand.noise_std_m'):
        load_scenario('transport', 'direct_tremor', parse_set(['hand.noise_std_m=-0.01']))


def test_unknown_scenario_lists_valid_names():
    with pytest.raises(ParamError) as exc:
        load_scenario('glass', 'nope')
    assert 'step' in str(exc.value) and 'slow' in str(exc.value)


@pytest.fixture
def config_copy(tmp_path, monkeypatch):
    dst = tmp_path / 'config'
    shutil.copytree(registry.config_dir(), dst)
    monkeypatch.setattr(registry, 'config_dir', lambda: dst)
    return dst


@pytest.mark.parametrize('edit,key', [
    (lambda s: s.replace('  radius: 0.05\n', ''), 'arm.radius'),                       # missing key
    (lambda s: s + 'extra_key: 1\n', 'extra_key'),                                  # extra key
    (lambda s: s.replace('shoulder_rate: 0.0', 'shoulder_rate: fast'), 'arm.shoulder_rate'),  # type
    (lambda s: s.replace('shoulder_rate: 0.0', 'shoulder_rate: .nan'), 'arm.shoulder_rate'),  # NaN
    (lambda s: s.replace('radius: 0.08', 'radius: -0.08'), 'ring.radius'),              # range
])
def test_bad_task_file_names_file_and_key(config_copy, edit, key):
    f = config_copy / 'tasks' / 'dressing.yaml'
    f.write_text(edit(f.read_text()))
    with pytest.raises(ParamError) as exc:
        task_defaults('dressing')
    assert key in str(exc.value) and 'dressing.yaml' in str(exc.value)


def test_bad_scenario_file_names_file_and_key(config_copy):
    f = config_copy / 'scenarios' / 'glass' / 'fast.yaml'
    f.write_text('reference: {kind: smooth, x_finl_m: 2.0}\n')
    with pytest.raises(ParamError) as exc:
        load_scenario('glass', 'fast')
    assert 'fast.yaml' in str(exc.value) and 'reference.x_finl_m' in str(exc.value)
