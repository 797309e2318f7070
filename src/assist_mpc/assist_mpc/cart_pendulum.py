"""Cart–pendulum model of a glass of water (thesis §2.2.1).

State s = [x, ẋ, θ, θ̇] (eq. 2.63; m, m/s, rad, rad/s; the plant starts at rest, s_0 = 0 of
eq. 2.68, in ``glass_sim.simulate`` and ``glass_plant.GlassPlant``), input F (N, horizontal force on the
glass). The water's free surface is a pendulum of mass m and length l hanging in a
cart (the glass) of mass M; θ is its angle from the vertical, and water spills
when |θ| > θ_max = atan((h - l) / (D/2)) (eq. 2.29).

Nonlinear equations of motion (Lagrange, eqs. 2.44–2.45):

    (M + m) ẍ + m l θ̈ cos θ − m l θ̇² sin θ = F                   eq. 2.44 (= eq. 2.41)
    m l² θ̈ + m l ẍ cos θ + c θ̇ + m g l sin θ = 0                  eq. 2.45 (= eq. 2.43)

(The thesis prints an extra term ``− m l ẋ sin θ`` in 2.45. In the Lagrangian
derivation the two ``m l ẋ θ̇ sin θ`` terms cancel, and the printed term is not
a torque dimensionally, so it is left out here.)

Linearised about θ = 0 (eq. 2.54; rows: eq. 2.52, eq. 2.50, eq. 2.53, eq. 2.51), ṡ = A s + B F with

    A = [[0, 1, 0, 0],
         [0, 0, m g / M, c / (M l)],
         [0, 0, 0, 1],
         [0, 0, −(M + m) g / (M l), −c (M + m) / (M m l²)]]
    B = [0, 1/M, 0, −1/(M l)]ᵀ,   C = [[1,0,0,0],[0,0,1,0]],   D = 0.
    (the MPC's A, B, C, D: eq. 2.64, eq. 2.65, eq. 2.66, eq. 2.67; y = C s = [x, θ], eq. 2.56, eq. 2.69)

Note the sign of B[3]: eq. 2.51 derives −1/(M l) (pushing the glass forward
swings the water back), eq. 2.54 prints +1/(M l); −1/(M l) is what the
nonlinear model linearises to (checked in the tests).

Damping: c = 2 ζ m √(g l) (eq. 2.42) = 0.00565 N·m·s/rad for the thesis glass;
the thesis prints 0.57. ``damping_c`` overrides the formula.

Thesis values, from config/tasks/glass.yaml through :meth:`CartPendulum.from_params`:
``glass.height`` h_g = 0.15 m (eq. 2.23), ``glass.diameter`` D_g = 0.07 m (eq. 2.24),
``glass.pendulum_length`` l = 0.13 m (eq. 2.25), ``glass.water_mass`` m = 0.5 kg
(eq. 2.26, ρ l π (D/2)², not the printed D²/2), ``glass.glass_mass`` M = 0.25 kg (eq. 2.27),
``glass.zeta`` ζ = 0.005 (eq. 2.28).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import cont2discrete

G = 9.81  # m/s²


def damping_from_zeta(zeta: float, m: float, l: float, g: float = G) -> float:
    """c = 2 ζ m √(g l) [N·m·s/rad] (eq. 2.42)."""
    return 2.0 * zeta * m * math.sqrt(g * l)


def theta_max_from_geometry(height: float, pendulum_length: float, diameter: float) -> float:
    """θ_max = atan((h − l) / (D/2)) [rad] (eq. 2.29)."""
    return math.atan((height - pendulum_length) / (0.5 * diameter))


@dataclass(frozen=True)
class CartPendulum:
    """Parameters of the glass model: masses (kg), length (m), damping (N·m·s/rad)."""

    m: float          # water (pendulum) mass
    M: float          # glass (cart) mass
    l: float          # water column / pendulum length
    c: float          # angular damping
    theta_max: float  # rad, spill angle
    g: float = G

    @classmethod
    def from_params(cls, p) -> 'CartPendulum':
        """From :class:`assist_common.params.glass.GlassParams`."""
        gl = p.glass
        c = gl.damping_c if gl.damping_c is not None else damping_from_zeta(
            gl.zeta, gl.water_mass, gl.pendulum_length)
        th = p.mpc.theta_max if p.mpc.theta_max is not None else theta_max_from_geometry(
            gl.height, gl.pendulum_length, gl.diameter)
        return cls(gl.water_mass, gl.glass_mass, gl.pendulum_length, c, th)

    # ---- continuous-time ---------------------------------------------------------------
    @property
    def natural_frequency(self) -> float:
        """ω_n = √((M + m) g / (M l)) [rad/s], the slosh mode of the linear model."""
        return math.sqrt((self.M + self.m) * self.g / (self.M * self.l))

    def linear(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of eq. 2.54 (with B[3] = −1/(M l), see the module doc); the MPC model's
        eq. 2.64, eq. 2.65, eq. 2.66, eq. 2.67."""
        m, M, l, c, g = self.m, self.M, self.l, self.c, self.g
        A = np.array([[0.0, 1.0, 0.0, 0.0],
                      [0.0, 0.0, m * g / M, c / (M * l)],
                      [0.0, 0.0, 0.0, 1.0],
                      [0.0, 0.0, -(M + m) * g / (M * l), -c * (M + m) / (M * m * l * l)]])
        B = np.array([[0.0], [1.0 / M], [0.0], [-1.0 / (M * l)]])
        C = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
        D = np.zeros((2, 1))
        return A, B, C, D

    def discrete(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Zero-order-hold discretisation at sample time ``dt`` [s] (scipy cont2discrete):
        the prediction model s(k+1) = A_d s(k) + B_d u(k), y = C s + D u (eq. 2.55, eq. 2.56)."""
        Ad, Bd, Cd, Dd, _ = cont2discrete(self.linear(), dt, method='zoh')
        return Ad, Bd, Cd, Dd

    def accelerations(self, x: float, v: float, th: float, w: float, F: float) -> tuple[float, float]:
        """(ẍ, θ̈) of the nonlinear model (eq. 2.44, eq. 2.45), solving the 2×2 mass matrix."""
        m, M, l, c, g = self.m, self.M, self.l, self.c, self.g
        ct, st = math.cos(th), math.sin(th)
        a11, a12, a22 = M + m, m * l * ct, m * l * l
        b1 = F + m * l * w * w * st
        b2 = -c * w - m * g * l * st
        det = a11 * a22 - a12 * a12          # = m l² (M + m sin²θ) > 0
        return (b1 * a22 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det

    def f(self, s: np.ndarray, F: float) -> np.ndarray:
        """ṡ of the nonlinear model."""
        xdd, thdd = self.accelerations(s[0], s[1], s[2], s[3], F)
        return np.array([s[1], xdd, s[3], thdd])

    def rk4(self, s: np.ndarray, F: float, dt: float, substeps: int = 1) -> np.ndarray:
        """Integrate the nonlinear model over ``dt`` [s] with F held, ``substeps`` RK4 steps."""
        x, v, th, w = (float(q) for q in s)
        h = dt / substeps
        acc = self.accelerations
        for _ in range(substeps):
            a1, b1 = acc(x, v, th, w, F)
            k1 = (v, a1, w, b1)
            a2, b2 = acc(x + .5 * h * k1[0], v + .5 * h * k1[1], th + .5 * h * k1[2], w + .5 * h * k1[3], F)
            k2 = (v + .5 * h * k1[1], a2, w + .5 * h * k1[3], b2)
            a3, b3 = acc(x + .5 * h * k2[0], v + .5 * h * k2[1], th + .5 * h * k2[2], w + .5 * h * k2[3], F)
            k3 = (v + .5 * h * k2[1], a3, w + .5 * h * k2[3], b3)
            a4, b4 = acc(x + h * k3[0], v + h * k3[1], th + h * k3[2], w + h * k3[3], F)
            k4 = (v + h * k3[1], a4, w + h * k3[3], b4)
            x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            th += h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
            w += h / 6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
        return np.array([x, v, th, w])


def max_sample_time(model: CartPendulum) -> float:
    """Largest usable MPC sample time [s]: below π/ω_d, the sampled slosh mode aliases and
    the ZOH model loses controllability (pathological sampling)."""
    A, *_ = model.linear()
    wd = float(np.max(np.abs(np.linalg.eigvals(A).imag)))
    return math.pi / wd if wd > 0 else math.inf


def check_sample_time(model: CartPendulum, dt: float) -> None:
    """Raise ValueError if ``dt`` makes the discretised model unusable: at/above the
    aliasing limit π/ω_d, eigenvalues outside the unit circle, or rank-deficient
    controllability of (A_d, B_d)."""
    limit = max_sample_time(model)
    if dt >= limit * 0.999:
        raise ValueError(f'dt = {dt} s is at or above pi/omega_d = {limit:.4f} s: the sampled '
                         'slosh mode aliases and the MPC cannot see or control it')
    Ad, Bd, _, _ = model.discrete(dt)
    rho = float(np.max(np.abs(np.linalg.eigvals(Ad))))
    if rho > 1.0 + 1e-9:
        raise ValueError(f'dt = {dt} s: discretised model has spectral radius {rho:.6f} > 1')
    ctrb = np.hstack([np.linalg.matrix_power(Ad, i) @ Bd for i in range(4)])
    if np.linalg.matrix_rank(ctrb, tol=1e-9 * max(1.0, np.abs(ctrb).max())) < 4:
        raise ValueError(f'dt = {dt} s: discretised model is not controllable')
