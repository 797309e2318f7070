"""Mock UR joint motion: each joint tracks its commanded position within speed and
acceleration limits (what the driver's mock hardware plus a real arm roughly do).

Per joint, with e = q_cmd - q [rad], |v| <= v_max [rad/s], |a| <= a_max [rad/s^2]:

    v_des = sign(e) min(v_max, sqrt(2 a_max |e|), |e| / dt)   (brake in time, no overshoot)
    v    <- v + clip(v_des - v, -a_max dt, a_max dt)
    q    <- q + v dt

Commands of the wrong length or with NaN/inf are refused (:class:`CommandError`).
"""
from __future__ import annotations

import math

import numpy as np


class CommandError(ValueError):
    """A joint command that is not acted on."""


def check_command(values, n: int = 6) -> np.ndarray:
    """The command as an array, or :class:`CommandError` (wrong length, NaN, inf)."""
    a = np.asarray(values, float).ravel()
    if a.size != n:
        raise CommandError(f'command has {a.size} values, expected {n} (UR joint order)')
    if not np.all(np.isfinite(a)):
        raise CommandError(f'command is not finite: {a.tolist()}')
    return a


class JointTracker:
    def __init__(self, q0, v_max, a_max, lower=None, upper=None):
        self.q = np.asarray(q0, float).copy()
        self.v = np.zeros_like(self.q)
        self.v_max = np.asarray(v_max, float)
        self.a_max = np.asarray(a_max, float)
        self.lower = None if lower is None else np.asarray(lower, float)
        self.upper = None if upper is None else np.asarray(upper, float)
        self.target = self.q.copy()

    def command(self, q_cmd) -> None:
        q_cmd = check_command(q_cmd, self.q.size)
        if self.lower is not None:
            if np.any(q_cmd < self.lower) or np.any(q_cmd > self.upper):
                raise CommandError(f'command outside the joint limits: {q_cmd.tolist()}')
        self.target = q_cmd

    def step(self, dt: float) -> np.ndarray:
        if not (dt > 0.0 and math.isfinite(dt)):
            return self.q
        e = self.target - self.q
        v_des = np.sign(e) * np.minimum(np.minimum(self.v_max, np.sqrt(2.0 * self.a_max * np.abs(e))),
                                        np.abs(e) / dt)
        dv = np.clip(v_des - self.v, -self.a_max * dt, self.a_max * dt)
        self.v = self.v + dv
        self.q = self.q + self.v * dt
        return self.q
