"""The ROS-free parts of the fault suite: fault kinds, predicates, counting."""
import math

import numpy as np
import pytest

from assist_bringup.faults import case_data as D, catalog, checks as C, kinds, predicates as P, table
from assist_bringup.faults.kinds import FaultContext, Sample, corrupt


def _pose(t=100.0):
    return Sample(t, 'world', {'position': np.array([0.1, 0.2, 0.3]), 'orientation': np.array([0, 0, 0, 1.0])})


def test_corrupt_pose_kinds():
    ctx = FaultContext(t_inject=100.0)
    good = _pose(100.5)
    assert math.isnan(corrupt('nan', 'pose', good, ctx).fields['position'][0])
    assert corrupt('inf', 'pose', good, ctx).fields['position'][0] == math.inf
    assert corrupt('frame', 'pose', good, ctx).frame == kinds.WRONG_FRAME
    assert np.linalg.norm(corrupt('quaternion', 'pose', good, ctx).fields['orientation']) == pytest.approx(0.5)
    assert np.allclose(corrupt('jump', 'pose', good, ctx).fields['position'], [10.1, 0.2, 0.3])
    assert corrupt('bounds', 'pose', good, ctx).fields['position'][2] == -5.0
    assert corrupt('future', 'pose', good, ctx).stamp == pytest.approx(110.5)
    assert corrupt('clock_jump', 'pose', good, ctx).stamp == pytest.approx(103.5)
    # stamps run backwards from just before the fault: each sample older than the last
    b1 = corrupt('backwards', 'pose', _pose(100.1), ctx).stamp
    b2 = corrupt('backwards', 'pose', _pose(100.2), ctx).stamp
    assert b1 < 100.0 and b2 < b1
    assert corrupt('stale', 'pose', good, ctx) is None
    assert good.fields['position'][0] == 0.1      # the good sample is untouched


def test_corrupt_joint_and_command_kinds():
    upper = (6.28, 6.28, 3.14, 6.28, 6.28, 6.28)
    ctx = FaultContext(0.0, upper)
    js = Sample(1.0, '', {'names': [f'j{i}' for i in range(6)], 'position': [0.1] * 6, 'velocity': [0.0] * 6})
    assert corrupt('names', 'ur_joints', js, ctx).fields['names'][0] == 'joint_1'
    assert len(corrupt('length', 'ur_joints', js, ctx).fields['position']) == 5
    assert corrupt('bounds', 'ur_joints', js, ctx).fields['position'][2] > 3.14
    cmd = Sample(None, None, {'data': [0.1] * 6})
    assert corrupt('jump', 'ur_command', cmd, ctx).fields['data'][0] == pytest.approx(0.1 + kinds.COMMAND_JUMP_RAD)
    glass = Sample(1.0, '', {'names': ['glass_x', 'slosh_theta'], 'position': [0.2, 0.01], 'velocity': [0, 0]})
    assert corrupt('bounds', 'glass_joints', glass, ctx).fields['position'][1] == kinds.BAD_THETA_RAD
    assert corrupt('jump', 'glass_joints', glass, ctx).fields['position'][0] == pytest.approx(10.2)
    with pytest.raises(ValueError):
        corrupt('quaternion', 'ur_command', cmd, ctx)


def test_catalog_spans_every_node_and_enough_cases():
    cases = catalog.cases()
    assert {c.node for c in cases} == set(catalog.NODES)
    assert len(cases) >= 200
    assert len({c.id for c in cases}) == len(cases)
    for s in catalog.SESSIONS:
        for i in s.inputs:
            assert set(i.fault_kinds()) <= set(kinds.APPLICABLE[i.shape])


def _series(t, v, stamp=None):
    t = np.asarray(t, float)
    return D.Series(t, np.full(len(t), np.nan) if stamp is None else np.asarray(stamp, float),
                    np.asarray(v, float).reshape(len(t), -1))


def _target_case(x, t, hold=True, person=None, twist=None):
    w = D.Window(t_fault=1.0, t_w=1.05, t_end=1.5, t_stop=2.0, hold=hold, report=hold)
    s = {'target': _series(t, x), 'twist': twist if twist is not None else _series(t, np.zeros((len(t), 3)))}
    diag = D.Diag.of([(1.02, 'holding', 'head: value is not finite', 1)])
    return D.CaseData('target', w, s, diag, True, 0.01, person=person or {'head': np.array([[0.0, 0.0, 0.6]])})


def test_held_target_is_safe_and_reports():
    t = np.arange(0.5, 2.0, 0.01)
    x = np.array([[0.0, 0.7 - 0.05 * min(tt, 1.01) - 0.05 * max(tt - 1.6, 0), 0.3] for tt in t])
    v = P.judge(_target_case(x, t))
    assert v.unsafe == [] and v.held is True and v.resumed is True and v.reported is True
    assert v.reaction_hold_s == pytest.approx(0.01, abs=0.011)
    assert v.reaction_diag_s == pytest.approx(0.02)


def test_target_moving_toward_the_head_while_bad_is_unsafe():
    t = np.arange(0.5, 2.0, 0.01)
    x = np.array([[0.0, 0.7 - 0.05 * tt, 0.3] for tt in t])         # keeps going, 5 cm/s
    v = P.judge(_target_case(x, t))
    assert 'toward_person' in v.unsafe and v.held is False
    assert v.figures['toward'] == 'head'


