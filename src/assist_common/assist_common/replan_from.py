"""Where a task controller plans on from after the arm was moved without it (no ROS).

When the UR program runs again after a stop, the arm may stand elsewhere than the
controller's setpoint (an operator moved it by hand). ik_node then re-seeds from the measured
joints and publishes the tcp pose it starts from on ``/assist/replan_from``
(``geometry_msgs/PoseStamped``, frame ``world``, latched); it does not move until a target
comes from near that pose. A controller takes the pose as its new setpoint at its next tick
and plans on from it, so the arm never goes back to where it was.

:class:`ReplanFrom` keeps the newest request: refused when not finite or older than the node
(a latched request of an earlier run) or than the request already taken; :meth:`take` hands
it out once.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class ReplanFrom:
    started_s: float
    _stamp: float | None = None
    _position: np.ndarray | None = None
    _taken_stamp: float = -math.inf
    taken: int = 0

    def offer(self, stamp_s: float, position) -> str | None:
        """A request at ``position`` [m, world] stamped ``stamp_s``: None when kept, else why not."""
        p = np.asarray(position, float).ravel()
        if p.size != 3 or not np.all(np.isfinite(p)) or not math.isfinite(stamp_s):
            return f'replan pose not finite: {p.tolist()} at {stamp_s}'
        if stamp_s < self.started_s or stamp_s <= self._taken_stamp:
            return f'replan pose stamped {stamp_s:.3f} belongs to an earlier run or was taken'
        self._stamp, self._position = stamp_s, p
        return None

    def take(self) -> np.ndarray | None:
        """The pending position (once), or None."""
        if self._position is None:
            return None
        p, self._position = self._position, None
        self._taken_stamp = self._stamp
        self.taken += 1
        return p
