"""The task graph descriptions that both `ros2 launch` and `assist run` read."""
import ast
from pathlib import Path

import pytest
import yaml

from assist_bringup.graph.description import load_graph
from assist_bringup.graph.run import _overrides, _params_file
from assist_common.params.registry import SCENARIOS, load_scenario, parse_set

ROOT = Path(__file__).resolve().parents[1]
CHAINS = {  # the graphs, as README.md draws them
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


@pytest.mark.parametrize('task', list(SCENARIOS))
def test_launch_nodes_carry_priority_and_start(task):
    """What `ros2 launch` starts (launch_ros Node arguments): the graph's nodes in order,
    the graph's `nice` as ASSIST_NICE and `realtime_priority` as ASSIST_RT_PRIORITY in the
    node's environment (node_main and the control loop apply them), and human_sim publishing /assist/start, since nothing else does under ros2 launch."""
    from assist_bringup.graph.launch_description import node_specs
    scenario = SCENARIOS[task][-1]
    specs = node_specs(task, scenario)
    graph = load_graph(task).active_nodes(load_scenario(task, scenario).params)
    assert [(s['package'], s['executable'], s['name']) for s in specs] == \
        [(n.package, n.executable, n.node_name) for n in graph]
    for spec, n in zip(specs, graph):
        params = spec['parameters'][0]
        assert params['scenario'] == scenario and params['use_sim_time'] is False
        assert params.get('publish_start') is (True if n.package == 'human_sim' else None)
        env = spec.get('additional_env', {})
        assert env.get('ASSIST_NICE') == (str(n.nice) if n.nice else None)
        assert env.get('ASSIST_RT_PRIORITY') == (str(n.realtime_priority) if n.realtime_priority else None)
    # every control loop with a deadline (the 500 Hz arm loops, the MPC and its plant) runs at
    # a higher priority; the simulated person and the planners at the caller's
    nice = {s['executable']: s.get('additional_env', {}).get('ASSIST_NICE') for s in specs}
    assert nice['ik_node'] == '-10' and nice['ur_mock'] == '-10' and nice['human_sim'] is None
    if task == 'glass':
        assert nice['slosh_mpc'] == '-10' and nice['glass_plant'] == '-10'
    # every loop on SCHED_FIFO, by rate, the hardware side highest (ros2_control runs its loop
    # at 50), the simulated person lowest; all above 1, the executors' priority
    rt = {s['executable']: int(s.get('additional_env', {}).get('ASSIST_RT_PRIORITY', 0)) for s in specs}
    assert rt['ur_mock'] == 50 and rt['ik_node'] == 45 and rt['human_sim'] == 20
    assert all(rt[n] == 30 for n in rt if n.endswith(('planner', 'controller', 'tracker')))
    if task == 'glass':
        assert rt['glass_plant'] == 50 and rt['slosh_mpc'] == 40
    assert min(rt.values()) > 1


def test_launch_description_builds_nodes_from_the_specs(monkeypatch):
    """task_launch_description through stand-ins for `launch` / `launch_ros` (not on PyPI):
    the launch file's OpaqueFunction makes one launch_ros Node per spec, with its arguments."""
    import sys
    import types

    made = []

    class _Any:
        def __init__(self, *args, **kwargs):
            self.args, self.kwargs = args, kwargs

    class LaunchConfiguration(_Any):
        def perform(self, context):
            return context[self.args[0]]

    class Node(_Any):
        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            made.append(kwargs)

    mods = {'launch': {'LaunchDescription': _Any}, 'launch.actions': {'DeclareLaunchArgument': _Any,
                                                                      'OpaqueFunction': _Any},
            'launch.substitutions': {'LaunchConfiguration': LaunchConfiguration},
            'launch_ros': {}, 'launch_ros.actions': {'Node': Node}}
    for name, attrs in mods.items():
        mod = types.ModuleType(name)
        for k, v in attrs.items():
            setattr(mod, k, v)
        monkeypatch.setitem(sys.modules, name, mod)
    from assist_bringup.graph.launch_description import node_specs, task_launch_description
    desc = task_launch_description('glass')
    opaque = [a for a in desc.args[0] if 'function' in a.kwargs]
    assert len(opaque) == 1
    nodes = opaque[0].kwargs['function']({'scenario': 'slow', 'use_sim_time': 'true'})
    assert len(nodes) == len(made) == len(node_specs('glass', 'slow'))
    assert made == node_specs('glass', 'slow', use_sim_time=True)
    assert {m['executable']: m.get('additional_env') for m in made}['slosh_mpc'] == {'ASSIST_NICE': '-10',
                                                                                  'ASSIST_RT_PRIORITY': '40'}
