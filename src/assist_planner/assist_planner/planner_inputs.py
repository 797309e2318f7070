"""The person streams a planner reads, with their plausibility bounds (no ROS).

Every stream is stamped and goes through one :class:`assist_common.input_guard.InputGuard`
(timeout ``planner.input_timeout_s``). Bounds (:class:`Plausibility`), in ``world``
(origin at the person's seat, so the person is within a metre of it):

- positions [m]: every coordinate within ±``box_m``; between two accepted samples Δt
  apart [s] the sample (all its coordinates: one point, or the four axis points A, B,
  C, D) moves by at most ``max_speed_mps``·Δt + jump_tol [m] (Euclidean norm), with
  jump_tol = ``jump_tol_m`` + 6·√(2n)·σ: n coordinates, σ the scenario's measurement
  noise [m] (the difference of two noisy samples has RMS √(2n)·σ);
- twists [m/s]: every component within ±``max_speed_mps``; optional (the escape
  direction uses a twist only while it is fresh), but a refused twist holds the tick
  like any refused sample (InputGuard policy).

Defaults: box 3 m, 2 m/s, 5 cm — the scenarios move a hand at ≤ 0.4 m/s and the arm's
points at ≤ 0.3 m/s, so a 10 m jump or a hand teleported across the table is refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from assist_common.input_guard import StreamSpec
from assist_estimator.person_state import PersonState, TrackConfig

from .feeding_controller import Obstacle

FEEDING_PARTS = ('head', 'right_hand', 'left_hand')
HANDS = ('right_hand', 'left_hand')
ARM_AXIS = 'arm_axis'


def twist_stream(part: str) -> str:
    return f'{part}_twist'


@dataclass(frozen=True)
class Plausibility:
    box_m: float = 3.0           # |x|, |y|, |z| of any position [m]
    max_speed_mps: float = 2.0   # of any point of the person [m/s]
    jump_tol_m: float = 0.05     # on top of max_speed·Δt [m]

    def position(self, timeout_s: float, noise_std_m: float, points: int = 1) -> StreamSpec:
        n = 3 * points
        box = ((-self.box_m,) * n, (self.box_m,) * n)
        tol = self.jump_tol_m + 6.0 * math.sqrt(2.0 * n) * noise_std_m
        return StreamSpec(timeout_s, required=True, max_speed=self.max_speed_mps, jump_tol=tol, box=box)

    def twist(self, timeout_s: float) -> StreamSpec:
        v = self.max_speed_mps
        return StreamSpec(timeout_s, required=False, box=((-v,) * 3, (v,) * 3))


def feeding_streams(params, bounds: Plausibility) -> dict[str, StreamSpec]:
    """head, right_hand, left_hand (positions) and right_hand_twist, left_hand_twist."""
    timeout, noise = params.planner.input_timeout_s, params.human.measurement.noise_std_m
    out = {part: bounds.position(timeout, noise) for part in FEEDING_PARTS}
    out.update({twist_stream(h): bounds.twist(timeout) for h in HANDS})
    return out


def dressing_streams(params, bounds: Plausibility) -> dict[str, StreamSpec]:
    """arm_axis: the four points A, B, C, D as one (4, 3) sample."""
    return {ARM_AXIS: bounds.position(params.planner.input_timeout_s, params.measurement.noise_std_m, points=4)}


def person_state(parts: dict[str, int], planner, measurement, bounds: Plausibility) -> PersonState:
    """The planner's view of the person (:mod:`assist_estimator.person_state`): each part's
    points filtered with their velocities (``planner.filter_person``; the filter's σ is the
    sensor's ``measurement.noise_std_m``, its process noise ``planner.person_accel_psd``, a
    starting track's speed prior ``planner.person_speed_prior_mps``, a hinged part's velocities
    fitted as one rotation with ``planner.rigid_arm``) or
    kept as measured, and predicted to the tick time with ``planner.predict_obstacles``, at
    most ``planner.input_timeout_s`` ahead (an older part holds the tick anyway)."""
    cfg = TrackConfig(noise_std_m=measurement.noise_std_m, accel_psd=planner.person_accel_psd,
                      max_speed_mps=bounds.max_speed_mps, max_horizon_s=planner.input_timeout_s,
                      lost_after_s=planner.input_timeout_s,
                      initial_speed_std_mps=planner.person_speed_prior_mps, rigid_limb=planner.rigid_arm)
    return PersonState(parts, cfg, filtered=planner.filter_person, predict=planner.predict_obstacles)


def feeding_person(planner, bounds: Plausibility) -> PersonState:
    """The feeding planner's view of the hands and the head (one point each): with
    ``planner.hand_filter: kalman`` filtered with their velocities (q = ``hand_filter_q``
    [m²/s³]; ``hand_filter_r`` [m², (m/s)²] the variance of a measured position and twist),
    else the newest sample as is with the hand's measured twist (the thesis's view); predicted
    to the tick time with ``planner.predict_obstacles``, at most ``input_timeout_s`` ahead."""
    sigma = math.sqrt(planner.hand_filter_r)
    cfg = TrackConfig(noise_std_m=sigma, velocity_std_mps=sigma, accel_psd=planner.hand_filter_q,
                      max_speed_mps=bounds.max_speed_mps, max_horizon_s=planner.input_timeout_s,
                      lost_after_s=planner.input_timeout_s)
    return PersonState({part: 1 for part in FEEDING_PARTS}, cfg, filtered=planner.hand_filter == 'kalman',
                       predict=planner.predict_obstacles)


def feeding_obstacles(state: PersonState, now: float, radii: dict[str, float]) -> dict[str, Obstacle]:
    """Every part of ``state`` at ``now`` as an obstacle: centre, radius and (hands) velocity,
    None while unknown; the head carries none (it has no twist)."""
    out = {}
    for part in FEEDING_PARTS:
        pos, vel = state.at(part, now)
        known = part in HANDS and (state.filtered or state.tracks[part].v is not None)
        out[part] = Obstacle((float(pos[0, 0]), float(pos[0, 1]), float(pos[0, 2])), radii[part],
                             (float(vel[0, 0]), float(vel[0, 1]), float(vel[0, 2])) if known else None)
    return out
