"""The velocity weight Q_v (ẋ − ṙ)²: it damps the closed loop's low mode that a braking
reference excites, so the glass stops at the goal instead of swinging 2 cm past it and back."""
import numpy as np

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_sim import simulate
from assist_mpc.slosh_mpc import MpcSettings
from assist_mpc.tracking_qp import reference_velocity

# A glass filled to 13.3 of 15 cm, carried 0.95 m behind a hand peaking at 1.17 m/s (quintic,
# peak = 1.875 d / T), at the fill level's limits: one of the eval's scenes whose overshoot
# with the thesis's weights was 2.3 cm.
SCENE = {'glass.pendulum_length': 0.133, 'reference.x_final_m': 0.95,
         'reference.duration_s': 1.875 * 0.95 / 1.17, 'reference.rate_hz': 50.0,
         'mpc.reference_mode': 'predicted', 'mpc.limits': 'fill_level', 'time_limit_s': 12.0}


def run(q_v):
    return simulate(load_scenario('glass', 'slow', {**SCENE, 'mpc.q_v': q_v}).params)


def test_velocity_weight_stops_the_glass_at_the_goal_without_the_swing():
    plain, damped = run(0.0), run(10.0)
    for r in (plain, damped):
        assert r.metrics['success'] and not r.metrics['spilled']
    assert plain.metrics['overshoot_m'] > 0.015            # the low mode, undamped
    assert damped.metrics['overshoot_m'] < 0.005
    assert damped.metrics['theta_max_rad'] < plain.metrics['theta_max_rad']
    # long after the stop (the last 4 s of 12) the damped glass is at rest on the goal while
    # the plain loop still swings about it
    def swing(r):
        t, x = r.trace['t'], r.trace['x']
        return float(np.ptp(x[t > t[-1] - 4.0]))
    assert swing(damped) < 0.2 * swing(plain)


def test_reference_velocity_of_the_horizons_the_mpc_gets():
    dt = 0.01
    ramp = 0.3 + 0.4 * dt * np.arange(1, 6)                  # r_i = r + ṙ iΔt
    assert np.allclose(reference_velocity(ramp, dt), 0.4)
    assert np.allclose(reference_velocity(np.full(5, 0.7), dt), 0.0)   # held (thesis's hold)
    assert reference_velocity(np.array([0.2]), dt).tolist() == [0.0]


def test_the_thesis_weights_have_no_velocity_term():
    p = load_scenario('glass', 'step').params
    assert p.mpc.q_v == 0.0
    assert MpcSettings.from_params(p, CartPendulum.from_params(p)).q_v == 0.0
