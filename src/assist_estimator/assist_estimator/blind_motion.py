"""How far the box moves while the partner's hand is not measured, and how it stops.

While no sample of the hand has arrived for ``after_s`` (a dropout, an occluded camera), the
imitation command follows the tracker's prediction x̂(t) + o (constant velocity, eq. 2.16)
for at most ``travel_m`` of box travel (the path length of the command since it went blind),
then brakes at ``decel_mps2`` along its last direction of motion and holds at rest until the
hand is measured again (then :class:`~assist_estimator.resume_ramp.ResumeRamp` takes it back
to the hand). Per tick of nominal period Δt, command x, velocity ẋ:

    following:  x ← target,  travel += ‖target − x‖          while travel ≤ travel_m
    braking:    |ẋ| ← max(0, |ẋ| − a Δt),  x ← x + ẋ Δt       then at rest: ẋ = 0

so the box moves at most  travel_m + v² / (2a)  blind (v its speed when the budget ran out,
at most the hand's). Why bounded and not the thesis's prediction for as long as the track
lasts: the prediction is exact on a straight leg but runs on along the old leg when the hand
turns unseen (a 0.1 m/s hand turning 90° in a 2 s dropout leaves it 0.2 m off); and why not a
hold at once: the box couples the two hands, so a partner who feels the box stop stops too
(:mod:`human_sim.box_partner`), and a short blind stretch keeps a few lost samples from
jerking the box. The box-to-hand error bound this gives is in docs/safety.md.
"""
from __future__ import annotations

import math

import numpy as np

FOLLOWING, BRAKING, RESTING = 'following', 'braking', 'resting'


class BlindMotion:
    def __init__(self, travel_m: float, decel_mps2: float, period_s: float) -> None:
        if not (math.isfinite(travel_m) and travel_m >= 0):
            raise ValueError(f'travel_m must be finite and >= 0, got {travel_m}')
        for name, v in (('decel_mps2', decel_mps2), ('period_s', period_s)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f'{name} must be finite and > 0, got {v}')
        self.budget, self.decel, self.period = float(travel_m), float(decel_mps2), float(period_s)
        self.active = False
        self.phase = FOLLOWING
        self.travel = 0.0
        self.velocity = np.zeros(3)

    def start(self, velocity) -> None:
        """The hand went unmeasured; ``velocity``: the command's velocity then [m/s]."""
        self.active, self.phase, self.travel = True, FOLLOWING, 0.0
        self.velocity = np.asarray(velocity, float).reshape(3).copy()

    def stop(self) -> None:
        """The hand is measured again."""
        self.active = False

    @property
    def max_travel_m(self) -> float:
        """The blind travel bound for a box that went blind at speed |velocity|."""
        v = float(np.linalg.norm(self.velocity))
        return self.budget + v * v / (2.0 * self.decel)

    def step(self, command, target, target_velocity) -> tuple[np.ndarray, np.ndarray]:
        """(position, velocity) to command this tick, from the last command and the prediction."""
        command = np.asarray(command, float).reshape(3)
        target = np.asarray(target, float).reshape(3)
        if self.phase == FOLLOWING:
            d = float(np.linalg.norm(target - command))
            if self.travel + d <= self.budget:
                self.travel += d
                self.velocity = np.asarray(target_velocity, float).reshape(3).copy()
                return target, self.velocity.copy()
            self.phase = BRAKING
        if self.phase == BRAKING:
            v = float(np.linalg.norm(self.velocity))
            v_new = max(0.0, v - self.decel * self.period)
            if v_new <= 0.0 or v == 0.0:
                self.phase, self.velocity = RESTING, np.zeros(3)
                return command, np.zeros(3)
            self.velocity = self.velocity * (v_new / v)
            pos = command + self.velocity * self.period
            self.travel += v_new * self.period
            return pos, self.velocity.copy()
        return command, np.zeros(3)


def dropout_error_bound(*, error_at_start_m: float, hand_speed_mps: float, feel_m: float, reaction_s: float,
                        feel_window_s: float, partner_decel_mps2: float, after_s: float, travel_m: float,
                        decel_mps2: float) -> float:
    """[m] the largest box-to-hand error in a dropout of any length, for a partner who feels
    the mean pull over ``feel_window_s`` beyond ``feel_m`` and stops ``reaction_s`` later at
    ``partner_decel_mps2`` (:mod:`human_sim.box_partner`, coupled), the hand at most
    ``hand_speed_mps``:

        e ≤ max(e₀, e_f) + (v (τ_r + w) + v² / (2 a_h)) + (v t_b + d_b + v² / (2 a_r))

    e₀ the error when the hand went unseen. Until the error first exceeds e_f, it is below
    max(e₀, e_f); from then on the partner's hand moves at most v (τ_r + w) + v²/(2 a_h)
    before it is at rest (the mean over w passes e_f at most w after the error did), and the box at most its whole blind travel: the prediction for t_b
    (``after_s``) before it counts as blind, the budget d_b and the braking v²/(2 a_r)
    (a_r = ``decel_mps2``). Each time the error falls below e_f and rises again the same
    holds, so it holds for the whole dropout (docs/safety.md)."""
    v = float(hand_speed_mps)
    partner = v * (reaction_s + feel_window_s) + v * v / (2.0 * partner_decel_mps2)
    box = v * after_s + travel_m + v * v / (2.0 * decel_mps2)
    return max(float(error_at_start_m), float(feel_m)) + partner + box
