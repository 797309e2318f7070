"""The demo's repeat summary on synthetic run metrics (no processes)."""
from assist_bringup.demo import _slowest, _very_late


def _run(ik_rate, ik_late, ik_task, planner_late=0):
    return {'loops': {
        'ik_node': {'rate_hz': ik_rate, 'nominal_hz': 500.0, 'late_ticks_2p': ik_late,
                    'task_late_ticks_2p': ik_task, 'lateness_max_ms': 2.0 * ik_late, 'lateness_max_at_s': 1.0},
        'feeding_planner': {'rate_hz': 100.0, 'nominal_hz': 100.0, 'late_ticks_2p': planner_late,
                            'lateness_max_ms': 25.0, 'lateness_max_at_s': 0.2}}}


def test_very_late_ticks_add_up_over_runs_with_the_task_share_and_the_worst():
    rows = [_run(499.0, 3, 1), _run(497.5, 0, 0), _run(500.0, 2, 0, planner_late=1)]
    late = _very_late(rows)
    assert set(late) == {'ik_node', 'feeding_planner'}
    assert late['ik_node'][:2] == (5, 1) and abs(late['ik_node'][2] - 3.0) < 1e-12   # 6 ms at 500 Hz
    assert late['feeding_planner'] == (1, None, 2.5)           # no task-phase figure: unknown, not 0
    assert _slowest(rows) == {'ik_node': 497.5}
    assert _very_late([_run(500.0, 0, 0)]) == {}


def _gaps(stamp_ms, rec_ms, over):
    g = {'max_gap_s': rec_ms * 1e-3, 'over_periods': over}
    return {'/joint_states': {'stamp': {'max_gap_s': stamp_ms * 1e-3, 'over_periods': over}, 'recorded': g},
            '/forward_position_controller/commands': {'stamp': None, 'recorded': dict(g, over_periods=0)}}


def test_largest_gaps_take_the_worst_run_and_count_the_runs_with_a_stall():
    from assist_bringup.demo import _largest_gaps
    rows = [{'stream_gaps': _gaps(8.0, 9.0, 0)}, {'stream_gaps': _gaps(335.0, 336.0, 1)}, {}]
    g = _largest_gaps(rows)
    assert g['/joint_states'] == (0.335, 0.336, 1)
    a, b, n = g['/forward_position_controller/commands']
    assert a is None and abs(b - 0.336) < 1e-12 and n == 0
