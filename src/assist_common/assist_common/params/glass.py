"""Glass of water (thesis §2.2): follow the user's hand without spilling."""
from __future__ import annotations

import math
from typing import Annotated, Literal, Optional

from pydantic import Field, model_validator

from .base import NonNegFloat, PositiveFloat, RobotPlacement, Strict, TaskCommon, Vec3


class Glass(Strict):
    """Cart-pendulum model of the glass (eqs. 2.23-2.28). ``damping_c: null``
    means the formula c = 2*zeta*m*sqrt(g*l) (thesis-notes)."""

    water_mass: PositiveFloat
    glass_mass: PositiveFloat
    pendulum_length: PositiveFloat
    height: PositiveFloat
    diameter: PositiveFloat
    zeta: NonNegFloat
    damping_c: Optional[NonNegFloat]
    start: Vec3

    @model_validator(mode='after')
    def _water_below_rim(self) -> 'Glass':
        if self.pendulum_length >= self.height:
            raise ValueError('glass.pendulum_length (water column) must be below glass.height')
        return self


class Reference(Strict):
    """The user's hand reference along x: a step, or a smooth move of ``duration_s``."""

    kind: Literal['step', 'smooth']
    x_final_m: Annotated[float, Field(ge=-5.0, le=5.0, allow_inf_nan=False)]
    duration_s: PositiveFloat
    rate_hz: Annotated[float, Field(gt=0.0, le=1000.0, allow_inf_nan=False)]
    hold_s: NonNegFloat


class Mpc(Strict):
    """Tracking MPC (eqs. 2.55-2.62). ``theta_max: null`` = atan((h - l)/(D/2)).

    ``limits``: ``thesis`` tracks the hand's reference as it comes (the soft |ẋ|, |θ| limits
    only); ``fill_level`` slows it to what the glass may follow (acceleration
    min(``spill_margin``·g·tan θ_max, ``overshoot_m``/(T_s/2)²), speed 0.9 v_max;
    :mod:`assist_mpc.spill_limits`) and says at the start when the move cannot fit the time
    limit that way (``infeasible``).

    ``q_v`` weighs the glass's velocity error against the reference's rate, Q_v (ẋ_i − ṙ_i)²
    beside Q_x (x_i − r_i)² (0 = the thesis's Q = diag(Q_x, Q_θ)): it damps the closed loop's
    low mode (about 1 Hz, 2 cm at the thesis's weights) that a braking reference excites."""

    horizon: Annotated[int, Field(ge=1, le=500)]
    control_horizon: Annotated[int, Field(ge=1, le=500)]
    q_x: NonNegFloat
    q_theta: NonNegFloat
    q_v: NonNegFloat
    r: NonNegFloat
    s: NonNegFloat
    v_max: PositiveFloat
    theta_max: Optional[PositiveFloat]
    u_max: Optional[PositiveFloat]
    du_max: Optional[PositiveFloat]
    slack_weight: PositiveFloat
    reference_mode: Literal['hold', 'predicted']
    input_timeout_s: PositiveFloat
    limits: Literal['thesis', 'fill_level']
    spill_margin: Annotated[float, Field(gt=0.0, lt=1.0, allow_inf_nan=False)]
    overshoot_m: PositiveFloat

    @model_validator(mode='after')
    def _horizons(self) -> 'Mpc':
        if self.control_horizon > self.horizon:
            raise ValueError(f'mpc.control_horizon ({self.control_horizon}) must not exceed '
                             f'mpc.horizon ({self.horizon})')
        return self


class GlassParams(TaskCommon):
    glass: Glass
    reference: Reference
    mpc: Mpc
    plant_substeps: Annotated[int, Field(ge=1, le=1000)]
    robot: RobotPlacement

    @model_validator(mode='after')
    def _sample_time_resolves_slosh(self) -> 'GlassParams':
        # Slosh mode of eq. 2.54: lambda^2 + a lambda + b = 0, b = (M+m) g/(M l),
        # a = c (M+m)/(M m l^2). At dt >= pi/omega_d the sampled mode aliases and the ZOH
        # model loses controllability: the MPC cannot see or damp the slosh.
        g = self.glass
        m, M, l = g.water_mass, g.glass_mass, g.pendulum_length
        c = g.damping_c if g.damping_c is not None else 2 * g.zeta * m * math.sqrt(9.81 * l)
        b = (M + m) * 9.81 / (M * l)
        a = c * (M + m) / (M * m * l * l)
        wd2 = b - a * a / 4
        if wd2 > 0 and self.dt >= math.pi / math.sqrt(wd2) * 0.999:
            raise ValueError(f'dt = {self.dt} s is not below pi/omega_d = '
                             f'{math.pi / math.sqrt(wd2):.4f} s (slosh period '
                             f'{2 * math.pi / math.sqrt(wd2):.3f} s): the sampled model aliases')
        return self
