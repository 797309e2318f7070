"""The task graph descriptions that both `ros2 launch` and `assist run` read."""
import ast
from pathlib import Path

import pytest
import yaml

from assist_bringup.graph import load_graph
from assist_bringup.graph_run import _overrides, _params_file
from assist_common.params.registry import SCENARIOS, load_scenario, parse_set

ROOT = Path(__file__).resolve().parents[1]
CHAINS = {  # issue 8: the graphs
    'feeding': ['human_sim', 'feeding_planner', 'ik_node', 'ur_mock'],
    'dressing': ['human_sim', 'dressing_planner', 'ik_node', 'ur_mock'],
    'transport': ['human_sim', 'hand_tracker', 'imitation_controller', 'ik_node', 'ur_mock'],
    'glass': ['human_sim', 'glass_plant', 'slosh_mpc', 'ik_node', 'ur_mock'],
}


def _console_scripts(pkg):
    for node in ast.walk(ast.parse((ROOT / 'src' / pkg / 'setup.py').read_text())):
        if isinstance(node, ast.Dict):
            for k, v in zip(node.keys, node.values):
                if isinstance(k, ast.Constant) and k.value == 'console_scripts':
                    return [i.split('=')[0].strip() for i in ast.literal_eval(v)]


@pytest.mark.parametrize('task', list(SCENARIOS))
def test_graph_nodes_are_contract_executables(task):
    g = load_graph(task)
    for n in g.nodes:
        assert n.executable in _console_scripts(n.package), f'{n.package}/{n.executable}'
    active = [n.executable for n in g.active_nodes(load_scenario(task, SCENARIOS[task][0]).params)]
    assert active == CHAINS[task]


def test_feeding_tracker_is_optional():
    p = load_scenario('feeding', 'moving_hand_f2', {'planner.use_tracker': True}).params
    assert 'hand_tracker' in [n.executable for n in load_graph('feeding').active_nodes(p)]


@pytest.mark.parametrize('task', list(SCENARIOS))
def test_launch_file_reads_the_same_description(task):
    text = (ROOT / 'src' / 'assist_bringup' / 'launch' / f'{task}.launch.py').read_text()
    tree = ast.parse(text)
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, 'id', '') == 'task_launch_description']
    assert len(calls) == 1 and calls[0].args[0].value == task


def test_params_file_carries_overrides_with_ros_types(tmp_path):
    scen = load_scenario('transport', 'direct_tremor', parse_set(['hand.noise_std_m=0.02', 'hand.legs=[[0,0,1.5]]']))
    assert _overrides(scen) == {'hand.noise_std_m': 0.02, 'hand.legs': [[0.0, 0.0, 1.5]]}
    data = yaml.safe_load(_params_file(scen, tmp_path).read_text())
    params = data['/**']['ros__parameters']
    assert params['scenario'] == 'direct_tremor'
    assert params['hand.noise_std_m'] == 0.02
    assert yaml.safe_load(params['hand.legs']) == [[0.0, 0.0, 1.5]]  # nested lists travel as YAML text
