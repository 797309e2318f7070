"""Field profiles of the thesis (§1.1, §1.3.2, §1.4.2), all in velocity units [m/s].

Scalar functions use plain ``math`` (they sit in the planner's hot path);
:func:`vectorized` wraps any of them for 1-D plots over numpy arrays.

- :func:`gamma_trapezoid` — smoothed trapezoid γ(s), eq. 1.5, s ∈ [0, 1]:
  γ_min → γ_max by a half cosine over [0, s_a), γ_max over [s_a, s_a + s_c],
  back to γ_min by a half cosine over (s_a + s_c, 1].
- :func:`gamma_double_trapezoid` — two trapezoids, one per half of s (eqs. 1.25–1.27).
- :func:`beta_bump` — repulsion as the derivative of a sigmoid, eq. 1.6:
  β(x) = 4 β_max e^{-θx} / (1 + e^{-θx})², x = distance from the obstacle surface [m].
- :func:`beta_sigmoid_attract` — β_1(x) = β_max − β(x), eq. 1.28 (dressing option).
- :func:`beta_parabola` — β_2(x) = a x² for x ≤ x_max, a x_max² beyond, a = β_max / x_max²
  (eqs. 1.29–1.32).
- :func:`epsilon` — head field ε(x) = 1 / |W_ε x³| (eq. 1.11), capped at ``eps_cap`` [m/s]
  (so the commanded speed stays bounded; ``eps_cap`` also applies at x ≤ 0).
- :func:`sigma_1d` — the 1-D resultant σ = −γ + β + ε of eq. 1.20, for Fig. 1.10.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np


def gamma_trapezoid(s: float, gamma_min: float, gamma_max: float, s_a: float, s_c: float) -> float:
    """γ(s) of eq. 1.5 [m/s]; s is clamped to [0, 1]; s_d = 1 − s_a − s_c."""
    if s <= 0.0:
        return gamma_min
    if s < s_a:
        return gamma_min + (gamma_max - gamma_min) * 0.5 * (1.0 - math.cos(math.pi * s / s_a))
    s2 = s_a + s_c
    if s <= s2:
        return gamma_max
    if s >= 1.0:
        return gamma_min
    return gamma_max + (gamma_min - gamma_max) * 0.5 * (1.0 - math.cos(math.pi * (s - s2) / (1.0 - s2)))


def gamma_double_trapezoid(s: float, gamma_min: float, gamma_max: float, s_a: float, s_c: float,
                           s_d: float) -> float:
    """γ(s) of eqs. 1.25–1.27 [m/s]: one smoothed trapezoid on [0, 0.5], one on (0.5, 1].

    Requires s_a + s_c + s_d = 0.5 (checked by the parameter model)."""
    if s <= 0.0:
        return gamma_min
    if s >= 1.0:
        return gamma_min
    local = s if s <= 0.5 else s - 0.5      # eq. 1.27: γ_1 (eq. 1.25) on [0, 0.5], γ_2 (eq. 1.26) after
    if local < s_a:
        return gamma_min + (gamma_max - gamma_min) * 0.5 * (1.0 - math.cos(math.pi * local / s_a))
    if local < s_a + s_c:
        return gamma_max
    return gamma_max + (gamma_min - gamma_max) * 0.5 * (1.0 - math.cos(math.pi * min(local - s_a - s_c, s_d) / s_d))


def beta_bump(x: float, beta_max: float, theta_beta: float) -> float:
    """β(x) = 4 β_max e^{-θx} / (1 + e^{-θx})² [m/s] (eq. 1.6); β(0) = β_max, even in x."""
    e = math.exp(-theta_beta * abs(x))
    return 4.0 * beta_max * e / ((1.0 + e) * (1.0 + e))


def beta_sigmoid_attract(x: float, beta_max: float, theta_beta: float) -> float:
    """β_1(x) = β_max − β(x) [m/s] (eq. 1.28): 0 on the axis, → β_max far from it."""
    return beta_max - beta_bump(x, beta_max, theta_beta)


def beta_parabola(x: float, beta_max: float, x_max: float) -> float:
    """β_2(x) = a x² (x ≤ x_max), a x_max² beyond, a = β_max / x_max² [m/s] (eq. 1.29).

    a is not passed: a x_max² = β_max (eq. 1.31), so a = 0.2 / 0.03² = 222.22 (eq. 1.32)
    for the thesis's β_max = 0.2 m/s and x_max = ring radius − arm radius = 0.03 m."""
    x = abs(x)
    if x >= x_max:
        return beta_max
    return beta_max * (x / x_max) ** 2


def epsilon(x: float, w_eps: float, eps_cap: float) -> float:
    """ε(x) = 1 / |W_ε x³| [m/s] (eq. 1.11), x = distance from the head surface [m].

    Capped at ``eps_cap`` (also for x ≤ 0, inside the head) so the command stays finite.
    Design rule (eq. 1.19): ε at B (0.08 m from the surface) must stay below γ_min;
    with W_ε = 200000 (eq. 1.18) it is 0.0098 m/s (checked by ``FeedingParams._eps_at_goal``)."""
    if x <= 0.0:
        return eps_cap
    v = 1.0 / abs(w_eps * x * x * x)
    return eps_cap if v > eps_cap else v


def vectorized(f: Callable[..., float]) -> Callable[..., np.ndarray]:
    """``f`` applied elementwise to its first argument (for plots)."""
    def g(xs, *args):
        return np.array([f(float(x), *args) for x in np.asarray(xs, float).ravel()]).reshape(np.shape(xs))
    return g


def sigma_1d(pos: np.ndarray, a: float, b: float, obstacle: float, obstacle_radius: float,
             head_surface: float, gamma_min: float, gamma_max: float, s_a: float, s_c: float,
             beta_max: float, theta_beta: float, w_eps: float, eps_cap: float) -> dict[str, np.ndarray]:
    """The 1-D picture of Fig. 1.7–1.10 along a line A→B through the head centre.

    ``pos`` [m] are coordinates along the line (A at ``a``, B at ``b``, obstacle centre at
    ``obstacle``, head surface at ``head_surface``). Returns γ, β, ε and σ = −γ + β + ε
    (eq. 1.20), signed so that positive pushes back towards A."""
    pos = np.asarray(pos, float)
    L = abs(b - a)
    s = np.clip((L - np.abs(b - pos)) / L, 0.0, 1.0)
    gam = vectorized(gamma_trapezoid)(s, gamma_min, gamma_max, s_a, s_c)
    bet = vectorized(beta_bump)(np.maximum(np.abs(pos - obstacle) - obstacle_radius, 0.0), beta_max, theta_beta)
    eps = vectorized(epsilon)(np.abs(head_surface - pos), w_eps, eps_cap)
    return {'s': s, 'gamma': gam, 'beta': bet, 'epsilon': eps, 'sigma': -gam + bet + eps}
