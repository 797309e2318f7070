"""The box-to-hand error during a dropout (docs/safety.md): with the blind travel bounded
and a coupled partner it stays below dropout_error_bound, which is below the box's half side,
for 2 s dropouts around the corner of the path, where the thesis's constant-velocity
prediction leaves the box behind on the old leg."""
import pytest

from assist_common.params.registry import load_scenario
from assist_estimator.blind_motion import dropout_error_bound
from assist_estimator.transport_sim import simulate
from human_sim.box_partner import WINDOW_S

# the partner least quick to notice the box: the distribution's far ends
PARTNER = {'hand.partner.model': 'coupled', 'hand.partner.feel_m': 0.03, 'hand.partner.reaction_s': 0.25,
           'hand.partner.decel_mps2': 1.0}


def run(blind, start_s, rate_hz=10.0):
    ov = {'dt': 0.01, 'hand.noise_std_m': 0.0, 'hand.sample_rate_hz': rate_hz, 'hand.dropout_start_s': start_s,
          'hand.dropout_samples': int(round(2.0 * rate_hz)), 'imitation.mode': 'kalman',
          'imitation.blind.model': blind, **PARTNER}
    return load_scenario('transport', 'tremor_q0.1_r10', ov).params


def bound(p):
    h, b = p.hand, p.imitation.blind
    return dropout_error_bound(error_at_start_m=0.0, hand_speed_mps=h.speed, feel_m=h.partner.feel_m,
                               reaction_s=h.partner.reaction_s, feel_window_s=WINDOW_S,
                               partner_decel_mps2=h.partner.decel_mps2,
                               after_s=b.after_s, travel_m=b.travel_m, decel_mps2=b.decel_mps2)


def test_the_bound_is_within_the_half_side():
    p = run('bounded', 6.0)
    assert bound(p) <= p.imitation.tolerance_max_m + 1e-12


@pytest.mark.parametrize('start_s', [5.2, 6.0, 6.6, 8.0])
def test_bounded_blind_keeps_the_error_below_the_bound(start_s):
    p = run('bounded', start_s)
    m = simulate(p).metrics
    assert m['max_error_dropout_m'] <= bound(p)
    assert m['success']


def test_constant_velocity_through_the_corner_leaves_the_half_side():
    """The thesis's handling on the same scene: the prediction runs on up the old leg."""
    m = simulate(run('constant_velocity', 6.0)).metrics
    assert m['max_error_dropout_m'] > 0.1
