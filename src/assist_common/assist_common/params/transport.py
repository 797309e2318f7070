"""Box co-transport (thesis §2.1): the arm imitates the user's hand across a box."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from .base import NonNegFloat, PositiveFloat, RateHz, RobotPlacement, Strict, TaskCommon, Vec3


class Partner(Strict):
    """Who carries the other end of the box (:mod:`human_sim.box_partner`).

    ``scripted``: the hand follows its path whatever the robot does (the thesis's person).
    ``coupled``: the box couples the two hands; the partner feels the box pull when the
    robot's end is more than ``feel_m`` from where their hand expects it (end-effector vs
    hand + o), and ``reaction_s`` later slows at ``decel_mps2`` to rest, walking on (at the
    same rate back to ``speed``) once the pull is below ``feel_m`` again.
    """

    model: Literal['scripted', 'coupled']
    feel_m: PositiveFloat
    reaction_s: NonNegFloat
    decel_mps2: PositiveFloat


class HandPath(Strict):
    """Hand path of §2.1.1: straight legs at constant speed, from ``start``.

    ``legs`` are displacement vectors (m) travelled one after the other at
    ``speed`` (m/s). Measured samples come every 1/``sample_rate_hz`` s with white
    noise ``noise_std_m`` on position and (m/s) on velocity (eq. 2.22); no sample
    is published during the dropout (``dropout_samples`` samples from ``dropout_start_s``).
    """

    start: Vec3
    legs: Annotated[list[Vec3], Field(min_length=1)]
    speed: PositiveFloat
    sample_rate_hz: Annotated[float, Field(gt=0.0, le=1000.0, allow_inf_nan=False)]
    noise_std_m: NonNegFloat
    dropout_start_s: NonNegFloat
    dropout_samples: Annotated[int, Field(ge=0)]
    size: PositiveFloat
    partner: Partner


class Box(Strict):
    size: PositiveFloat
    offset: Vec3


class KalmanParams(Strict):
    """Constant-velocity Kalman filter: Q = q*I per ``q_ref_dt_s`` of time, R = r*I, P0 = p0*I.

    ``measure``: ``position_velocity`` (H = I, eq. 2.17) or ``position`` (H = [I 0]).
    A sample whose Mahalanobis distance exceeds ``gate_sigma`` is rejected (no gate when
    r = 0: the measurement is then declared exact); after ``max_consecutive_rejections``
    gated samples in a row the track restarts from the measurement. With no accepted
    sample for ``lost_after_s`` the track is lost.
    """

    q: NonNegFloat
    r: NonNegFloat
    p0: NonNegFloat
    measure: Literal['position_velocity', 'position']
    gate_sigma: PositiveFloat
    lost_after_s: PositiveFloat
    q_ref_dt_s: PositiveFloat
    max_consecutive_rejections: Annotated[int, Field(ge=1, le=1000)]


class Blind(Strict):
    """What the robot does while the hand is not measured (kalman mode;
    :mod:`assist_estimator.blind_motion`). ``constant_velocity`` (the thesis, eq. 2.16):
    the prediction is followed for as long as the track lasts. ``bounded``: once no sample has
    arrived for ``after_s``, the prediction is followed for at most ``travel_m`` of box travel,
    then the box decelerates at ``decel_mps2`` to rest and holds until the hand is measured
    again (then the resume ramp)."""

    model: Literal['constant_velocity', 'bounded']
    after_s: PositiveFloat
    travel_m: NonNegFloat
    decel_mps2: PositiveFloat


class Imitation(Strict):
    """End-effector = hand (+ offset) by direct imitation (eqs. 2.1-2.4) or the filter
    (eqs. 2.15-2.16), at ``rate_hz``; holds when its input is older than
    ``input_timeout_s``. Scoring: the box is placed when the end-effector's mean over
    ``settle_s`` is within ``tolerance_final_m`` of the final hand + offset; the run fails
    if the error ever exceeds ``tolerance_max_m`` (half the box side by default)."""

    mode: Literal['direct', 'kalman']
    rate_hz: RateHz
    input_timeout_s: PositiveFloat
    settle_s: PositiveFloat
    tolerance_final_m: PositiveFloat
    tolerance_max_m: PositiveFloat
    blind: Blind


class TransportParams(TaskCommon):
    hand: HandPath
    box: Box
    kf: KalmanParams
    imitation: Imitation
    robot: RobotPlacement

    @model_validator(mode='after')
    def _dropout_inside_path(self) -> 'TransportParams':
        length = sum(sum(c * c for c in leg) ** 0.5 for leg in self.hand.legs)
        duration = length / self.hand.speed
        end = self.hand.dropout_start_s + self.hand.dropout_samples / self.hand.sample_rate_hz
        if self.hand.dropout_samples and end > duration:
            raise ValueError(f'hand.dropout_samples: the dropout ends at {end:.2f} s, after the '
                             f'path ends at {duration:.2f} s')
        return self
