"""Feeding (thesis §1.3): bring food from A on the table to B in front of the mouth."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from .base import (Finite, Measurement, NonNegFloat, PositiveFloat, RateHz, RobotPlacement, SpeedBand,
                   Sphere, Strict, TaskCommon, Vec3)


class HandMotion(Strict):
    """Hand motion, eq. 1.23: C(t) = center + [0, 0, amplitude*sin(frequency*t)].

    ``kind: static`` ignores amplitude and frequency. ``frequency`` is the
    thesis's f in rad/s.
    """

    kind: Literal['static', 'sine_z']
    amplitude_m: NonNegFloat
    frequency: NonNegFloat


class Hand(Strict):
    center: Vec3
    radius: PositiveFloat
    motion: HandMotion


class Torso(Strict):
    """Vertical cylinder: axis through ``base_center`` along +z."""

    base_center: Vec3
    radius: PositiveFloat
    length: PositiveFloat


class FeedingHuman(Strict):
    head: Sphere
    torso: Torso
    right_hand: Hand
    left_hand: Hand
    measurement: Measurement


class FeedingPath(Strict):
    """A: start (food on the table); B: goal 8 cm in front of the mouth."""

    start: Vec3
    goal: Vec3
    tolerance_m: PositiveFloat


class FeedingPlanner(SpeedBand):
    """Field parameters (§1.3.2) and the escape loop (eqs. 1.9-1.10)."""

    s_a: Annotated[float, Field(gt=0.0, lt=1.0, allow_inf_nan=False)]
    s_c: Annotated[float, Field(ge=0.0, lt=1.0, allow_inf_nan=False)]
    beta_max: PositiveFloat
    theta_beta: PositiveFloat
    w_eps: PositiveFloat
    escape_k: Annotated[int, Field(ge=1, le=1000)]
    escape_r: PositiveFloat
    escape_gain: PositiveFloat
    escape_ref_dt: Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False,
                                          description='s; the k iterations last k*escape_ref_dt at any dt')]
    escape_max_s: PositiveFloat
    eps_cap: Annotated[float, Field(gt=0.0, le=100.0, allow_inf_nan=False,
                                    description='m/s; epsilon is capped here (must exceed gamma_max + 2 beta_max)')]
    head_step_fraction: Annotated[float, Field(gt=0.0, lt=1.0, allow_inf_nan=False,
                                               description='one step moves at most this fraction of the head clearance')]
    rate_hz: RateHz
    input_timeout_s: PositiveFloat
    use_tracker: bool
    predict_obstacles: bool = Field(True, description=(
        'use each obstacle (hands, head) predicted to the tick time from its stamp and velocity'))
    detour: bool = Field(False, description=(
        'ours: follow a path around the hands and the head when the straight one is blocked, '
        'a floor on progress, and hold at a blocked goal (false: the thesis\'s field alone)'))
    keepout_margin_m: Annotated[float, Field(0.05, ge=0.0, le=0.5, allow_inf_nan=False, description=(
        'm; the detour keeps this far beyond the hands\' and the head\'s radii'))]
    detour_replan_s: Annotated[float, Field(0.1, gt=0.0, le=5.0, allow_inf_nan=False, description=(
        's; the detour path is planned again at least this often'))]
    detour_hysteresis: Annotated[float, Field(0.1, ge=0.0, le=10.0, allow_inf_nan=False, description=(
        'with the detour, a re-planned path replaces the one being followed only when that one '
        'meets a keep-out or is longer than (1 + this) times the new one (0: always the newest)'))]
    block_release_m: Annotated[float, Field(0.006, ge=0.0, le=0.2, allow_inf_nan=False, description=(
        'm; with the detour, a blocked goal counts as free again only this far beyond the '
        'blocking hand\'s keep-out (hysteresis against measurement noise)'))]
    hold_standoff_m: Annotated[float, Field(0.01, ge=0.0, le=0.5, allow_inf_nan=False, description=(
        'm; with the detour, the spoon waits at a blocked goal this far beyond the blocking hand\'s '
        'keep-out (radius + robot.min_clearance_m)'))]
    entry_speed_mps: Annotated[float, Field(0.1, ge=0.0, le=0.5, allow_inf_nan=False, description=(
        'm/s; with the detour, the floor on progress toward a contested free goal (a hand within '
        'keepout_margin_m of its keep-out, or one blocked it less than entry_memory_s ago) while '
        'no hand closes on the spoon faster than beta_max / 2 from near enough to reach it first '
        '(at most gamma_min: the floor stays gamma_min)'))]
    entry_memory_s: Annotated[float, Field(5.0, ge=0.0, le=60.0, allow_inf_nan=False, description=(
        's; with the detour, a free goal counts as contested (entry_speed_mps) for this long after '
        'a hand last blocked it'))]
    hold_follow: bool = Field(True, description=(
        'with the detour, the hold point at a blocked goal is followed at up to entry_speed_mps '
        '(not the thesis\'s gamma near B) while no hand closes on the spoon faster than beta_max / 2'))
    approach_limit: bool = Field(False, description=(
        'ours: cap the velocity toward each hand and the head at '
        '(surface distance - robot.min_clearance_m) / approach_tau_s'))
    approach_tau_s: Annotated[float, Field(0.25, gt=0.0, le=10.0, allow_inf_nan=False, description=(
        's; time constant of the approach limit'))]
    tool_body: bool = Field(False, description=(
        'ours: the field, the approach limit and the detour act on the part of the arm rigid with '
        'the spoon (tool_body_points_m, tool_body_radii_m), not on the spoon point alone'))
    tool_body_points_m: Annotated[list[Vec3], Field(min_length=2, max_length=8, description=(
        'm; the polyline rigid with the spoon at the planner\'s identity orientation, from the '
        'spoon point (0, 0, 0) through tool0 to the wrist-3 joint, in world axes'))] = [
        [0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.2823, 0.0, 0.0]]
    tool_body_radii_m: Annotated[list[NonNegFloat], Field(min_length=1, max_length=7, description=(
        'm; the radius of each segment of tool_body_points_m'))] = [0.01, 0.06]
    hand_filter: Literal['none', 'kalman'] = Field('none', description=(
        'the hands as measured (none) or through a constant-velocity Kalman filter (kalman)'))
    hand_filter_q: Annotated[float, Field(0.1, ge=0.0, le=100.0, allow_inf_nan=False, description=(
        'm^2/s^3; the hand filter\'s acceleration noise density (white-noise acceleration model)'))]
    hand_filter_r: Annotated[float, Field(2.5e-5, ge=0.0, le=1.0, allow_inf_nan=False, description=(
        'the hand filter\'s measurement variance (m^2, (m/s)^2)'))]

    @model_validator(mode='after')
    def _design_rules(self) -> 'FeedingPlanner':
        if self.s_a + self.s_c >= 1.0:
            raise ValueError(f's_a + s_c ({self.s_a + self.s_c}) must be below 1 (s_d > 0)')
        if self.eps_cap <= self.gamma_max + 2.0 * self.beta_max:
            raise ValueError(f'eps_cap ({self.eps_cap}) must exceed gamma_max + 2 beta_max '
                             f'({self.gamma_max + 2.0 * self.beta_max}), or both hands could push X into the head')
        if self.escape_gain * self.gamma_max <= self.escape_r * self.gamma_min:
            raise ValueError('escape speed escape_gain*gamma_max must exceed the stall speed escape_r*gamma_min')
        if len(self.tool_body_radii_m) != len(self.tool_body_points_m) - 1:
            raise ValueError(f'tool_body_radii_m needs one radius per segment of tool_body_points_m '
                             f'({len(self.tool_body_points_m) - 1}), got {len(self.tool_body_radii_m)}')
        if any(c != 0.0 for c in self.tool_body_points_m[0]):
            raise ValueError(f'tool_body_points_m starts at the spoon point [0, 0, 0], got {self.tool_body_points_m[0]}')
        return self


class FeedingParams(TaskCommon):
    human: FeedingHuman
    path: FeedingPath
    planner: FeedingPlanner
    robot: RobotPlacement

    @model_validator(mode='after')
    def _eps_at_goal(self) -> 'FeedingParams':
        # Design rule of §1.2.2: eps at B must stay below gamma_min, or B is unreachable.
        head = self.human.head
        d = sum((g - c) ** 2 for g, c in zip(self.path.goal, head.center)) ** 0.5 - head.radius
        if d <= 0:
            raise ValueError(f'path.goal lies inside the head (surface distance {d:.4f} m)')
        eps_b = 1.0 / abs(self.planner.w_eps * d ** 3)
        if eps_b >= self.planner.gamma_min:
            raise ValueError(f'planner.w_eps: eps at B = {eps_b:.4f} m/s must be below '
                             f'planner.gamma_min = {self.planner.gamma_min} m/s (design rule §1.2.2)')
        return self


__all__ = ['FeedingParams', 'Finite']
