"""Glass model: matrices against the derivation, the properties §2.2.1 states, the plant."""
import math

import numpy as np
import pytest
from scipy.linalg import expm

from assist_common.params.registry import load_scenario
from assist_mpc.cart_pendulum import (CartPendulum, check_sample_time, damping_from_zeta,
                                      max_sample_time, theta_max_from_geometry)


@pytest.fixture
def model():
    return CartPendulum.from_params(load_scenario('glass', 'step').params)


def test_thesis_constants():
    assert damping_from_zeta(0.005, 0.5, 0.13) == pytest.approx(0.005646, abs=1e-6)
    assert theta_max_from_geometry(0.15, 0.13, 0.07) == pytest.approx(0.5191, abs=1e-4)


def test_linear_matrices_are_the_jacobian_of_the_nonlinear_model(model):
    A, B, C, D = model.linear()
    eps = 1e-6
    J = np.zeros((4, 4))
    for j in range(4):
        d = np.zeros(4)
        d[j] = eps
        J[:, j] = (model.f(d, 0.0) - model.f(-d, 0.0)) / (2 * eps)
    Jb = (model.f(np.zeros(4), eps) - model.f(np.zeros(4), -eps)) / (2 * eps)
    assert np.allclose(A, J, atol=1e-6)
    assert np.allclose(B[:, 0], Jb, atol=1e-6)
    m, M, l, c, g = model.m, model.M, model.l, model.c, model.g
    # hand derivation (eqs. 2.50, 2.51): B[3] is -1/(M l) (2.54 prints +)
    assert A[1, 2] == pytest.approx(m * g / M) and A[3, 2] == pytest.approx(-(M + m) * g / (M * l))
    assert A[1, 3] == pytest.approx(c / (M * l)) and A[3, 3] == pytest.approx(-c * (M + m) / (M * m * l**2))
    assert B[1, 0] == pytest.approx(1 / M) and B[3, 0] == pytest.approx(-1 / (M * l))
    assert C.tolist() == [[1, 0, 0, 0], [0, 0, 1, 0]] and not D.any()


def test_controllable_observable_two_eigenvalues_on_the_imaginary_axis(model):
    A, B, C, _ = model.linear()
    ctrb = np.hstack([np.linalg.matrix_power(A, i) @ B for i in range(4)])
    obsv = np.vstack([C @ np.linalg.matrix_power(A, i) for i in range(4)])
    assert np.linalg.matrix_rank(ctrb) == 4
    assert np.linalg.matrix_rank(obsv) == 4
    ev = np.linalg.eigvals(A)
    on_axis = np.abs(ev.real) < 1e-9
    assert on_axis.sum() == 2                      # the double pole of the cart position
    assert np.all(ev[~on_axis].real < 0)           # damped slosh pair
    undamped = CartPendulum(model.m, model.M, model.l, 0.0, model.theta_max)
    assert np.all(np.abs(np.linalg.eigvals(undamped.linear()[0]).real) < 1e-9)


def test_zoh_discretisation_matches_matrix_exponential(model):
    dt = 0.01
    Ad, Bd, _, _ = model.discrete(dt)
    A, B, _, _ = model.linear()
    big = np.zeros((5, 5))
    big[:4, :4], big[:4, 4:] = A, B
    E = expm(big * dt)
    assert np.allclose(Ad, E[:4, :4]) and np.allclose(Bd, E[:4, 4:])


def test_sample_time_at_the_aliasing_limit_is_refused(model):
    limit = max_sample_time(model)
    assert limit == pytest.approx(math.pi / model.natural_frequency, rel=1e-2)  # omega_d ~ omega_n
    check_sample_time(model, 0.01)
    with pytest.raises(ValueError, match='alias'):
        check_sample_time(model, limit * 1.01)


def test_nonlinear_plant_conserves_energy_without_damping_and_force():
    mdl = CartPendulum(0.5, 0.25, 0.13, 0.0, 0.5191)
    def energy(s):
        x, v, th, w = s
        return (0.5 * (mdl.M + mdl.m) * v**2 + mdl.m * mdl.l * v * w * math.cos(th)
                + 0.5 * mdl.m * mdl.l**2 * w**2 - mdl.m * mdl.g * mdl.l * math.cos(th))
    s = np.array([0.0, 0.1, 0.4, 0.0])
    e0 = energy(s)
    for _ in range(200):
        s = mdl.rk4(s, 0.0, 0.01, 4)
    assert energy(s) == pytest.approx(e0, abs=1e-6)
    # the linear model agrees with the nonlinear one for small angles
    lin = mdl.discrete(0.01)
    s_nl = mdl.rk4(np.array([0, 0, 0.01, 0]), 0.05, 0.01, 10)
    s_l = lin[0] @ np.array([0, 0, 0.01, 0]) + lin[1][:, 0] * 0.05
    assert np.allclose(s_nl, s_l, atol=1e-5)


def test_params_refuse_an_aliasing_sample_time():
    from assist_common.params.registry import ParamError
    with pytest.raises(ParamError, match='pi/omega_d'):
        load_scenario('glass', 'step', {'dt': 0.25})
