"""Pair a pose stream and a twist stream into (t, position, velocity) samples by stamp.

The measured hand arrives as two topics with the same stamp (the sample time). A
pose waits for the twist of its stamp; when a newer pose arrives first, the older
one is released with velocity None (position only). With ``need_twist=False``
every pose is released at once.
"""
from __future__ import annotations

import numpy as np

Sample = tuple[float, np.ndarray, np.ndarray | None]


class SamplePairer:
    def __init__(self, need_twist: bool = True, stamp_tolerance_s: float = 1e-6) -> None:
        self.need_twist, self.tol = need_twist, stamp_tolerance_s
        self._pose: tuple[float, np.ndarray] | None = None
        self._twist: tuple[float, np.ndarray] | None = None

    def add_pose(self, t: float, position) -> list[Sample]:
        p = np.asarray(position, float).reshape(3)
        if not self.need_twist:
            return [(t, p, None)]
        out: list[Sample] = []
        if self._pose is not None:
            out.append((self._pose[0], self._pose[1], None))
        self._pose = (t, p)
        return out + self._match()

    def add_twist(self, t: float, velocity) -> list[Sample]:
        if not self.need_twist:
            return []
        self._twist = (t, np.asarray(velocity, float).reshape(3))
        return self._match()

    def _match(self) -> list[Sample]:
        if self._pose is not None and self._twist is not None and abs(self._pose[0] - self._twist[0]) <= self.tol:
            s = (self._pose[0], self._pose[1], self._twist[1])
            self._pose = self._twist = None
            return [s]
        return []
