"""The user's arm in the dressing task (thesis §1.4.1, eq. 1.38).

At t = 0 the tip A is at ``arm.tip``, the forearm along +x and the upper arm
bent up (towards +z) by alpha, in the x-z plane. The whole arm then rotates
about the shoulder D around the +y axis by xi(t) = xi_max sin(a t).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .arm_curve import ArmCurve
from .snapshot import IDENTITY_QUAT, Snapshot

ROTATION_AXIS = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class DressingArm:
    rest: ArmCurve          # the arm at xi = 0
    xi_max: float           # rad
    rate: float             # a, rad/s
    radius: float           # arm cylinder radius, m

    @classmethod
    def from_params(cls, p) -> 'DressingArm':
        """From :class:`assist_common.params.dressing.DressingParams`."""
        a = p.arm
        # Bend axis -y turns +x towards +z (right-hand rule).
        rest = ArmCurve.bent(a.tip, [1.0, 0.0, 0.0], [0.0, -1.0, 0.0],
                             math.radians(a.elbow_angle_deg), a.forearm_length,
                             a.upper_arm_length, a.elbow_arc_radius)
        return cls(rest, math.radians(a.shoulder_amplitude_deg), a.shoulder_rate, a.radius)

    def xi(self, t: float) -> float:
        return self.xi_max * math.sin(self.rate * t)                   # eq. 1.38

    def xi_rate(self, t: float) -> float:
        return self.rate * self.xi_max * math.cos(self.rate * t)       # eq. 1.39

    def curve(self, t: float) -> ArmCurve:
        xi = self.xi(t)
        if xi == 0.0:
            return self.rest
        c, s = math.cos(xi), math.sin(xi)       # about +y (ROTATION_AXIS) by xi
        return self.rest.rotated_about(self.rest.D, np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]))

    def snapshot(self, t: float) -> Snapshot:
        c = self.curve(t)
        s = Snapshot(t)
        s.paths['arm_axis'] = c.key_points()
        s.radii['arm_axis'] = self.radius
        s.poses['shoulder'] = (c.D.copy(), IDENTITY_QUAT)
        return s
