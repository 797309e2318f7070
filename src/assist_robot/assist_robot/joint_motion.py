"""Joint commands and joint motion, without ROS: what may be commanded, and how the mock
UR's joints follow a command.

**Output guard** (ik_node): :class:`CommandLimiter` is the last check before a
command leaves for the robot. From the previous command q_prev [rad] (within limits)
and the IK's next q [rad], with max_step_i = v_max_i · period (the arm's speed limit
over one control tick):

    Δq = q - q_prev;  s = min(1, min_i max_step_i / |Δq_i|)     (uniform: direction kept)
    q_out = clip(q_prev + s Δq, lower, upper)

so no joint steps farther than its speed allows in one tick and none leaves its limits
(clipping onto an interval that holds q_prev only shortens the step). A non-finite or
wrong-size q is refused (:class:`CommandError`): the caller holds.

**Mock joints** (ur_mock): :class:`JointTracker` follows its commanded position within
speed and acceleration limits (what the driver's mock hardware plus a real arm roughly
do), slowed by the controller's speed scaling s (``speed_scale``: s·v_max, s²·a_max; the
command check keeps the arm's full limits). Per joint, with e = q_cmd - q [rad], |v| <= v_max [rad/s], |a| <= a_max [rad/s^2]:

    v_des = sign(e) min(v_max, sqrt(2 a_max |e|), |e| / dt)   (brake in time, no overshoot)
    v    <- v + clip(v_des - v, -a_max dt, a_max dt)
    q    <- q + v dt

Commands are refused (:class:`CommandError`, the previous one stays) as a real
controller would: wrong length, NaN/inf, outside the joint limits, and - with
``period_s`` given - a step from the last accepted command q_a (received at t_a [s];
before any: the current position) beyond the speed limit,

    |q_i - q_a,i| > (1 + speed_tolerance) · v_max_i · clip(t - t_a, period_s, max_gap_s)

(``speed_tolerance`` covers delivery jitter; after ``max_gap_s`` without commands the
allowance stops growing: a far command is a jump whatever the pause before it).
"""
from __future__ import annotations

import math

import numpy as np

from assist_common.clamp import clamp


class CommandError(ValueError):
    """A joint command that is not acted on."""


def check_command(values, n: int = 6) -> np.ndarray:
    """The command as an array, or :class:`CommandError` (wrong length, NaN, inf)."""
    try:
        a = np.asarray(values, float).ravel()
    except (TypeError, ValueError):
        raise CommandError(f'command is not a list of numbers: {values!r}') from None
    if a.size != n:
        raise CommandError(f'command has {a.size} values, expected {n} (UR joint order)')
    if not np.isfinite(a).all():
        raise CommandError(f'command is not finite: {a.tolist()}')
    return a


def check_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
    """:class:`CommandError` when a joint of ``q`` lies outside [lower, upper]."""
    bad = (q < lower) | (q > upper)
    if bad.any():
        out = np.flatnonzero(bad)
        raise CommandError(f'command outside the joint limits (joints {out.tolist()}): '
                           f'{np.round(q, 4).tolist()}')


class CommandLimiter:
    """Step and position limits of every command sent (see module doc).

    ``limited`` counts the commands that had to be shortened; ``scale`` in (0, 1] scales
    every step limit (the driver's speed scaling)."""

    def __init__(self, lower, upper, v_max, period_s: float):
        self.lower = np.asarray(lower, float)
        self.upper = np.asarray(upper, float)
        self.max_step = np.asarray(v_max, float) * float(period_s)
        if not (np.all(self.max_step > 0) and np.all(np.isfinite(self.max_step))):
            raise ValueError(f'speed limits x period must be > 0, got {self.max_step.tolist()}')
        self.limited = 0
        self.scale = 1.0

    def __call__(self, q_prev, q_next) -> tuple[np.ndarray, bool]:
        """(q_out, limited): the command to send after ``q_prev``; CommandError if ``q_next``
        (or ``q_prev``) is not a finite joint vector, or ``q_prev`` is outside the limits."""
        n = self.lower.size
        q_prev = check_command(q_prev, n)
        q_next = check_command(q_next, n)
        check_limits(q_prev, self.lower, self.upper)
        dq = q_next - q_prev
        ratio = float((np.abs(dq) / (self.max_step * self.scale)).max())
        limited = ratio > 1.0
        if limited:
            dq = dq / ratio
        q_step = q_prev + dq
        q_out = np.minimum(np.maximum(q_step, self.lower), self.upper)
        limited = limited or bool((q_out != q_step).any())
        if limited:
            self.limited += 1
        return q_out, limited


class JointTracker:
    def __init__(self, q0, v_max, a_max, lower=None, upper=None, period_s: float | None = None,
                 speed_tolerance: float = 0.5, max_gap_s: float = 0.2):
        self.q = np.asarray(q0, float).copy()
        self.v = np.zeros_like(self.q)
        self.v_max = np.asarray(v_max, float)
        self.a_max = np.asarray(a_max, float)
        self.lower = None if lower is None else np.asarray(lower, float)
        self.upper = None if upper is None else np.asarray(upper, float)
        self.period_s = period_s
        self.speed_tolerance = float(speed_tolerance)
        self.max_gap_s = float(max_gap_s) if period_s is None else max(float(max_gap_s), period_s)
        self.target = self.q.copy()
        self._accepted_at: float | None = None
        self.speed_scale = 1.0      # the controller's speed scaling s: moves at s·v_max, s²·a_max

    def allowed_step(self, t: float | None) -> np.ndarray | None:
        """Largest step per joint [rad] a command at time ``t`` [s] may make (None: unchecked)."""
        if self.period_s is None:
            return None
        if t is None or not math.isfinite(t):
            raise ValueError('JointTracker with period_s: command(q, t) needs the receive time t')
        gap = self.period_s if self._accepted_at is None else t - self._accepted_at
        gap = clamp(gap, self.period_s, self.max_gap_s)
        return (1.0 + self.speed_tolerance) * self.v_max * gap

    def command(self, q_cmd, t: float | None = None) -> None:
        """Accept ``q_cmd`` as the new target, received at ``t`` [s, steady clock], or raise
        :class:`CommandError` (the previous target stays)."""
        q_cmd = check_command(q_cmd, self.q.size)
        if self.lower is not None:
            check_limits(q_cmd, self.lower, self.upper)
        allowed = self.allowed_step(t)
        if allowed is not None:
            ref = self.q if self._accepted_at is None else self.target
            step = np.abs(q_cmd - ref)
            over = step > allowed
            if over.any():
                too_far = np.flatnonzero(over)
                i = int(too_far[np.argmax(step[too_far] / allowed[too_far])])
                raise CommandError(f'command steps joint {i} by {step[i]:.4f} rad, beyond its speed '
                                   f'limit (allowed {allowed[i]:.4f} rad)')
            self._accepted_at = t
        self.target = q_cmd

    def step(self, dt: float) -> np.ndarray:
        if not (dt > 0.0 and math.isfinite(dt)):
            return self.q
        e = self.target - self.q
        s = self.speed_scale
        v_max, a_max = self.v_max * s, self.a_max * s * s
        v_des = np.sign(e) * np.minimum(np.minimum(v_max, np.sqrt(2.0 * a_max * np.abs(e))),
                                        np.abs(e) / dt)
        dv_max = a_max * dt
        dv = np.minimum(np.maximum(v_des - self.v, -dv_max), dv_max)
        self.v = self.v + dv
        self.q = self.q + self.v * dt
        return self.q
