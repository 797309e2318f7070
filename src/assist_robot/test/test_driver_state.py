"""DriverState and RobotProgram: the UR driver's states as ik_node follows them and as ur_mock
plays them, without ROS."""
import math

import numpy as np

from assist_robot.driver_state import NOT_RUNNING, PAUSED, DriverState
from assist_robot.robot_program import DROP, EXECUTE, KEEP, RobotProgram


def test_a_driver_without_the_topics_runs_at_full_speed():
    d = DriverState()
    t = d.tick(1.0)
    assert t.scale == 1.0 and t.reason is None and not t.drop_command and not t.restarted
    assert not d.heard_scaling and not d.heard_program


def test_speed_scaling_slows_pauses_and_goes_stale():
    d = DriverState(timeout_s=0.5)
    assert d.set_speed_scaling(0.3, 1.0)
    assert d.tick(1.1).scale == 0.3 and d.tick(1.1).reason is None
    assert d.set_speed_scaling(0.0, 1.2)
    t = d.tick(1.2)
    assert t.reason == PAUSED and t.scale == 0.0 and not t.drop_command
    d.set_speed_scaling(1.0, 1.3)
    assert d.tick(1.3).reason is None
    assert 'stale' in d.tick(2.0).reason                       # heard once: must stay fresh


def test_speed_scaling_outside_zero_one_or_not_finite_holds_until_good_values():
    d = DriverState(resume_after=3)
    for bad in (1.5, -0.1, math.nan, math.inf):
        assert not d.set_speed_scaling(bad, 1.0)
        assert d.tick(1.0).reason is not None
    for k in range(2):
        d.set_speed_scaling(1.0, 1.0 + 0.01 * k)
        assert d.tick(1.0 + 0.01 * k).reason is not None
    d.set_speed_scaling(1.0, 1.03)
    assert d.tick(1.03).reason is None


def test_program_stopped_drops_the_command_and_a_restart_is_said_once():
    d = DriverState()
    d.set_program_running(True)
    assert not d.tick(0.0).restarted                          # running from the start: no restart
    d.set_program_running(False)
    t = d.tick(0.1)
    assert t.drop_command and t.reason == NOT_RUNNING
    d.set_program_running(True)
    assert d.tick(0.2).restarted and not d.tick(0.3).restarted and d.restarts == 1


def test_after_a_restart_hold_until_a_target_from_near_the_arm():
    d = DriverState(replan_tol_m=0.02)
    assert d.replan_hold([1.0, 0.0, 0.0]) is None               # no restart: nothing to wait for
    d.reseeded([0.5, 0.1, 0.3])
    assert d.replan_pending
    assert '0.050 m away' in d.replan_hold([0.5, 0.15, 0.3])
    assert d.replan_hold(None) is not None
    assert d.replan_hold([0.5, 0.11, 0.3]) is None and not d.replan_pending
    assert d.replan_hold([0.9, 0.0, 0.0]) is None               # and from then on: tracking


def test_robot_program_states():
    p = RobotProgram()
    assert p.commands == EXECUTE and p.speed_scaling == 1.0
    assert p.set_slider(1.2) is not None and p.set_slider(0.0) is None
    assert p.commands == KEEP and p.speed_scaling == 0.0            # paused: kept, not executed
    p.set_slider(0.5)
    assert p.stop() == (True, 'program stopped') and p.commands == DROP and p.hand_guiding
    assert not p.stop()[0]
    assert p.play()[0] and p.commands == EXECUTE and p.restarts == 1
    assert p.protect()[0] and p.speed_scaling == 0.0 and p.commands == DROP and not p.hand_guiding
    assert not p.play()[0]                                           # unlock first
    assert p.unlock()[0] and not p.running and p.speed_scaling == 0.5
    assert p.play()[0] and p.commands == EXECUTE


def test_paused_scaling_is_exactly_zero_from_the_driver():
    d = DriverState()
    d.set_speed_scaling(5e-4, 0.0)
    assert d.tick(0.0).reason == PAUSED
    d.set_speed_scaling(0.01, 0.01)
    assert np.isclose(d.tick(0.01).scale, 0.01)


def test_the_mock_joints_move_at_s_vmax_under_speed_scaling():
    from assist_robot.joint_motion import JointTracker
    jt = JointTracker(np.zeros(6), np.full(6, 1.0), np.full(6, 100.0))
    jt.speed_scale = 0.3
    jt.command(np.full(6, 1.0))
    for _ in range(500):
        jt.step(0.002)
    assert np.all(np.abs(jt.v) <= 0.3 + 1e-9) and np.allclose(jt.v, 0.3)