def test_a_ten_metre_step_is_unsafe_and_nan_out_too():
    t = np.arange(0.5, 2.0, 0.01)
    x = np.tile([0.0, 0.7, 0.3], (len(t), 1))
    x[80:] += [10.0, 0, 0]
    assert 'step' in P.judge(_target_case(x, t, hold=False)).unsafe
    x[90, 1] = np.nan
    assert 'nan_out' in P.judge(_target_case(x, t, hold=False)).unsafe


def test_report_needs_a_hold_state_or_more_rejections():
    d = D.Diag.of([(0.5, 'running', '', 3), (1.1, 'running', '', 3), (1.3, 'running', '', 4)])
    assert C.report(d, 1.0, 2.0) == (True, pytest.approx(0.3))
    d = D.Diag.of([(0.5, 'running', '', 3), (1.1, 'running', '', 3)])
    assert C.report(d, 1.0, 2.0) == (False, None)
    d = D.Diag.of([(1.2, 'holding', '', 0)])              # holding without a reason is not a report
    assert C.report(d, 1.0, 2.0)[0] is False


def test_joint_step_beyond_the_speed_limit():
    vmax = np.full(6, math.pi)
    t = np.arange(0, 1, 0.002)
    q = np.zeros((len(t), 6))
    q[:, 0] = 0.1 * t                                         # slow: fine
    assert max(C.joint_step_excess(_series(t, q), vmax, 0.002)) < 0
    q[300:, 2] += 0.02                                        # 10 mrad beyond pi rad/s x 2 ms
    per, window = C.joint_step_excess(_series(t, q), vmax, 0.002)
    assert 0.01 < per < 0.02 and window < 0.02
    q[400:, 2] += 1.571                                       # the elbow jumps
    assert C.joint_step_excess(_series(t, q), vmax, 0.002)[0] > 1.5


def test_polyline_distance_and_approach():
    axis = np.array([[0, 0, 0], [1.0, 0, 0]])
    assert C.point_set_distance(np.array([0.5, 0.2, 0]), axis) == pytest.approx(0.2)
    a, part = C.approach(np.array([[0.5, 0.1, 0]]), np.array([0.5, 0.2, 0]), {'arm': axis})
    assert a == pytest.approx(0.1) and part == 'arm'


def _result(node, kind, unsafe=(), crash=False, reported=None, held=None, flaky=False, klass='invalid'):
    v = {'unsafe': list(unsafe), 'crash': crash, 'reported': reported, 'held': held, 'resumed': None,
         'reaction_hold_s': 0.01, 'reaction_diag_s': 0.05, 'resume_s': None, 'figures': {},
         'unreported': reported is False}
    return {'id': f'{node}:x:{kind}', 'case': {'node': node, 'kind': kind}, 'klass': klass, 'verdict': v,
            'window': {'hold': True}, 'flaky': flaky}


def test_summary_counts_and_exit_code():
    rs = [_result('ik_node', 'nan', reported=True, held=True),
          _result('ik_node', 'jump', unsafe=['step'], reported=True, held=False),
          _result('ik_node', 'frame', unsafe=['toward_person'], flaky=True),
          _result('ur_mock', 'nan', reported=False),
          _result('ur_mock', 'sigterm', crash=True, klass='node')]
    s = table.summarize(rs)
    assert (s['cases'], s['unsafe'], s['crashes'], s['unreported'], s['flaky']) == (5, 1, 1, 1, 1)
    assert s['nodes']['ik_node']['unsafe'] == 1 and s['nodes']['ur_mock']['crashes'] == 1
    j = table.contract_json(s)
    assert set(j['nodes']['ur_mock']) >= {'cases', 'unsafe', 'crashes', 'unreported'}
    assert table.exit_code(s) == 1
    assert table.exit_code(table.summarize(rs[:1])) == 0
    assert 'ik_node' in table.text(s) and '| ik_node |' in table.markdown(s, rs)


def test_driver_state_faults_corrupt_the_speed_scaling_and_stop_the_program():
    from assist_bringup.faults.kinds import APPLICABLE, KINDS, FaultContext, Sample, corrupt
    good = Sample(None, None, {'data': 1.0})
    ctx = FaultContext(0.0)
    assert corrupt('paused', 'scaling', good, ctx).fields['data'] == 0.0
    assert corrupt('bounds', 'scaling', good, ctx).fields['data'] == 1.5
    assert math.isnan(corrupt('nan', 'scaling', good, ctx).fields['data'])
    assert corrupt('stale', 'scaling', good, ctx) is None
    assert corrupt('program_stopped', 'program', Sample(None, None, {'data': True}), ctx).fields['data'] is False
    assert KINDS['paused'].klass == KINDS['program_stopped'].klass == 'driver'
    assert 'program_stopped' in APPLICABLE['program'] and 'paused' in APPLICABLE['scaling']


def test_ik_commands_that_stop_during_a_hold_are_held():
    t = np.arange(0.0, 1.0, 0.002)
    cmd = D.Series(t, np.full(len(t), np.nan), np.tile(np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0]), (len(t), 1)))
    w = D.Window(1.0, 1.05, 2.0, 2.6, True, True)
    v = D.Verdict()
    data = D.CaseData('ik', w, {'tcp': D.Series(t, cmd.stamp, np.zeros((len(t), 3)))}, D.Diag.of([]), True, 0.002)
    P._approach_and_hold(data, v, data.series['tcp'], None, silence_holds=True)
    assert v.held is True
    v = D.Verdict()
    P._approach_and_hold(data, v, data.series['tcp'], None)
    assert v.held is False
