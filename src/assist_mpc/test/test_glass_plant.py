"""The plant core of glass_plant: physics from the newest valid force command."""
import math

import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_common.task_status import TaskState
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_plant import GlassPlant

MODEL = CartPendulum.from_params(load_scenario('glass', 'step').params)


def test_integrates_the_nonlinear_model_with_the_command_held():
    plant = GlassPlant(MODEL, max_step_s=0.002)
    plant.step(0.0)
    assert plant.status().state is TaskState.WAITING
    assert plant.command(0.0, 1.0, 0.0)
    s = plant.step(0.01)
    assert np.allclose(s, MODEL.rk4(np.zeros(4), 1.0, 0.01, 5))
    assert plant.status().state is TaskState.RUNNING and plant.F == 1.0


def _good_commands(plant, t0: float, force: float, n: int) -> list[float]:
    """``n`` good commands of ``force`` [N] every 2 ms from ``t0`` [s], each followed by a
    step; the force the plant applied at each."""
    forces = []
    for k in range(n):
        now = t0 + 0.002 * k
        plant.command(now, force, now)
        plant.step(now)
        forces.append(plant.F)
    return forces


def test_a_refused_command_unforces_the_plant_until_three_good_ones():
    plant = GlassPlant(MODEL)
    plant.step(0.0)
    plant.command(0.0, 1.0, 0.0)
    plant.step(0.002)
    assert plant.command(0.002, 1.0, 0.002)
    assert not plant.command(0.003, math.nan, 0.003)
    assert not plant.command(0.001, 1.0, 0.003)                   # stamp goes back
    forces = _good_commands(plant, 0.004, 1.0, 4)
    assert forces == [0.0, 0.0, 1.0, 1.0]                          # resumes on the third good one
    assert plant.guard.rejected == 2 and plant.unforced_steps == 2


def test_a_stale_command_is_dropped_and_a_spill_is_sticky():
    plant = GlassPlant(MODEL, command_timeout_s=0.2)
    plant.step(0.0)
    plant.command(0.0, 2.0, 0.0)
    plant.step(0.1)
    assert plant.F == 2.0
    plant.step(0.25)
    assert plant.F == 0.0 and 'stale' in plant.status().reason
    assert plant.status().state is TaskState.HOLDING
    plant.s = np.array([0.0, 0.0, MODEL.theta_max + 0.01, 0.0])
    plant.step(0.26)
    plant.s = np.zeros(4)
    plant.step(0.27)
    st = plant.status()
    assert plant.spilled and st.state is TaskState.FAILED and st.values['spilled'] is True


def test_an_implausible_force_is_refused_not_applied_and_holds_until_three_good_ones():
    """10 kN (a foreign publisher, a unit error) is a fault, not a command to clip: F = 0."""
    from assist_mpc.glass_plant import plausible_force_limit
    assert plausible_force_limit(MODEL) == pytest.approx(3 * (MODEL.M + MODEL.m) * MODEL.g * math.tan(MODEL.theta_max))
    plant = GlassPlant(MODEL)
    plant.step(0.0)
    assert plant.command(0.0, 1.0, 0.0)
    plant.step(0.002)
    assert plant.F == 1.0
    for k in range(50):                                             # sustained, 0.1 s
        now = 0.004 + 0.002 * k
        assert not plant.command(now, 1.0e4, now)
        plant.step(now)
        assert plant.F == 0.0
    st = plant.status()
    assert st.state is TaskState.HOLDING and 'outside the plausible box' in st.reason
    assert st.rejected_inputs == 50 and abs(plant.s[2]) < MODEL.theta_max
    assert not plant.command(0.2, -plant.max_force - 0.1, 0.2)     # just beyond, either sign
    assert plant.command(0.2, plant.max_force, 0.2) is True        # the bound itself is plausible
    forces = _good_commands(plant, 0.202, 0.5, 3)
    assert forces == [0.0, 0.5, 0.5]                               # 3 good in a row: 0.2, 0.202, 0.204


def test_a_command_refused_before_its_value_holds_like_any_refusal():
    plant = GlassPlant(MODEL)
    plant.step(0.0)
    plant.command(0.0, 1.0, 0.0)
    plant.step(0.002)
    plant.refuse("frame_id is 'base_link', expected 'world'")
    plant.step(0.004)
    st = plant.status()
    assert plant.F == 0.0 and st.state is TaskState.HOLDING and "frame_id is 'base_link'" in st.reason
    assert st.rejected_inputs == 1


def test_the_force_bound_must_be_positive():
    with pytest.raises(ValueError):
        GlassPlant(MODEL, max_force_n=0.0)


def test_a_stalled_controller_cannot_keep_pushing_the_glass():
    """The controller stops mid-push (a loaded machine, a crash): its last force acts for at
    most the default command timeout, so the impulse on the glass after the last command is
    at most F·timeout (the momentum (M + m) v it can add)."""
    from assist_mpc.glass_plant import COMMAND_TIMEOUT_S
    plant = GlassPlant(MODEL)
    F, dt = 2.75, 0.002
    plant.step(0.0)
    for k in range(1, 5):                               # a few good commands, then silence
        plant.command(dt * k, F, dt * k)
        plant.step(dt * k)
    impulse = 0.0
    for k in range(5, 250):                             # 0.5 s without a command
        plant.step(dt * k)
        impulse += plant.F * dt
    assert plant.F == 0.0 and plant.status().state is TaskState.HOLDING
    assert F * (COMMAND_TIMEOUT_S - dt) <= impulse <= F * (COMMAND_TIMEOUT_S + dt)
