"""The end-effector target slosh_mpc publishes, kept continuous (no ROS).

The target is where the glass is, x̂ (the MPC's estimate of the glass position, world x
relative to ``glass.start``), and a glass cannot jump. The estimate can: it is dead-reckoned
between glass states and snaps back to the measurement when one arrives after a gap (the
node's or the plant's thread was late, states were refused for a while), by as much as the
dead reckoning drifted. So the published target follows the estimate at a bounded speed:

    x_pub(k) = x_pub(k−1) + clip(x̂(k) − x_pub(k−1), −v_lim Δt_k, +v_lim Δt_k)     [m]
    ẋ_pub(k) = clip(ẋ̂(k), −v_lim, +v_lim)                                          [m/s]

with Δt_k the time between the two publications [s] (the first one is x̂ itself) and
v_lim = ``max_speed_mps`` (slosh_mpc: 2 v_max, 1 m/s: the glass moves at most v_max, so the
bound binds only on such a snap, which is then caught up at v_lim − |ẋ̂|).
"""
from __future__ import annotations

import math


class ContinuousTarget:
    def __init__(self, max_speed_mps: float):
        if not (max_speed_mps > 0 and math.isfinite(max_speed_mps)):
            raise ValueError(f'max_speed_mps must be finite and > 0, got {max_speed_mps}')
        self.v_lim = float(max_speed_mps)
        self.x: float | None = None
        self._t: float | None = None
        self.limited = 0              # publications the bound changed

    def update(self, now: float, x_hat: float, v_hat: float) -> tuple[float, float]:
        """(x_pub, ẋ_pub) to publish at ``now`` [s] for the estimate (x̂, ẋ̂)."""
        v = max(-self.v_lim, min(self.v_lim, float(v_hat)))
        if self.x is None or self._t is None:
            self.x, self._t = float(x_hat), float(now)
            return self.x, v
        step = self.v_lim * max(now - self._t, 0.0)
        d = float(x_hat) - self.x
        if abs(d) > step:
            self.limited += 1
            d = math.copysign(step, d)
        self.x += d
        self._t = max(self._t, float(now))
        return self.x, v
