"""A snapshot of the simulated person at one task time, in the world frame.

``poses`` maps a body part to (position [m], quaternion x, y, z, w); ``twists``
to a linear velocity [m/s]; ``paths`` to an (n, 3) array of points (the arm
axis A, B, C, D); ``radii`` gives the size of spheres and cylinders for
markers and clearance. human_sim publishes each entry on its own topic.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

IDENTITY_QUAT = np.array([0.0, 0.0, 0.0, 1.0])


@dataclass
class Snapshot:
    t: float
    poses: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    twists: dict[str, np.ndarray] = field(default_factory=dict)
    paths: dict[str, np.ndarray] = field(default_factory=dict)
    radii: dict[str, float] = field(default_factory=dict)

    def position(self, name: str) -> np.ndarray:
        return self.poses[name][0]
