"""Cost of one human_sim snapshot (truth and measured) per task."""
import timeit

from assist_common.params.registry import load_scenario
from human_sim.scene import HumanSim

CASES = [('feeding', 'moving_hand_f2'), ('dressing', 'dynamic_a1'), ('transport', 'tremor_q0.1_r10'),
         ('glass', 'fast')]


def run():
    out = []
    for task, name in CASES:
        sim = HumanSim.for_task(task, load_scenario(task, name).params)
        n = 2000
        t = min(timeit.repeat(lambda: sim.truth(1.234), number=n, repeat=3)) / n
        tm = min(timeit.repeat(lambda: sim.measured(17), number=n, repeat=3)) / n
        out.append({'name': f'human_sim.truth[{task}/{name}]', 'value': t * 1e6, 'unit': 'us',
                    'compared_with': 'truth published at 100 Hz: budget 10000 us'})
        out.append({'name': f'human_sim.measured[{task}/{name}]', 'value': tm * 1e6, 'unit': 'us',
                    'compared_with': f'ratio to truth: {tm / t:.2f}'})
    return out
