"""TaskStatus: fixed keys, levels, the round trip through key/value text, non-status -> None."""
import math

import pytest

from assist_common.task_status import ERROR, FIXED_KEYS, OK, WARN, TaskState, TaskStatus


def _roundtrip(st: TaskStatus) -> TaskStatus:
    back = TaskStatus.from_key_values(dict(st.key_values()))
    assert back is not None
    return back


def test_fixed_keys_come_first_in_order_then_the_nodes_own():
    st = TaskStatus(TaskState.RUNNING, t=1.25, rejected_inputs=3, values={'distance_m': 0.5, 'ok': True})
    keys = [k for k, _ in st.key_values()]
    assert keys[:4] == list(FIXED_KEYS)
    assert keys[4:] == ['distance_m', 'ok']


@pytest.mark.parametrize('state', list(TaskState))
def test_roundtrip_every_state(state):
    st = TaskStatus(state, reason='head: stale' if state is TaskState.HOLDING else '', t=12.345678901234,
                    rejected_inputs=7, values={'x': 0.1 + 0.2, 'n': 4, 'flag': False, 'none': None, 'name': 'ring'})
    back = _roundtrip(st)
    assert back.state is state
    assert back.reason == st.reason
    assert back.t == st.t            # floats are written with repr: exact
    assert back.rejected_inputs == 7
    assert back.values == {'x': 0.1 + 0.2, 'n': 4, 'flag': False, 'none': None, 'name': 'ring'}


def test_no_task_time_before_the_start_roundtrips_as_none():
    st = TaskStatus(TaskState.WAITING)
    assert dict(st.key_values())['t'] == ''
    back = _roundtrip(st)
    assert back.t is None and back.rejected_inputs == 0 and back.reason == '' and dict(back.values) == {}


def test_integer_task_time_comes_back_as_float():
    back = _roundtrip(TaskStatus(TaskState.RUNNING, t=3))
    assert back.t == 3.0 and isinstance(back.t, float)


def test_non_finite_values_are_written_as_null():
    kv = dict(TaskStatus(TaskState.RUNNING, t=0.0, values={'a': math.nan, 'b': math.inf}).key_values())
    assert kv['a'] == 'null' and kv['b'] == 'null'
    back = TaskStatus.from_key_values(kv)
    assert back.values == {'a': None, 'b': None}


def test_own_values_cannot_shadow_fixed_keys():
    st = TaskStatus(TaskState.DONE, reason='', t=1.0, values={'state': 'failed', 't': 99.0, 'extra': 1})
    kv = st.key_values()
    assert [k for k, _ in kv].count('state') == 1 and [k for k, _ in kv].count('t') == 1
    back = TaskStatus.from_key_values(dict(kv))
    assert back.state is TaskState.DONE and back.t == 1.0


@pytest.mark.parametrize('state, level', [(TaskState.WAITING, OK), (TaskState.RUNNING, OK),
                                          (TaskState.DONE, OK), (TaskState.HOLDING, WARN),
                                          (TaskState.FAILED, ERROR)])
def test_levels(state, level):
    assert state.level == level
    assert TaskStatus(state).level == level


def test_terminal_states():
    assert {s for s in TaskState if s.terminal} == {TaskState.DONE, TaskState.FAILED}


def test_message_is_the_reason_or_the_state():
    assert TaskStatus(TaskState.HOLDING, reason='no valid head yet').message == 'no valid head yet'
    assert TaskStatus(TaskState.RUNNING).message == 'running'


@pytest.mark.parametrize('kv', [{}, {'rate_hz': '100.0', 'ticks': '5'}, {'state': 'exploded'},
                                {'state': ''}, {'state': 'RUNNING'}])
def test_non_status_is_none(kv):
    assert TaskStatus.from_key_values(kv) is None


@pytest.mark.parametrize('count', ['many', 'true', '1e999', '[1, 2]'])
def test_another_tools_status_with_a_state_key_is_not_a_task_status(count):
    # e.g. a driver's status {state: running, rejected_inputs: many}: not ours, and no exception
    assert TaskStatus.from_key_values({'state': 'running', 'rejected_inputs': count}) is None


def test_missing_fixed_keys_take_their_defaults():
    st = TaskStatus.from_key_values({'state': 'done', 'rejected_inputs': 'null'})
    assert st == TaskStatus(TaskState.DONE)


def test_state_is_also_its_string_value():
    assert TaskState('holding') is TaskState.HOLDING
    assert TaskState.DONE == 'done'
