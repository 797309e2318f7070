"""The worker: one row per trial from the same core as `assist sim`; invalid scenes and
simulator errors are rows, not crashes."""
import json
import subprocess
import sys

import pytest

from assist_bringup.eval import worker
from assist_bringup.eval.trials import Trial, make_trials
from assist_bringup.eval.distributions import load_distribution


def _sim_json(task, scenario, overrides):
    cmd = [sys.executable, '-m', 'assist_bringup.cli', 'sim', task, '--scenario', scenario, '--json']
    for k, v in overrides.items():
        cmd += ['--set', f'{k}={json.dumps(v)}']
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_row_matches_assist_sim_of_the_same_scene():
    t = make_trials('feeding', load_distribution('feeding'), 3, seed=4)[2]
    row = worker.run_trial('feeding', t)
    m = _sim_json('feeding', t.scenario, t.overrides)
    assert row['valid'] and not row['error']
    assert row['planned_collision'] == m['collision']          # the sim's own verdict on the planned point
    assert row['success'] <= m['success']                      # the arm's verdict is never looser
    assert row['min_clearance_hand_m'] == m['min_clearance_hand_m']
    assert row['completion_time_s'] == (m['completion_time_s'] if row['success'] else None)
    assert row['clearance_m'] == min(m['min_clearance_hand_m'], m['min_clearance_head_m'])
    assert row['hands.count'] == t.values['hands.count'] and row['option'] == t.option


def test_rows_are_reproducible_except_cpu_time():
    trials = make_trials('dressing', load_distribution('dressing'), 2, seed=1)
    a, b = worker.run_batch('dressing', trials), worker.run_batch('dressing', trials)
    for x, y in zip(a, b):
        x.pop('cpu_s'), y.pop('cpu_s')
        assert x == y


def test_a_scene_the_schema_refuses_is_an_invalid_row():
    t = Trial(0, 0, None, 'step', 0, {}, {'glass.pendulum_length': 0.2})   # water above the rim
    row = worker.run_trial('glass', t)
    assert row['valid'] is False and 'pendulum_length' in row['error'] and row['success'] is False


def test_a_simulator_exception_is_a_row_with_the_error(monkeypatch):
    class Boom:
        @staticmethod
        def simulate(params):
            raise RuntimeError('solver exploded')
    monkeypatch.setattr(worker.importlib, 'import_module', lambda name: Boom)
    row = worker.run_trial('feeding', Trial(0, 0, None, 'no_obstacles', 0, {}, {}))
    assert row['valid'] is True and row['error'] == 'RuntimeError: solver exploded'


@pytest.mark.parametrize('task', ['transport', 'glass'])
def test_every_task_has_its_metric_columns(task):
    d = load_distribution(task)
    t = make_trials(task, d, 1, seed=0)[0]
    if task == 'glass':   # shorter run: a quick move and limit
        t = Trial(0, 0, t.option, t.scenario, 0, t.values, {**t.overrides, 'time_limit_s': 4.0,
                                                          'reference.duration_s': 2.0})
    row = worker.run_trial(task, t)
    assert not row['error']
    for c in worker.METRICS[task]:
        assert c in row
    assert isinstance(row['success'], bool)


def test_a_hand_on_the_arms_upper_link_is_a_contact_though_the_spoon_never_touches():
    """The whole arm counts: a resting hand where the arm's upper link is at the start."""
    from assist_common.params.registry import load_scenario
    from assist_robot.kinematics import RobotModel
    from assist_robot.placement import initial_configuration
    p = load_scenario('feeding', 'no_obstacles').params
    robot = RobotModel.for_task('feeding', p)
    pts = robot.capsule_points(initial_configuration('feeding', p, robot)[0])
    on_link = (0.5 * (pts[3] + pts[4])).round(4).tolist()
    t = Trial(0, 0, None, 'no_obstacles', 0, {}, {'human.left_hand.center': on_link})
    row = worker.run_trial('feeding', t)
    assert not row['error'] and not row['planned_collision']      # the spoon's path never meets it
    assert row['collision'] and not row['success'] and row['arm_clearance_m'] < 0
    assert row['contact'] == 'person' and row['contact_with'].endswith('left_hand')
    assert row['contact_onset_s'] == 0.0                           # touching from the first tick
    assert row['cause'] == 'contact_at_start' and row['solvable'] is False
    free = worker.run_trial('feeding', Trial(0, 0, None, 'no_obstacles', 0, {}, {}))
    assert free['success'] and free['contact'] == '' and free['cause'] == '' and free['solvable']
    assert free['contact_onset_s'] is None
    assert free['arm_clearance_m'] > 0 and free['arm_final_error_m'] < 0.01
