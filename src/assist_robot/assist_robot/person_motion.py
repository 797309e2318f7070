"""The measured person as capsules predicted to the tick time, for ik_node's whole-arm
clearance and its speed and separation monitoring (no ROS): a capsule view over the shared
person state (:mod:`assist_estimator.person_state`, the planners' model of the person).

Every measured part arrives stamped t_s, the time it was taken; ik_node checks the clearance
at its tick time t ≥ t_s (the measurement period, human_sim's ``latency_s`` and transport in
between). Each capsule end e is a tracked point:

- 'pose' parts (hands, head, torso): the two ends of the part's capsule (from its measured
  pose), one :class:`~assist_estimator.person_state.PointTrack` of two points;
- 'path' parts (the dressing arm axis A, B, C, D): the polyline's points, one track hinged at
  its last point (the shoulder); capsule i joins points i and i + 1; with ``rigid_limb`` its
  velocities are the one rotation about the shoulder that fits them, while it does (the
  planner's ``rigid_arm``: the same model as the dressing planner's).

With ``filtered`` (default) the ends are filtered with their velocities and predicted,
e(t) = ê + v̂ τ, τ = min(max(t − t_s, 0), τ_max) [s], v̂ the filter's velocity; a pose part's
measured twist is fused into it as a velocity measurement (σ_v = the sensor's noise, the same
number in m/s), once per twist sample. Without,
each end is the newest sample as is, moved with the part's measured twist while it is fresh
('pose' parts; :meth:`set_velocity`) and not at all for 'path' parts: the thesis's view.

τ_max = ``max_horizon_s`` (ik_node's ``person_timeout_s``: an older part holds the arm anyway);
every estimated speed is bounded by ``max_speed`` (the plausible speed of a person's part).
"""
from __future__ import annotations

import math

import numpy as np

from assist_estimator.person_state import PointTrack, RawTrack, TrackConfig

from .clearance import Person


class PersonMotion:
    """The person as measured (:attr:`person`) and its tracked capsule ends; :meth:`at`
    gives the person predicted to a time, :meth:`velocities` the velocity of every end."""

    def __init__(self, max_horizon_s: float, max_speed: float, noise_std_m: float = 0.005,
                 accel_psd: float = 0.1, filtered: bool = True, rigid_limb: bool = True):
        if not (max_horizon_s > 0 and math.isfinite(max_horizon_s)):
            raise ValueError(f'max_horizon_s must be finite and > 0, got {max_horizon_s}')
        if not (max_speed > 0 and math.isfinite(max_speed)):
            raise ValueError(f'max_speed must be finite and > 0, got {max_speed}')
        self.max_horizon_s, self.max_speed = float(max_horizon_s), float(max_speed)
        self.filtered = bool(filtered)
        self.cfg = TrackConfig(noise_std_m=noise_std_m, accel_psd=accel_psd, max_speed_mps=max_speed,
                               max_horizon_s=max_horizon_s, lost_after_s=max_horizon_s,
                               velocity_std_mps=noise_std_m, rigid_limb=rigid_limb)
        self.person = Person()
        self._tracks: dict[str, PointTrack | RawTrack] = {}
        self._twist: dict[str, np.ndarray | None] = {}      # raw view: a pose part's fresh twist
        self._ends: list[tuple[str, int]] = []              # per capsule: (track, index of end a)
        self._twist_stamp: dict[str, float] = {}            # filtered: the newest fused twist
        self._version = 0                                   # bumped by every change of a track
        self._cached: tuple[int, Person] | None = None      # at() while nothing moves

    def _track(self, name: str, n: int, root: int | None):
        tr = self._tracks.get(name)
        if tr is None or tr.n != n:
            tr = PointTrack(n, self.cfg, root) if self.filtered else RawTrack(n, self.max_horizon_s)
            self._tracks[name] = tr
        return tr

    def _index(self) -> None:
        """Capsule i of :attr:`person` -> its track and end (names only grow)."""
        if len(self._ends) == len(self.person):
            return
        ends = []
        for cap in self.person.names:
            base, _, seg = cap.rpartition('/')
            ends.append((base, int(seg)) if base in self._tracks and seg.isdigit() and cap not in self._tracks
                        else (cap, 0))
        self._ends = ends

    @property
    def moving(self) -> bool:
        """Some capsule end has a non-zero velocity."""
        va, vb = self.velocities()
        return bool(va.any() or vb.any())

    # -- samples ---------------------------------------------------------------------
    def set(self, name: str, a, b, radius: float, tool: bool, stamp: float) -> None:
        """A 'pose' part's capsule measured at ``stamp``."""
        self.person.set(name, a, b, radius, tool=tool)
        tr = self._track(name, 2, None)
        v = self._twist.get(name)
        tr.update(stamp, np.vstack([a, b]), None if v is None or self.filtered else np.vstack([v, v]))
        self._version += 1
        self._index()

    def set_velocity(self, name: str, v, stamp: float | None = None) -> None:
        """The measured velocity [m/s] of a 'pose' part taken at ``stamp`` (None: none fresh):
        fused once per stamp with the filter, the part's velocity as is without (module doc)."""
        tr = self._tracks.get(name)
        if tr is None:
            return
        v = None if v is None else np.asarray(v, float)
        if self.filtered:
            if v is not None and stamp is not None and stamp > self._twist_stamp.get(name, -math.inf):
                if tr.update_velocity(stamp, np.vstack([v, v])):
                    self._twist_stamp[name] = stamp
                    self._version += 1
            return
        self._twist[name] = v
        if tr.p is not None:
            tr.v = None if v is None else np.vstack([v, v])
            self._version += 1

    def set_polyline(self, name: str, points, radius: float, tool: bool, stamp: float) -> None:
        """A 'path' part measured at ``stamp`` (hinged at its last point)."""
        pts = np.asarray(points, float)
        self._track(name, len(pts), len(pts) - 1).update(stamp, pts)
        self.person.set_polyline(name, pts, radius, tool=tool)
        self._version += 1
        self._index()

    # -- reads -----------------------------------------------------------------------
    def velocities(self) -> tuple[np.ndarray, np.ndarray]:
        """(va, vb): the velocity [m/s] of each capsule's ends a and b, (k, 3) in the order
        of :attr:`person` (zero where unknown)."""
        n = len(self.person)
        va, vb = np.zeros((n, 3)), np.zeros((n, 3))
        for i, (name, j) in enumerate(self._ends):
            v = self._tracks[name].velocity
            if v is not None:
                va[i], vb[i] = v[j], v[j + 1]
        return va, vb

    def at(self, now: float) -> Person:
        """The person at ``now`` [s] (module doc); the same object while nothing moves and
        nothing new came (the tracker caches the clearance by it)."""
        p = self.person
        if not self._ends:
            return p
        still = not self.moving
        if still and not self.filtered:
            return p                                        # the raw view at rest: as measured
        if still and self._cached is not None and self._cached[0] == self._version:
            return self._cached[1]
        a, b = p.a.copy(), p.b.copy()
        views = {name: tr.at(now) for name, tr in self._tracks.items()}
        for i, (name, j) in enumerate(self._ends):
            view = views[name]
            if view is not None:
                a[i], b[i] = view[0][j], view[0][j + 1]
        out = Person(list(p.names), a, b, p.radius.copy(), p.tool.copy())
        self._cached = (self._version, out) if still else None
        return out
