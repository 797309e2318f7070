"""The arm models a task may name, the controller generation each one is, and the rate the UR
driver runs that generation at (Universal Robots' ``ur_robot_driver``: the CB3 controllers
exchange joint states and commands at 125 Hz, the e-Series at 500 Hz).

The thesis arms (``thesis_feeding``, ``thesis_transport``: the thesis's DH tables) take the
UR5's joint limits (:mod:`assist_robot.urdf`) and with them its generation, CB3.
``robot.control_rate_hz`` follows :func:`driver_rate_hz` of ``robot.model`` unless a task or
``--set`` gives a number.
"""
from __future__ import annotations

CB3, E_SERIES = 'CB3', 'e-Series'

#: Every model a task may name, with its controller generation.
GENERATIONS: dict[str, str] = {'ur3': CB3, 'ur5': CB3, 'ur10': CB3, 'ur5e': E_SERIES,
                               'thesis_feeding': CB3, 'thesis_transport': CB3}

#: The rate [Hz] the UR driver runs each generation's arm at.
DRIVER_RATE_HZ: dict[str, float] = {CB3: 125.0, E_SERIES: 500.0}


def generation(model: str) -> str:
    """'CB3' or 'e-Series' (ValueError for a model not offered)."""
    try:
        return GENERATIONS[model]
    except KeyError:
        raise ValueError(f'unknown robot model {model!r}; valid: {", ".join(GENERATIONS)}') from None


def driver_rate_hz(model: str) -> float:
    """The rate [Hz] the UR driver runs ``model`` at: 125 (CB3) or 500 (e-Series)."""
    return DRIVER_RATE_HZ[generation(model)]
