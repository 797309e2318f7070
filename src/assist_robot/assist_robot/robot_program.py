"""The UR controller's program and safety state as ur_mock plays it (no ROS).

What a real UR does to the commands of ``forward_position_controller`` and what its driver
publishes about it, reduced to what ik_node must cope with:

=====================  =============  ===============  =====================================
state                  speed scaling  program running  commands
=====================  =============  ===============  =====================================
running, slider s      s              true             executed at s·v_max (s²·a_max)
paused (slider 0)      0              true             kept, not executed: the arm stands and
                                                       goes to the newest command when the
                                                       slider moves again (what a client must
                                                       not leave it: a burst)
program stopped        s              false            dropped (the driver's controllers are
                                                       off); the arm may be moved by hand
protective stop        0              false            dropped; the arm brakes where it is
=====================  =============  ===============  =====================================

A protective stop stops the External Control program; after :meth:`RobotProgram.unlock` the
program stays stopped until :meth:`RobotProgram.play` (as on the pendant: unlock, then play).
Playing the program again starts the controller from where the arm stands.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

EXECUTE, KEEP, DROP = 'execute', 'keep', 'drop'


@dataclass
class RobotProgram:
    slider: float = 1.0
    running: bool = True
    protective_stop: bool = False
    restarts: int = 0

    @property
    def speed_scaling(self) -> float:
        """What the driver's speed_scaling_state_broadcaster publishes (a fraction)."""
        return 0.0 if self.protective_stop else self.slider

    @property
    def commands(self) -> str:
        """What becomes of a command: EXECUTE, KEEP (paused: executed later) or DROP."""
        if self.protective_stop or not self.running:
            return DROP
        return KEEP if self.slider <= 0.0 else EXECUTE

    @property
    def hand_guiding(self) -> bool:
        """The arm may be moved by hand (program stopped, no protective stop)."""
        return not self.running and not self.protective_stop

    def set_slider(self, s: float) -> str | None:
        """The pendant's speed slider in [0, 1]; None when set, else why not."""
        if not (math.isfinite(s) and 0.0 <= s <= 1.0):
            return f'speed scaling must be within [0, 1], got {s}'
        self.slider = float(s)
        return None

    def stop(self) -> tuple[bool, str]:
        if not self.running:
            return False, 'the program is not running'
        self.running = False
        return True, 'program stopped'

    def play(self) -> tuple[bool, str]:
        if self.protective_stop:
            return False, 'protective stop: unlock it first'
        if self.running:
            return False, 'the program is running'
        self.running = True
        self.restarts += 1
        return True, 'program running'

    def protect(self) -> tuple[bool, str]:
        if self.protective_stop:
            return False, 'already in a protective stop'
        self.protective_stop, self.running = True, False
        return True, 'protective stop: the arm brakes, the program stops'

    def unlock(self) -> tuple[bool, str]:
        if not self.protective_stop:
            return False, 'no protective stop'
        self.protective_stop = False
        return True, 'protective stop unlocked: play the program to go on'
