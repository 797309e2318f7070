"""The sweep's comparison of a graph run with the simulation (no processes)."""
from assist_bringup.graph.sweep import Row, differences, loop_figures, markdown, outcome, very_late_loops


def test_outcome_compares_success_and_the_tasks_flag():
    assert outcome('feeding', {'success': True, 'collision': False, 'x': 1}) == {'success': True, 'collision': False}
    assert outcome('glass', {'success': False, 'spilled': True}) == {'success': False, 'spilled': True}
    assert outcome('transport', {'success': True, 'collision': True}) == {'success': True}


def test_differences_name_each_key_that_differs():
    sim = {'success': True, 'collision': False}
    assert differences('dressing', sim, dict(sim)) == []
    d = differences('dressing', sim, {'success': False, 'collision': True})
    assert d == ['success: sim True, graph False', 'collision: sim False, graph True']
    assert differences('glass', {'success': True, 'spilled': False}, {'success': None}) == \
        ['success: sim True, graph None', 'spilled: sim False, graph None']


def test_loop_figures_flag_a_loop_below_99_percent_of_nominal():
    run = {'loops': {'ik_node': {'rate_hz': 497.0, 'nominal_hz': 500.0, 'lateness_max_ms': 3.0},
                     'ur_mock': {'rate_hz': 480.0, 'nominal_hz': 500.0, 'lateness_max_ms': 1.0},
                     'feeding_planner': {'rate_hz': 50.0, 'nominal_hz': 100.0}}}
    f = loop_figures(run)
    assert set(f) == {'ik_node', 'ur_mock'}
    assert f['ik_node']['ok'] and not f['ur_mock']['ok']
    assert abs(f['ik_node']['late_periods_max'] - 1.5) < 1e-12


def test_markdown_counts_agreement_and_slow_loops():
    ok = Row('feeding', 'no_obstacles', 1, {'success': True, 'collision': False, 'completion_time_s': 10.0},
             {'success': True, 'collision': False, 'completion_time_s': 9.9, 'min_arm_clearance_m': 0.07,
              'loops': {'ik_node': {'rate_hz': 400.0, 'nominal_hz': 500.0},
                        'human_sim': {'rate_hz': 100.0, 'nominal_hz': 100.0, 'late_ticks_2p': 2,
                                      'lateness_max_ms': 31.0, 'lateness_max_at_s': 0.4,
                                      'task_late_ticks_2p': 1}}}, 0, 20.0)
    bad = Row('glass', 'slow', 1, {'success': True, 'spilled': False}, {'success': False, 'spilled': True}, 1, 15.0)
    bad.diffs = differences('glass', bad.sim, bad.run)
    dt = Row('feeding', 'moving_hand_f4', 1, {'success': False, 'collision': True},
             {'success': True, 'collision': False}, 0, 20.0, sim_graph_dt={'success': True, 'collision': False})
    dt.diffs = differences('feeding', dt.sim, dt.run)
    assert not dt.agree and dt.agree_at_graph_dt and not bad.agree_at_graph_dt
    md = markdown([ok, bad, dt])
    assert '1 of 3 runs agree with the simulation at the thesis Δt, 1 more' in md
    assert '**no**: success: sim True, graph False' in md
    assert 'with Δt 0.01 (thesis Δt: success: sim False, graph True' in md
    assert 'Loops below 99 % of nominal: 1 (feeding/no_obstacles: ik_node 400 Hz)' in md
    assert ('Loops (of 2, every node\'s) with a tick more than two periods late: 1 '
            '(feeding/no_obstacles: human_sim 2× (≤ 3.1 T, at 0.4 s; in the task 1))') in md
    assert 'Of those, with such a tick after task time 0: 1' in md


def test_very_late_loops_are_those_with_ticks_beyond_two_periods():
    run = {'loops': {'ik_node': {'rate_hz': 500.0, 'nominal_hz': 500.0, 'late_ticks_2p': 0, 'lateness_max_ms': 3.9},
                     'ur_mock': {'rate_hz': 500.0, 'nominal_hz': 500.0, 'late_ticks_2p': 1,
                                 'lateness_max_ms': 5.0, 'lateness_max_at_s': 7.25},
                     'feeding_planner': {'rate_hz': 100.0, 'nominal_hz': 100.0}}}
    v = very_late_loops(run)
    assert set(v) == {'ur_mock'} and v['ur_mock'][0] == 1 and v['ur_mock'][3] is None
    assert abs(v['ur_mock'][1] - 2.5) < 1e-12 and v['ur_mock'][2] == 7.25
