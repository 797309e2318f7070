"""The seated person of the feeding task (thesis §1.3.1, Table 1.1, eq. 1.23).

Head and torso are fixed; each hand is a sphere, static or moving along z:
C(t) = C0 + [0, 0, A sin(f t)], dC/dt = [0, 0, A f cos(f t)]  (eq. 1.23).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .snapshot import IDENTITY_QUAT, Snapshot


@dataclass(frozen=True)
class HandTrajectory:
    """Centre [m] of a hand over task time t [s]."""

    center: np.ndarray
    amplitude: float = 0.0      # m
    frequency: float = 0.0      # rad/s

    def position(self, t: float) -> np.ndarray:
        return self.center + np.array([0.0, 0.0, self.amplitude * np.sin(self.frequency * t)])   # eq. 1.23

    def velocity(self, t: float) -> np.ndarray:
        return np.array([0.0, 0.0, self.amplitude * self.frequency * np.cos(self.frequency * t)])   # eq. 1.23


@dataclass(frozen=True)
class FeedingScene:
    head_center: np.ndarray
    head_radius: float
    torso_base: np.ndarray
    torso_radius: float
    torso_length: float
    right_hand: HandTrajectory
    left_hand: HandTrajectory
    hand_radius: float
    mouth_target: np.ndarray

    @classmethod
    def from_params(cls, p) -> 'FeedingScene':
        """From :class:`assist_common.params.feeding.FeedingParams`."""
        def hand(h):
            moving = h.motion.kind == 'sine_z'
            return HandTrajectory(np.array(h.center, float),
                                  h.motion.amplitude_m if moving else 0.0,
                                  h.motion.frequency if moving else 0.0)
        if p.human.right_hand.radius != p.human.left_hand.radius:
            raise ValueError('both hands must have the same radius (thesis R_hand)')
        return cls(np.array(p.human.head.center, float), p.human.head.radius,
                   np.array(p.human.torso.base_center, float), p.human.torso.radius,
                   p.human.torso.length, hand(p.human.right_hand), hand(p.human.left_hand),
                   p.human.right_hand.radius, np.array(p.path.goal, float))

    def snapshot(self, t: float) -> Snapshot:
        s = Snapshot(t)
        s.poses['head'] = (self.head_center.copy(), IDENTITY_QUAT)
        s.radii['head'] = self.head_radius
        torso_center = self.torso_base + np.array([0.0, 0.0, 0.5 * self.torso_length])
        s.poses['torso'] = (torso_center, IDENTITY_QUAT)
        s.radii['torso'] = self.torso_radius
        for name, hand in (('right_hand', self.right_hand), ('left_hand', self.left_hand)):
            s.poses[name] = (hand.position(t), IDENTITY_QUAT)
            s.twists[name] = hand.velocity(t)
            s.radii[name] = self.hand_radius
        s.poses['mouth_target'] = (self.mouth_target.copy(), IDENTITY_QUAT)
        return s
