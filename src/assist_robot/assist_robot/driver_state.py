"""The UR driver's state as ik_node follows it (no ROS): speed scaling and program running.

The real arm does not always execute what it is sent. The UR driver says so on two topics,
both optional (a driver without them, such as a plain ros2_control arm: full speed, program
running):

- speed scaling s (``/speed_scaling_state_broadcaster/speed_scaling``, ``std_msgs/Float64``,
  a fraction: the pendant's speed slider times the controller's own slow-down; 0 while the
  program is paused or the arm is in a protective stop). It carries no stamp: the receive
  time is its stamp. A value that is not finite or outside [0, 1] is refused and the tick
  holds until ``resume_after`` good values (:class:`~assist_common.input_guard.InputGuard`);
  once heard it must stay fresh (``timeout_s``: the driver publishes it at its state rate);
- program running (``/io_and_status_controller/robot_program_running``, ``std_msgs/Bool``,
  latched: sent when it changes). While the External Control program is not running the
  driver's controllers are switched off: commands are not executed and the operator may move
  the arm by hand.

What each state does (:meth:`DriverState.tick`, a :class:`DriverTick`):

- program not running: ``holding``, reason ``program not running``; **nothing** is sent and
  the command is dropped (``drop_command``), so no old command waits to be executed;
- the program runs again (``restarted``, once): the tracker re-seeds its command from
  ``seed_after`` consistent ``/joint_states`` received after that moment, publishes the tcp
  pose it starts from on ``/assist/replan_from`` and holds there until a target comes from
  within ``replan_tol_m`` of it (:meth:`replan_hold`): the controllers plan on from where
  the arm is, the arm never goes back to where it was;
- s = 0 (a pause, a protective stop): ``holding``, reason ``robot paused``; the last command
  is repeated (the arm stands at it) and no step is integrated that it would make up later
  in a burst;
- 0 < s < 1: the step limits are s·v_max·period and the separation monitoring assumes the
  arm brakes at s²·a (the controller runs the arm's motion s times slower: speeds scale by
  s, accelerations by s²); ``scale`` = s;
- s stale or refused: ``holding`` with the reason.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from assist_common.input_guard import InputGuard, StreamSpec

SCALING = 'speed_scaling'
PAUSED = 'robot paused'
NOT_RUNNING = 'program not running'
PAUSED_BELOW = 1e-3          # a scaling below this is a pause (the driver sends exactly 0)


@dataclass(frozen=True)
class DriverTick:
    scale: float                 # s applied to the arm's speed limits (1: none heard)
    reason: str | None = None    # why the tick holds, None: it may move
    drop_command: bool = False   # program not running: send nothing, forget the command
    restarted: bool = False      # the program runs again: re-seed from fresh joint states


class DriverState:
    def __init__(self, timeout_s: float = 0.5, resume_after: int = 3, replan_tol_m: float = 0.02):
        self.guard = InputGuard({SCALING: StreamSpec(timeout_s, False, box=((0.0,), (1.0,)))},
                                resume_after=resume_after)
        self.replan_tol_m = float(replan_tol_m)
        self.program_running: bool | None = None     # None: never heard
        self._restart = False
        self._replan_tcp: np.ndarray | None = None
        self.restarts = 0

    @property
    def heard_scaling(self) -> bool:
        return self.guard.stamp(SCALING) is not None

    @property
    def heard_program(self) -> bool:
        return self.program_running is not None

    # -- inputs ------------------------------------------------------------------------
    def set_speed_scaling(self, value: float, now: float) -> bool:
        """A speed scaling received at ``now`` [s]; False when refused."""
        return self.guard.accept(SCALING, now, float(value), now)

    def set_program_running(self, running: bool) -> None:
        running = bool(running)
        if running and self.program_running is False:
            self._restart = True
            self.restarts += 1
        self.program_running = running

    # -- decisions ---------------------------------------------------------------------
    def scaling(self, now: float) -> float:
        """The speed scaling in force at ``now``: 1 when none was heard."""
        v = self.guard.value(SCALING)
        return 1.0 if v is None else float(v)

    def tick(self, now: float) -> DriverTick:
        if self.program_running is False:
            self._restart = False
            self._replan_tcp = None
            return DriverTick(0.0, NOT_RUNNING, drop_command=True)
        restarted, self._restart = self._restart, False
        s = self.scaling(now)
        fault = self.guard.hold_reason(now)
        if fault is not None:
            return DriverTick(s, fault, restarted=restarted)
        if self.heard_scaling and not self.guard.fresh(SCALING, now):
            spec = self.guard.streams[SCALING].spec
            return DriverTick(s, f'{SCALING} is stale: newest {self.guard.age(SCALING, now):.2f} s old '
                                 f'> {spec.timeout_s} s', restarted=restarted)
        if s < PAUSED_BELOW:
            return DriverTick(0.0, PAUSED, restarted=restarted)
        return DriverTick(min(s, 1.0), None, restarted=restarted)

    # -- re-planning after a restart ---------------------------------------------------
    def reseeded(self, tcp) -> None:
        """The command was re-seeded after a restart with the tcp at ``tcp`` [m]."""
        self._replan_tcp = np.asarray(tcp, float).copy()

    @property
    def replan_pending(self) -> bool:
        return self._replan_tcp is not None

    def replan_hold(self, target) -> str | None:
        """Hold reason until a target (position [m], or None) lies within ``replan_tol_m`` of
        the tcp the command was re-seeded at; None once one did (and from then on)."""
        if self._replan_tcp is None:
            return None
        if target is not None:
            d = float(np.linalg.norm(np.asarray(target, float) - self._replan_tcp))
            if math.isfinite(d) and d <= self.replan_tol_m:
                self._replan_tcp = None
                return None
            return (f'the program ran again: waiting for a target re-planned from the arm '
                    f'(the target is {d:.3f} m away, > {self.replan_tol_m} m)')
        return 'the program ran again: waiting for a target re-planned from the arm'
