"""SloshBrake: the hold of slosh_mpc - the glass decelerates to rest, never faster, against
a swinging water, and a late tick does not make it overshoot."""
import math

import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_brake import SloshBrake
from assist_mpc.glass_loop import default_force_limit

P = load_scenario('glass', 'fast').params
MODEL = CartPendulum.from_params(P)
A_SAFE = 0.25 * MODEL.g * math.tan(MODEL.theta_max)
OMEGA_P = math.sqrt(MODEL.g / MODEL.l)          # the water as a pendulum in a held glass


def brake():
    return SloshBrake(MODEL, P.dt, default_force_limit(MODEL))


def hold(s0, seconds=2.0, gaps=(0.01,), seed=0):
    """Plant (RK4, 2 ms) under the brake, ticked at intervals drawn from ``gaps`` [s]."""
    rng = np.random.default_rng(seed)
    b, s, t, F, prev, log = brake(), np.asarray(s0, float), 0.0, 0.0, None, []
    next_tick = 0.0
    while t < seconds:
        if t >= next_tick - 1e-12:
            F = b.force(s, b.dt if prev is None else t - prev)
            prev, next_tick = t, t + float(rng.choice(gaps))
        s = MODEL.rk4(s, F, 0.002, 1)
        t += 0.002
        log.append((t, *s, F))
    return np.array(log)


# a glass at 0.4-0.5 m/s with its water swinging at every phase (amplitude up to ~0.35 rad)
PHASES = [np.array([0.0, v, a * math.cos(ph), -a * OMEGA_P * math.sin(ph)])
          for v in (0.5, -0.4) for a in (0.1, 0.3) for ph in np.linspace(0, 2 * math.pi, 8, endpoint=False)]


@pytest.mark.parametrize('s0', PHASES, ids=lambda s: f'v{s[1]:+.1f}_th{s[2]:+.2f}_w{s[3]:+.1f}')
def test_the_glass_never_speeds_up_and_comes_to_rest_whatever_the_slosh(s0):
    log = hold(s0)
    speed = np.abs(log[:, 2])
    assert np.all(speed[1:] <= np.minimum.accumulate(speed)[:-1] + 1e-3)     # |v| never grows
    assert speed[-1] < 1e-3
    assert np.max(np.abs(log[:, 3])) < MODEL.theta_max
    assert np.max(np.abs(log[:, 5])) <= default_force_limit(MODEL) + 1e-9


def former_brake(s, gaps, seconds, seed=0):
    """The former hold: F = -sign(v) min(M |v| / dt, (M + m) a_safe), on jittered ticks."""
    rng = np.random.default_rng(seed)
    capped = (MODEL.M + MODEL.m) * A_SAFE
    s, t, next_tick, F, speed = np.asarray(s, float), 0.0, 0.0, 0.0, []
    while t < seconds:
        if t >= next_tick - 1e-12:
            F = -math.copysign(min(MODEL.M * abs(s[1]) / P.dt, capped), s[1])
            next_tick = t + float(rng.choice(gaps))
        s = MODEL.rk4(s, F, 0.002, 1)
        t += 0.002
        speed.append(abs(s[1]))
    return np.array(speed)


def test_the_former_force_brake_was_dragged_by_the_water():
    """What the brake fixes: (M + m) a_safe of force cannot hold a glass whose water pushes
    it with m g theta; the kinematic brake can (and needs more than that force)."""
    s0 = np.array([0.0, 0.05, 0.0, 2.6])          # slow glass, the water swinging forward
    assert np.max(former_brake(s0, (0.01,), 0.5)) > abs(s0[1]) + 0.05      # dragged faster
    log = hold(s0, 0.5)
    assert np.max(np.abs(log[:, 2])) <= abs(s0[1]) + 1e-3
    assert np.max(np.abs(log[:, 5])) > (MODEL.M + MODEL.m) * A_SAFE


def test_late_ticks_do_not_make_it_chatter():
    """The viscous approach to rest takes the previous hold as the next one: with ticks
    10-50 ms apart the glass still decelerates and stays at rest within 1.5 cm/s (the water's
    push during a hold longer than the last one); the former dead-beat brake chattered at
    3-14 cm/s."""
    gaps = (0.01, 0.02, 0.03, 0.05)
    for seed in range(5):
        log = hold([0.0, 0.3, 0.1, 0.0], 2.0, gaps=gaps, seed=seed)
        speed = np.abs(log[:, 2])
        assert np.all(speed[1:] <= np.minimum.accumulate(speed)[:-1] + 0.015)
        assert np.max(speed[-200:]) < 0.015
    old = [np.max(former_brake([0.0, 0.3, 0.1, 0.0], gaps, 2.0, seed)[-200:]) for seed in range(5)]
    assert min(old) > 0.025


def test_the_slosh_is_pumped_less_than_by_a_constant_deceleration():
    """Braking hard only where it takes energy out of the water (energy E = 1/2 w^2 +
    1/2 (g/l) theta^2 of the water in a held glass) leaves less slosh than decelerating at
    a_safe throughout, over the swing's phases."""
    def energy(s):
        return 0.5 * s[3] ** 2 + 0.5 * OMEGA_P ** 2 * s[2] ** 2

    class Constant(SloshBrake):
        def acceleration(self, s, hold_s):
            v = float(s[1])
            return 0.0 if v == 0 else -math.copysign(min(self.a_safe, abs(v) / (2 * max(self.dt, hold_s))), v)

    gated, constant = [], []
    for s0 in PHASES:
        gated.append(energy(hold(s0, 1.5)[-1, 1:5]))
        b, s, F = Constant(MODEL, P.dt, default_force_limit(MODEL)), np.array(s0), 0.0
        for k in range(750):
            if k % 5 == 0:
                F = b.force(s, P.dt)
            s = MODEL.rk4(s, F, 0.002, 1)
        constant.append(energy(s))
    assert np.mean(gated) < 0.8 * np.mean(constant)
    assert np.max(gated) < 0.5 * OMEGA_P ** 2 * (0.6 * MODEL.theta_max) ** 2    # swing < 0.6 theta_max


def test_nonfinite_estimate_and_bad_arguments():
    b = brake()
    assert b.force([0.0, math.nan, 0.0, 0.0]) == 0.0
    assert b.force([0.0, 0.0, 0.0]) == 0.0
    assert b.force([0.0, 0.0, 0.0, 0.0]) == pytest.approx(0.0, abs=1e-12)   # at rest, calm water
    with pytest.raises(ValueError):
        SloshBrake(MODEL, 0.0, 1.0)
