"""`--graph`: each sampled trial goes to `assist run` with its overrides; the graph's JSON is
set beside the sim's row (subprocess faked here; the real run is a graph test's business)."""
import json
import subprocess
import sys
import types

import yaml

from assist_bringup.eval import graph_check
from assist_bringup.eval.trials import make_trials
from assist_bringup.eval.distributions import load_distribution
from assist_common.params.registry import load_scenario


def test_command_reproduces_the_trial_through_set():
    t = make_trials('feeding', load_distribution('feeding'), 2, seed=0)[1]
    cmd = graph_check.command('feeding', t)
    assert cmd[:6] == [sys.executable, '-m', 'assist_bringup.cli', 'run', 'feeding', '--scenario']
    assert cmd[-1] == '--json'
    sets = dict(a.split('=', 1) for a in cmd[8:-1:2])
    assert all(x == '--set' for x in cmd[7:-1:2])
    parsed = {k: yaml.safe_load(v) for k, v in sets.items()}       # the CLI parses V as YAML
    assert parsed == t.overrides
    assert load_scenario('feeding', t.scenario, parsed).params == load_scenario('feeding', t.scenario, t.overrides).params


def test_compare_sets_sim_beside_graph(monkeypatch):
    trials = make_trials('feeding', load_distribution('feeding'), 3, seed=0)
    sim_rows = [{'trial': t.index, 'success': True, 'collision': False, 'completion_time_s': 10.0,
                 'clearance_m': 0.05} for t in trials]
    outcomes = iter([(0, {'success': True, 'collision': False, 'min_arm_clearance_m': 0.03}),
                     (1, {'success': False, 'collision': True, 'min_arm_clearance_m': -0.01}),
                     (2, None)])

    def fake_run(cmd, capture_output, text, timeout):
        rc, metrics = next(outcomes)
        out = ('log line\n' + json.dumps({'task': 'feeding', **metrics}) + '\n') if metrics else ''
        return types.SimpleNamespace(returncode=rc, stdout=out, stderr='boom: node crashed')
    monkeypatch.setattr(subprocess, 'run', fake_run)
    rows, s = graph_check.compare('feeding', trials, sim_rows, 40.0)
    assert [r['graph_exit'] for r in rows] == [0, 1, 2]
    assert [r['graph_success'] for r in rows] == [True, False, None]
    assert rows[2]['graph_error'] == 'boom: node crashed'
    assert s['ran'] == 2 and s['crashed'] == 1 and s['agree'] == 1 and s['differ'] == [trials[1].index]
    assert s['sim_success_rate'] == 1.0 and s['graph_success_rate'] == 0.5
    assert s['graph_collision_rate'] == 0.5 and s['sim_collision_rate'] == 0.0
    md = graph_check.markdown('feeding', rows, s)
    assert '1 of 2 agree' in md and md.count('\n|') >= 5
