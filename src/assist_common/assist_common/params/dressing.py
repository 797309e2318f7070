"""Dressing (thesis §1.4): pull a sleeve ring along a bent, moving arm."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from .base import (Measurement, NonNegFloat, PositiveFloat, RateHz, RobotPlacement, SpeedBand, Strict,
                   TaskCommon, Vec3)


class Arm(Strict):
    """Arm axis ABCD: forearm A->B, elbow arc B->C, upper arm C->D (shoulder D).

    ``tip`` is A at t = 0; the arm lies in the x-z plane, forearm along +x, the
    upper arm bent up by ``elbow_angle_deg`` (alpha). The whole arm rotates about
    the shoulder D, around +y, by xi(t) = shoulder_amplitude_deg * sin(shoulder_rate * t)
    (eq. 1.38; shoulder_rate is the thesis's a, rad/s).
    """

    tip: Vec3
    elbow_angle_deg: Annotated[float, Field(ge=0.0, lt=180.0, allow_inf_nan=False)]
    shoulder_rate: NonNegFloat
    shoulder_amplitude_deg: Annotated[float, Field(ge=0.0, le=90.0, allow_inf_nan=False)]
    forearm_length: PositiveFloat
    upper_arm_length: PositiveFloat
    elbow_arc_radius: PositiveFloat
    radius: PositiveFloat


class Ring(Strict):
    radius: PositiveFloat
    start_offset: Vec3


class DressingPlanner(SpeedBand):
    """Double smoothed trapezoid gamma (eqs. 1.25-1.27) and beta towards the axis."""

    s_a: Annotated[float, Field(gt=0.0, lt=0.5, allow_inf_nan=False)]
    s_c: Annotated[float, Field(ge=0.0, lt=0.5, allow_inf_nan=False)]
    s_d: Annotated[float, Field(gt=0.0, lt=0.5, allow_inf_nan=False)]
    beta_profile: Literal['parabola', 'sigmoid']
    beta_max: PositiveFloat
    theta_beta: PositiveFloat
    rate_hz: RateHz
    input_timeout_s: PositiveFloat
    predict_obstacles: bool = Field(True, description=(
        'use the arm axis predicted to the tick time from its stamp with its velocity'))
    filter_person: bool = Field(True, description=(
        'filter the measured axis points with their velocities (assist_estimator.person_state); '
        'false: the newest sample as is, without a velocity (the thesis)'))
    person_accel_psd: Annotated[float, Field(gt=0.0, le=1000.0, allow_inf_nan=False, description=(
        'q [m^2/s^3], spectral density of the person points\' acceleration in the filter'))] = 0.1
    person_speed_prior_mps: Annotated[float, Field(gt=0.0, le=10.0, allow_inf_nan=False, description=(
        'v0 [m/s], the prior std of the arm\'s tip speed when the filter starts (points nearer the '
        'shoulder in proportion)'))] = 2.0
    rigid_arm: bool = Field(True, description=(
        'with filter_person, the axis points\' velocities as the rotation about the shoulder that fits '
        'them all (a bent arm held in shape), while that rotation explains them (a chi-square test); '
        'false: each point\'s own'))
    feed_forward_arm: bool = Field(True, description='add the arm\'s velocity at T to the ring\'s velocity')
    axis_gain: Annotated[float, Field(ge=0.0, le=100.0, allow_inf_nan=False, description=(
        'k [1/s] of a linear pull k (T - X) towards the axis on top of beta; 0: beta alone'))] = 15.0
    end_margin_sigma: Annotated[float, Field(ge=0.0, le=10.0, allow_inf_nan=False, description=(
        'the task ends when the ring has passed the shoulder by this many standard deviations of '
        'the estimated shoulder (capped at half the equilibrium overshoot); 0: when s reaches 1'))] = 2.0
    confidence_sigma: Annotated[float, Field(ge=0.0, le=10.0, allow_inf_nan=False, description=(
        'k: the ring corrects towards the estimated axis only beyond k standard deviations of its '
        'estimate at T, and feeds forward the arm\'s velocity less k of its standard deviations; '
        '0: the estimate as if exact'))] = 0.0

    @model_validator(mode='after')
    def _design_rules(self) -> 'DressingPlanner':
        total = self.s_a + self.s_c + self.s_d
        if abs(total - 0.5) > 1e-9:
            raise ValueError(f's_a + s_c + s_d must be 0.5 (one trapezoid per half), got {total}')
        return self


#: The planner overrides that make the thesis's loop exactly: the newest measured axis as is,
#: the ring pulled by γ and β only, done when s reaches 1.
THESIS_LOOP = {'planner.predict_obstacles': False, 'planner.filter_person': False,
               'planner.feed_forward_arm': False, 'planner.axis_gain': 0.0, 'planner.end_margin_sigma': 0.0,
               'planner.confidence_sigma': 0.0}


class DressingParams(TaskCommon):
    arm: Arm
    ring: Ring
    planner: DressingPlanner
    measurement: Measurement
    robot: RobotPlacement

    @model_validator(mode='after')
    def _ring_fits(self) -> 'DressingParams':
        if self.ring.radius <= self.arm.radius:
            raise ValueError(f'ring.radius ({self.ring.radius}) must exceed arm.radius ({self.arm.radius})')
        return self
