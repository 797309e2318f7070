"""Orientation of the sleeve ring: its x axis along the arm tangent v (thesis eqs. 1.35–1.37).

The thesis builds R from the axis r = v × x̂ and the angle θ = acos(v·x̂) by Rodrigues'
formula. Rotating x̂ about v × x̂ by +θ moves it *away* from v, so the axis that maps
x̂ onto v is r = x̂ × v / ‖x̂ × v‖ (sign fixed here). R = Rotation.from_rotvec(θ r) (scipy),
the minimal rotation taking x̂ to v, so the ring's plane (its y–z plane) is
perpendicular to the axis.

Eq. 1.35 divides by ‖x̂ × v‖ = 0 when v ∥ x̂: for v = +x̂, R = I; for v = −x̂, R is a
half turn about an axis perpendicular to x̂ — the previous ring's z axis projected off
x̂ when given (keeps the ring's roll continuous), else world z.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from . import vec3
from .vec3 import Vec

_PARALLEL = 1e-9


def ring_rotation(v: Vec, previous: Rotation | None = None) -> Rotation:
    """Minimal rotation R with R·x̂ = v/‖v‖ (see module doc)."""
    v = vec3.unit(vec3.as_vec(v))
    if v == vec3.ZERO:
        raise ValueError('ring_rotation: tangent has zero length')
    axis = (0.0, -v[2], v[1])        # x̂ × v: r of eq. 1.35 (sign fixed, see module doc)
    s = vec3.norm(axis)
    c = v[0]
    if s > _PARALLEL:
        theta = math.atan2(s, c)                                       # eq. 1.36 (= acos(v·x̂))
        return Rotation.from_rotvec(np.array(axis) * (theta / s))      # eq. 1.37 (Rodrigues, scipy)
    if c > 0.0:
        return Rotation.identity()
    perp = (0.0, 0.0, 1.0)
    if previous is not None:
        z = previous.apply([0.0, 0.0, 1.0])
        cand = (0.0, float(z[1]), float(z[2]))   # z without its x part
        if vec3.norm(cand) > 1e-6:
            perp = vec3.unit(cand)
    return Rotation.from_rotvec(np.array(perp) * math.pi)


def ring_quaternion(v: Vec, previous: Rotation | None = None) -> np.ndarray:
    """(x, y, z, w) of :func:`ring_rotation`."""
    return ring_rotation(v, previous).as_quat()


def ring_quaternions(tangents: np.ndarray) -> np.ndarray:
    """(n, 4) quaternions for (n, 3) tangents, vectorised (for traces)."""
    v = np.asarray(tangents, float)
    v = v / np.linalg.norm(v, axis=1, keepdims=True)
    axis = np.stack([np.zeros(len(v)), -v[:, 2], v[:, 1]], axis=1)
    s = np.linalg.norm(axis, axis=1)
    theta = np.arctan2(s, v[:, 0])
    rv = np.zeros_like(v)
    ok = s > _PARALLEL
    rv[ok] = axis[ok] * (theta[ok] / s[ok])[:, None]
    anti = ~ok & (v[:, 0] < 0)
    rv[anti] = [0.0, 0.0, math.pi]
    return Rotation.from_rotvec(rv).as_quat()
