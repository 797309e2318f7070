"""Field profiles against hand-computed values (thesis eqs. 1.5, 1.6, 1.11, 1.25–1.29)."""
import math

import numpy as np
import pytest

from assist_planner.profiles import (beta_bump, beta_parabola, beta_sigmoid_attract, epsilon,
                                     gamma_double_trapezoid, gamma_trapezoid, sigma_1d, vectorized)


def test_gamma_trapezoid_ends_plateau_and_midpoints():
    g = lambda s: gamma_trapezoid(s, 0.02, 0.1, 0.25, 0.5)
    assert g(0.0) == 0.02 and g(1.0) == pytest.approx(0.02)
    assert g(0.5) == 0.1 and g(0.25) == 0.1 and g(0.75) == 0.1
    assert g(0.125) == pytest.approx(0.06)            # half way up the cosine
    assert g(0.875) == pytest.approx(0.06)
    assert g(-0.3) == 0.02 and g(1.7) == 0.02


def test_gamma_trapezoid_is_continuous():
    s = np.linspace(0, 1, 20001)
    g = vectorized(gamma_trapezoid)(s, 0.02, 0.1, 0.25, 0.5)
    assert np.max(np.abs(np.diff(g))) < 1e-4


def test_double_trapezoid_slows_at_the_elbow():
    g = lambda s: gamma_double_trapezoid(s, 0.01, 0.1, 0.05, 0.4, 0.05)
    assert g(0.0) == 0.01 and g(0.5) == pytest.approx(0.01) and g(1.0) == 0.01
    assert g(0.25) == 0.1 and g(0.75) == 0.1
    assert g(0.025) == pytest.approx(0.055) and g(0.525) == pytest.approx(0.055)
    s = np.linspace(0, 1, 20001)
    assert np.max(np.abs(np.diff(vectorized(gamma_double_trapezoid)(s, 0.01, 0.1, 0.05, 0.4, 0.05)))) < 1e-3


def test_beta_bump_eq_1_6():
    assert beta_bump(0.0, 0.2, 44) == pytest.approx(0.2)
    e = math.exp(-44 * 0.03)
    assert beta_bump(0.03, 0.2, 44) == pytest.approx(0.8 * e / (1 + e) ** 2)
    assert beta_bump(0.03, 0.2, 44) == pytest.approx(0.1331, abs=1e-4)
    assert beta_bump(0.5, 0.2, 44) < 1e-8


def test_dressing_betas():
    a = 0.2 / 0.03 ** 2
    assert a == pytest.approx(222.22, abs=0.01)
    assert beta_parabola(0.0, 0.2, 0.03) == 0.0
    assert beta_parabola(0.015, 0.2, 0.03) == pytest.approx(a * 0.015 ** 2)
    assert beta_parabola(0.05, 0.2, 0.03) == pytest.approx(0.2)
    assert beta_sigmoid_attract(0.0, 0.2, 220) == pytest.approx(0.0)
    assert beta_sigmoid_attract(0.05, 0.2, 220) == pytest.approx(0.2, abs=1e-3)


def test_epsilon_eq_1_11_and_cap():
    assert epsilon(0.08, 200000, 1.0) == pytest.approx(0.0098, abs=1e-4)
    assert epsilon(0.08, 200000, 1.0) == pytest.approx(1 / (200000 * 0.08 ** 3))
    assert epsilon(0.001, 200000, 1.0) == 1.0
    assert epsilon(-0.01, 200000, 1.0) == 1.0


def test_sigma_sign_convention():
    pos = np.linspace(0.7, 0.1, 200)                 # along y from A towards the head
    out = sigma_1d(pos, 0.7, 0.18, 0.45, 0.075, 0.1, 0.02, 0.1, 0.25, 0.5, 0.2, 44, 200000, 1.0)
    assert out['sigma'][0] < 0                        # attractive near A
    near_obstacle = np.argmin(np.abs(pos - 0.53))
    assert out['beta'][near_obstacle] == pytest.approx(0.2, abs=0.01)
    assert out['epsilon'][-1] == 1.0                  # at the head surface: cap
