"""Parameters that break the design rules are refused at load (and so at node start)."""
import pytest

from assist_common.params.registry import ParamError, load_scenario


@pytest.mark.parametrize('task,over,word', [
    ('feeding', {'planner.gamma_min': 0.2}, 'gamma_min'),
    ('feeding', {'planner.gamma_min': 0.005}, 'w_eps'),          # eps(B) = 0.0098 >= gamma_min
    ('feeding', {'planner.s_a': 0.6}, 's_a + s_c'),
    ('feeding', {'planner.eps_cap': 0.3}, 'eps_cap'),
    ('dressing', {'planner.s_c': 0.3}, 's_a + s_c + s_d'),
    ('dressing', {'ring.radius': 0.04}, 'ring.radius'),
])
def test_refused(task, over, word):
    name = 'no_obstacles' if task == 'feeding' else 'static_0'
    with pytest.raises(ParamError, match=word.replace('+', r'\+')):
        load_scenario(task, name, over)
