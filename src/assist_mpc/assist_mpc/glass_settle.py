"""When the glass has arrived (no ROS): the reference has stopped and the glass has settled.

:meth:`GlassSettle.update` with task time t [s], the latest reference z [m], glass
position x [m], speed ẋ [m/s] and slosh angle θ [rad] returns True once the reference
has not moved by more than ``still_tol_m`` for ``settle_time_s`` and, for the same time,
|x − z| ≤ ``settle_tol_m``, |ẋ| ≤ ``speed_tol`` [m/s] and |θ| ≤ ``theta_tol`` [rad].
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional


@dataclass
class GlassSettle:
    settle_tol_m: float = 0.02
    settle_time_s: float = 1.0
    still_tol_m: float = 1e-3
    speed_tol: float = 0.1
    theta_tol: float = 0.1
    _z_anchor: Optional[float] = field(default=None, init=False)
    _still_since: Optional[float] = field(default=None, init=False)
    _settled_since: Optional[float] = field(default=None, init=False)

    def update(self, t: float, z: float, x: float, xdot: float, theta: float) -> bool:
        """True when arrived and settled (see module doc)."""
        if self._z_anchor is None or abs(z - self._z_anchor) > self.still_tol_m:
            self._z_anchor, self._still_since = z, t
        near = abs(x - z) <= self.settle_tol_m and abs(xdot) <= self.speed_tol and abs(theta) <= self.theta_tol
        if not near:
            self._settled_since = None
        elif self._settled_since is None:
            self._settled_since = t
        return (self._settled_since is not None and t - self._settled_since >= self.settle_time_s
                and t - self._still_since >= self.settle_time_s)
