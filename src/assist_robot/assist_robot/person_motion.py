"""The measured person predicted to the tick time, for ik_node's whole-arm clearance (no ROS).

Every measured part arrives stamped t_s, the time it was taken; ik_node checks the clearance
at its tick time t ≥ t_s (the measurement period, human_sim's ``latency_s`` and transport in
between). Each end point e of the part's capsules moves with its velocity v, constant over
the gap:

    e(t) = e(t_s) + v τ,    τ = min(max(t − t_s, 0), τ_max)   [s]

- 'pose' parts (hands, head, torso): v = the part's measured twist
  (``/human/measured/<part>/twist``) while it is fresh, the same for both ends; the head and
  the torso have none and are used as measured;
- 'path' parts (the dressing arm axis A, B, C, D): v per point from the two newest accepted
  samples, V = (P_k − P_{k−1}) / (t_k − t_{k−1}) with |V_i| ≤ v_max; none until a second
  sample, nor when the two are more than τ_max apart.

τ_max = ``person_timeout_s`` (an older part holds the arm anyway), v_max the plausible
speed of a person's part. The same model as the planners'
(``assist_planner.obstacle_prediction``): the arm keeps clear of where the person is now,
not of where it was when it was measured.
"""
from __future__ import annotations

import math

import numpy as np

from .clearance import Person


class PersonMotion:
    """The person as measured (:attr:`person`) plus the velocity and stamp of every
    capsule end; :meth:`at` gives the person predicted to a time."""

    def __init__(self, max_horizon_s: float, max_speed: float):
        if not (max_horizon_s > 0 and math.isfinite(max_horizon_s)):
            raise ValueError(f'max_horizon_s must be finite and > 0, got {max_horizon_s}')
        if not (max_speed > 0 and math.isfinite(max_speed)):
            raise ValueError(f'max_speed must be finite and > 0, got {max_speed}')
        self.max_horizon_s, self.max_speed = float(max_horizon_s), float(max_speed)
        self.person = Person()
        self._va = np.zeros((0, 3))       # [m/s] velocity of each capsule's end a
        self._vb = np.zeros((0, 3))       # [m/s] ... and b
        self._stamp = np.zeros(0)         # [s] stamp of each capsule's sample
        self._paths: dict[str, tuple[float, np.ndarray]] = {}   # newest sample of each path part

    def _index(self, name: str) -> int:
        n = len(self.person)
        if self._stamp.size < n:
            grow = n - self._stamp.size
            self._va = np.vstack([self._va, np.zeros((grow, 3))])
            self._vb = np.vstack([self._vb, np.zeros((grow, 3))])
            self._stamp = np.append(self._stamp, np.zeros(grow))
        return self.person.names.index(name)

    @property
    def moving(self) -> bool:
        """Some capsule end has a non-zero velocity."""
        return bool(self._va.any() or self._vb.any())

    # -- samples ---------------------------------------------------------------------
    def set(self, name: str, a, b, radius: float, tool: bool, stamp: float) -> None:
        """A 'pose' part's capsule measured at ``stamp`` (its velocity: :meth:`set_velocity`)."""
        self.person.set(name, a, b, radius, tool=tool)
        i = self._index(name)
        self._stamp[i] = stamp

    def set_velocity(self, name: str, v) -> None:
        """The velocity [m/s] of a 'pose' part (None: unknown, used as measured)."""
        if name not in self.person.names:
            return
        i = self._index(name)
        self._va[i] = self._vb[i] = 0.0 if v is None else np.asarray(v, float)

    def set_polyline(self, name: str, points, radius: float, tool: bool, stamp: float) -> None:
        """A 'path' part measured at ``stamp``; its points' velocities from the previous sample."""
        pts = np.asarray(points, float)
        vel = np.zeros_like(pts)
        prev = self._paths.get(name)
        if prev is not None and prev[1].shape == pts.shape:
            gap = stamp - prev[0]
            if 1e-9 < gap <= self.max_horizon_s:
                vel = (pts - prev[1]) / gap
                speed = np.linalg.norm(vel, axis=1, keepdims=True)
                vel *= np.minimum(1.0, self.max_speed / np.maximum(speed, 1e-12))
        self._paths[name] = (float(stamp), pts.copy())
        self.person.set_polyline(name, pts, radius, tool=tool)
        for i in range(len(pts) - 1):
            j = self._index(f'{name}/{i}')
            self._va[j], self._vb[j], self._stamp[j] = vel[i], vel[i + 1], stamp

    def velocities(self) -> tuple[np.ndarray, np.ndarray]:
        """(va, vb): the velocity [m/s] of each capsule's ends a and b, (k, 3) in the order
        of :attr:`person` (zero where unknown)."""
        n = len(self.person)          # every sample grew the arrays to the person (_index)
        return self._va[:n], self._vb[:n]

    # -- prediction ------------------------------------------------------------------
    def at(self, now: float) -> Person:
        """The person at ``now`` [s] (module doc); the measured :attr:`person` itself when
        nothing moves."""
        if not self.moving:
            return self.person
        p = self.person
        tau = np.minimum(np.maximum(now - self._stamp[:len(p)], 0.0), self.max_horizon_s)[:, None]
        return Person(list(p.names), p.a + self._va[:len(p)] * tau, p.b + self._vb[:len(p)] * tau,
                      p.radius.copy(), p.tool.copy())
