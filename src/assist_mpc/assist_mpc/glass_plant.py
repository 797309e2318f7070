"""The glass of water as a plant (no ROS): the nonlinear cart–pendulum (eqs. 2.44–2.45)
driven by the newest force command.

:meth:`GlassPlant.command` offers a force F [N] stamped ``stamp`` [s] to an
:class:`~assist_common.input_guard.InputGuard` stream ``force`` (refused: not finite,
|F| > ``max_force_n``, stamp ahead of now, going back or older than ``command_timeout_s``);
:meth:`GlassPlant.refuse` counts a command refused before its value was read (a wrong
``frame_id``). ``max_force_n`` is a plausibility bound, not a saturation: the controller
bounds its own force (slosh_mpc's ``force_limit_n``, default (M + m) g tan θ_max = 4.2 N), so
a command several times beyond it (:func:`plausible_force_limit`: 3×, 12.6 N) is a fault -
a unit error, a foreign publisher, 10 kN - and pushes nothing.
:meth:`GlassPlant.step` integrates the time since the previous step (clamped to
[0, ``max_elapsed_s``]) in RK4 steps of at most ``max_step_s`` [s] with F held, where F is the
newest accepted command, or 0 when there is none, it is older than ``command_timeout_s``
or a refused one has not been followed by ``resume_after`` good ones (the plant is the
physics: without a valid command nothing pushes the glass; holding it is the controller's
job). |θ| > θ_max marks the glass ``spilled`` (sticky).
"""
from __future__ import annotations

import math

import numpy as np

from assist_common.clamp import elapsed
from assist_common.input_guard import InputGuard, StreamSpec
from assist_common.task_status import TaskState, TaskStatus

from .cart_pendulum import CartPendulum

#: The plant's bound on a plausible force command, in units of the controller's default
#: limit (M + m) g tan θ_max.
PLAUSIBLE_FORCE_FACTOR = 3.0


def plausible_force_limit(model: CartPendulum) -> float:
    """``PLAUSIBLE_FORCE_FACTOR`` × (M + m) g tan θ_max [N] (12.6 N for the thesis glass):
    3× the largest force slosh_mpc may command by default, 4.6× the largest it asks for in
    the contract scenarios (2.75 N on the 1 m step)."""
    return PLAUSIBLE_FORCE_FACTOR * (model.M + model.m) * model.g * math.tan(model.theta_max)


#: Default age [s] beyond which a force command is dropped (F = 0): five periods of slosh_mpc
#: at 100 Hz. A stalled controller's last push then adds at most F·timeout/(M + m) to the
#: glass's speed (0.14 m/s at the 2.75 N the 1 m step asks for, where 0.2 s allowed 0.55 m/s and
#: let a glass meant for v_max = 0.5 m/s reach 0.96 m/s in a loaded CI run), as a servo driver's
#: command watchdog does.
COMMAND_TIMEOUT_S = 0.05


class GlassPlant:
    def __init__(self, model: CartPendulum, command_timeout_s: float = COMMAND_TIMEOUT_S, max_step_s: float = 0.002,
                 max_elapsed_s: float = 0.1, resume_after: int = 3, max_force_n: float | None = None):
        self.model = model
        self.max_step, self.max_elapsed = max_step_s, max_elapsed_s
        self.max_force = plausible_force_limit(model) if max_force_n is None else float(max_force_n)
        if not (self.max_force > 0 and math.isfinite(self.max_force)):
            raise ValueError(f'max_force_n must be finite and > 0, got {max_force_n}')
        self.guard = InputGuard({'force': StreamSpec(command_timeout_s, box=([-self.max_force], [self.max_force]))},
                                resume_after=resume_after)
        self.s = np.zeros(4)          # [x, ẋ, θ, θ̇] (m, m/s, rad, rad/s)
        self.F = 0.0                  # force applied by the last step, N
        self.spilled = False
        self.unforced_steps = 0       # steps with F = 0 after a command had been seen
        self.reason = 'no force command yet'
        self._last: float | None = None

    def command(self, stamp: float, force: float, now: float) -> bool:
        """Offer the force command F [N] stamped ``stamp``; False when refused (then F = 0
        until ``resume_after`` good ones)."""
        return self.guard.accept('force', stamp, np.array([force], float), now)

    def refuse(self, reason: str) -> None:
        """A command refused before its value was read (wrong frame): F = 0 as for any refusal."""
        self.guard.reject('force', reason)

    def step(self, now: float) -> np.ndarray:
        """Advance to ``now`` [s]; returns the new state."""
        span = 0.0 if self._last is None else elapsed(now, self._last, self.max_elapsed)
        self._last = now
        hold = self.guard.hold_reason(now)
        if hold is None:
            self.F, self.reason = float(self.guard.value('force')[0]), ''
        else:
            if self.guard.stamp('force') is not None:
                self.unforced_steps += 1
            self.F, self.reason = 0.0, f'F = 0: {hold}'
        if span > 0.0:
            self.s = self.model.rk4(self.s, self.F, span, max(1, math.ceil(span / self.max_step)))
        if abs(self.s[2]) > self.model.theta_max:
            self.spilled = True
        return self.s.copy()

    def status(self, t: float | None = None) -> TaskStatus:
        """failed once spilled; waiting before the first command; holding (F = 0) without a
        valid one; else running."""
        if self.spilled:
            state, reason = TaskState.FAILED, f'spilled: |theta| exceeded {self.model.theta_max:.3f} rad'
        elif self.guard.stamp('force') is None:
            state, reason = TaskState.WAITING, 'no force command yet'
        elif self.reason:
            state, reason = TaskState.HOLDING, self.reason
        else:
            state, reason = TaskState.RUNNING, ''
        return TaskStatus(state, reason, t, self.guard.rejected, {
            'x': round(float(self.s[0]), 4), 'xdot': round(float(self.s[1]), 4),
            'theta': round(float(self.s[2]), 4), 'force_n': round(self.F, 5),
            'spilled': self.spilled, 'unforced_steps': self.unforced_steps,
            'max_force_n': round(self.max_force, 4)})
