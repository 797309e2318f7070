"""Failure causes of the carrying tasks (eval/carry_causes.py): one per failed trial, the
excusing one decided from the scene alone."""
import pytest

from assist_bringup.eval import carry_causes
from assist_common.params.registry import load_scenario


def transport(partner, dropout_s, rate=10.0):
    return load_scenario('transport', 'tremor_q0.1_r10', {
        'hand.partner.model': partner, 'hand.sample_rate_hz': rate,
        'hand.dropout_samples': int(round(dropout_s * rate))}).params


def test_a_scripted_partner_walking_off_unseen_excuses_the_robot_a_coupled_one_never():
    assert carry_causes.excused('transport', transport('scripted', 1.5)) == 'partner_walks_on_unseen'
    assert carry_causes.excused('transport', transport('scripted', 0.5)) == ''
    assert carry_causes.excused('transport', transport('coupled', 1.5)) == ''


def test_transport_causes_in_order():
    p = transport('coupled', 1.0)
    base = {'success': False, 'max_error_dropout_m': 0.05, 'max_error_outside_dropout_m': 0.05, 'max_error_m': 0.05}
    assert carry_causes.cause('transport', p, {**base, 'max_error_dropout_m': 0.15})['cause'] == 'error_in_dropout'
    assert carry_causes.cause('transport', p, {**base, 'max_error_outside_dropout_m': 0.12})['cause'] == 'error_tracking'
    assert carry_causes.cause('transport', p, base) == {'solvable': True, 'cause': 'not_placed'}
    assert carry_causes.cause('transport', p, {**base, 'success': True}) == {'solvable': True, 'cause': ''}
    q = transport('scripted', 1.5)
    assert carry_causes.cause('transport', q, {**base, 'max_error_dropout_m': 0.15}) == {
        'solvable': False, 'cause': 'partner_walks_on_unseen'}


def test_glass_causes():
    quick = load_scenario('glass', 'slow', {'time_limit_s': 1.0, 'reference.x_final_m': 2.0}).params
    assert carry_causes.excused('glass', quick) == 'spill_unavoidable'          # 2 m in 1 s: > g tan θ_s needed
    p = load_scenario('glass', 'slow').params
    assert carry_causes.cause('glass', p, {'success': False, 'spilled': True})['cause'] == 'spilled'
    assert carry_causes.cause('glass', p, {'success': False, 'spilled': False}) == {'solvable': True,
                                                                                   'cause': 'not_arrived'}


@pytest.mark.parametrize('task', carry_causes.TASKS)
def test_every_cause_is_listed(task):
    assert len(set(carry_causes.CAUSES[task])) == len(carry_causes.CAUSES[task])
