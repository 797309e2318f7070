"""How `assist run` reads /diagnostics: typed task statuses and per-node loop timing (no ROS
graph: the arrays a listener would have recorded)."""
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from assist_bringup.graph.metrics import hold_reasons, holding_time, loop_timing
from assist_bringup.graph.run import controller_status
from assist_common.diagnostics import diagnostic_status, plain_status
from assist_common.loop_stats import LoopStats
from assist_common.ros_msgs import to_time
from assist_common.task_status import OK, TaskState, TaskStatus


class _Recorded:
    def __init__(self, arrays):
        self.messages = {'/diagnostics': [(i * 0.1, a) for i, a in enumerate(arrays)]}

    def snapshot(self, topic):
        return list(self.messages[topic])


def _array(stamp, *statuses):
    arr = DiagnosticArray(status=list(statuses))
    arr.header.stamp = to_time(stamp)
    return arr


def _loop(name, rate, late):
    s = LoopStats(rate)
    t = 0.0
    for k in range(50):
        s.tick(t, t + 0.001, t - (2.0 / rate if k < late else 0.0))
        t += 1.0 / rate
    return plain_status(f'{name}/loop', name, OK, 'ok', s.summary()), s.summary()


def test_controller_state_is_the_typed_status_not_words_in_a_message():
    words = DiagnosticStatus(name='feeding_planner', message='done', values=[KeyValue(key='note', value='failed')])
    loop, _ = _loop('feeding_planner', 100.0, 0)
    rec = _Recorded([
        _array(1.0, diagnostic_status('feeding_planner', 'p', TaskStatus(TaskState.RUNNING, t=0.5))),
        _array(1.2, diagnostic_status('feeding_planner', 'p', TaskStatus(
            TaskState.DONE, t=9.9, values={'escape_activations': 2})), loop),
        _array(1.3, words, diagnostic_status('feeding_planner_other', 'x', TaskStatus(TaskState.FAILED))),
    ])
    st = controller_status(rec, 'feeding_planner')
    assert st.state is TaskState.DONE and st.t == 9.9 and st.values['escape_activations'] == 2
    assert controller_status(rec, 'ik_node') is None
    assert controller_status(_Recorded([_array(0.0, words)]), 'feeding_planner') is None
    ns = _Recorded([_array(0.0, diagnostic_status('/robot1/feeding_planner', 'p', TaskStatus(TaskState.HOLDING)))])
    assert controller_status(ns, 'feeding_planner').state is TaskState.HOLDING


def test_holding_time_and_reasons_from_task_statuses():
    def st(state, reason=''):
        return diagnostic_status('ik_node', 'ur5e', TaskStatus(state, reason))
    rec = _Recorded([_array(9.0, st(TaskState.HOLDING, 'before the start')),
                     _array(10.0, st(TaskState.RUNNING)), _array(10.5, st(TaskState.HOLDING, 'clearance 0.019 m')),
                     _array(11.0, st(TaskState.HOLDING, 'stale person')), _array(11.25, st(TaskState.RUNNING)),
                     _array(12.0, DiagnosticStatus(name='ik_node', message='holding'))])
    assert holding_time(rec, 'ik_node', 10.0) == 0.75
    assert hold_reasons(rec, 'ik_node', 10.0) == ['clearance 0.019 m', 'stale person']


def test_loop_timing_per_node_latest_wins():
    old, _ = _loop('ik_node', 500.0, 0)
    new, summary = _loop('ik_node', 500.0, 3)
    mpc, mpc_summary = _loop('slosh_mpc', 100.0, 1)
    rec = _Recorded([_array(1.0, old), _array(2.0, diagnostic_status('slosh_mpc', 'm', TaskStatus(TaskState.RUNNING)),
                                              mpc, new)])
    loops = loop_timing(rec)
    assert list(loops) == ['ik_node', 'slosh_mpc']
    assert loops['ik_node'] == summary and loops['ik_node']['late_ticks'] == 3
    assert loops['slosh_mpc']['rate_hz'] == mpc_summary['rate_hz'] and loops['slosh_mpc']['late_ticks'] == 1
    assert loop_timing(_Recorded([])) == {}
