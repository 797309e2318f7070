"""The person predicted to the tick time for the whole-arm clearance, alone and inside
IKTracker: the raw view (the newest sample, a pose part's fresh twist) and the filtered one."""
import numpy as np
import pytest

from assist_robot.diff_ik import IKSettings
from assist_robot.kinematics import RobotModel
from assist_robot.person_motion import PersonMotion
from assist_robot.task_geometry import PersonPart
from assist_robot.tracking import IKTracker, TrackerConfig, person_twist

Q0 = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
DT = 0.002
HAND = PersonPart('right_hand', 'pose', 0.075)
AXIS = PersonPart('arm_axis', 'path', 0.05, tool=False)


def test_a_pose_part_moves_with_its_twist_by_its_age_at_most_the_horizon():
    m = PersonMotion(max_horizon_s=0.4, max_speed=3.0, filtered=False)
    m.set('right_hand', [0.0, 0.5, 0.4], [0.0, 0.5, 0.4], 0.075, True, stamp=10.0)
    assert m.at(10.1) is m.person                                # no velocity yet: as measured
    m.set_velocity('right_hand', [0.0, 0.0, 0.2])
    p = m.at(10.1)
    np.testing.assert_allclose(p.a[0], [0.0, 0.5, 0.42])
    np.testing.assert_allclose(p.b[0], [0.0, 0.5, 0.42])
    np.testing.assert_allclose(m.at(9.0).a[0], [0.0, 0.5, 0.4])  # stamp ahead: no prediction
    np.testing.assert_allclose(m.at(20.0).a[0], [0.0, 0.5, 0.48])  # capped at 0.4 s
    np.testing.assert_array_equal(m.person.a[0], [0.0, 0.5, 0.4])  # the measurement itself unchanged
    m.set_velocity('right_hand', None)
    assert m.at(10.1) is m.person


def test_a_path_part_is_filtered_hinged_at_its_last_point_and_predicted():
    m = PersonMotion(max_horizon_s=0.4, max_speed=3.0, noise_std_m=0.0)
    pts = np.array([[0.0, 0.5, 0.3], [0.2, 0.5, 0.3], [0.3, 0.5, 0.4], [0.3, 0.5, 0.6]])
    v = np.array([0.1, 0.0, -0.05])
    m.set_polyline('arm_axis', pts, 0.05, False, stamp=1.0)
    assert not m.moving
    m.set_polyline('arm_axis', pts + v / 30, 0.05, False, stamp=1.0 + 1 / 30)
    p = m.at(1.0 + 1 / 30 + 0.05)           # exact samples: the velocity of the two
    for i in range(3):
        np.testing.assert_allclose(p.a[i], pts[i] + v * (1 / 30 + 0.05), atol=1e-6)
        np.testing.assert_allclose(p.b[i], pts[i + 1] + v * (1 / 30 + 0.05), atol=1e-6)
    assert not p.tool.any() and p.names == ['arm_axis/0', 'arm_axis/1', 'arm_axis/2']
    va, vb = m.velocities()
    np.testing.assert_allclose(va, np.broadcast_to(v, (3, 3)), atol=1e-4)
    m.set_polyline('arm_axis', pts, 0.05, False, stamp=5.0)      # after a long gap: a new track
    assert not m.moving
    assert m.at(5.1) is m.at(5.2)                                # still: one object, cached


def test_a_filtered_hand_fuses_its_twist_once_and_smooths_its_noise():
    m = PersonMotion(max_horizon_s=0.4, max_speed=3.0, noise_std_m=0.005)
    rng = np.random.default_rng(1)
    errs = []
    for k in range(120):
        t = k / 30
        c = np.array([0.0, 0.5, 0.4 + 0.1 * t])
        z = c + 0.005 * rng.standard_normal(3)
        m.set('right_hand', z, z, 0.075, True, stamp=t)
        m.set_velocity('right_hand', [0.0, 0.0, 0.1] + 0.005 * rng.standard_normal(3), t)
        m.set_velocity('right_hand', [0.0, 0.0, 5.0], t)              # the same stamp again: not fused
        if k > 30:
            errs.append(m.at(t).a[0] - c)
    assert np.std(errs) < 0.7 * 0.005
    assert m.velocities()[0][0, 2] == pytest.approx(0.1, abs=0.02)


def _hand_tracker(predict):
    """The clearance check alone (no SSM: with it the predicted hand makes the arm back
    away, test_tracking's SSM tests)."""
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(predict_person=predict, ssm=None),
                   (HAND,))
    return robot, tr


def test_the_clearance_check_sees_the_hand_where_it_is_now_not_where_it_was_measured():
    """A hand measured 0.2 s ago 30 cm above the forearm, moving down onto it at 1.5 m/s:
    predicted, it is on the forearm and the arm holds; as measured, it is well clear."""
    results = {}
    for predict in (False, True):
        robot, tr = _hand_tracker(predict)
        pts = robot.capsule_points(Q0)
        on_forearm = 0.5 * (pts[3] + pts[4])
        above = on_forearm + [0.0, 0.0, 0.3]
        goal = robot.tcp_position(Q0)
        t = 1.0
        for k in range(3):
            tk = t - (2 - k) * DT
            assert tr.set_joints(Q0, tk, tk)
        assert tr.set_target(goal, None, t, t)
        assert tr.set_person('right_hand', above, t - 0.2, t)
        tr.set_person_twist('right_hand', [0.0, 0.0, -1.5], t - 0.2, t)
        results[predict] = (tr.tick(t, DT), tr.clearance(Q0).distance)
    (raw, c_raw_meas), (pred, c_pred_meas) = results[False], results[True]
    assert c_raw_meas == pytest.approx(c_pred_meas)              # same measurement
    assert raw.state == 'running' and raw.clearance.distance > 0.02        # as measured: clear
    assert pred.state == 'holding' and 'clearance' in pred.reason          # predicted: on the forearm
    assert pred.clearance.distance < 0.0
    assert pred.clearance.distance < raw.clearance.distance - 0.05


def test_person_twists_are_guarded_inputs_only_with_prediction():
    _, off = _hand_tracker(False)
    assert person_twist('right_hand') not in off.guard.streams
    assert not off.set_person_twist('right_hand', [0.0, 0.0, 1.0], 0.0, 0.0)   # ignored, not refused
    assert off.rejected == 0
    robot, on = _hand_tracker(True)
    assert not on.guard.streams[person_twist('right_hand')].spec.required
    for k in range(3):
        assert on.set_joints(Q0, k * DT, k * DT)
    assert on.set_target(robot.tcp_position(Q0), None, 2 * DT, 2 * DT)
    assert on.set_person('right_hand', [0.3, 0.3, 0.9], 2 * DT, 2 * DT)
    assert on.tick(2 * DT, DT).state == 'running'                 # no twist: fine, it is optional
    assert not on.set_person_twist('right_hand', [0.0, 0.0, 50.0], 2 * DT, 2 * DT)   # implausible
    assert on.rejected == 1 and 'right_hand_twist' in on.last_reject
    res = on.tick(3 * DT, DT)
    assert res.state == 'holding' and 'right_hand_twist' in res.reason            # refused: hold
    assert not on.set_person_twist('right_hand', [0.0, 1.0], 3 * DT, 3 * DT)
    assert on.rejected == 2


def test_a_stale_twist_is_not_used_in_the_raw_view():
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    tr = IKTracker(robot, IKSettings(position_only=True),
                   TrackerConfig(predict_person=True, ssm=None, person_filter=False), (HAND,))
    tr.set_person('right_hand', [0.3, 0.3, 0.5], 1.0, 1.0)
    tr.set_person_twist('right_hand', [0.0, 0.0, 1.0], 1.0, 1.0)
    np.testing.assert_allclose(tr.person_at(1.1).a[0], [0.3, 0.3, 0.6])
    assert tr.person_at(1.0 + tr.cfg.person_timeout_s + 0.1) is tr.person   # twist stale: as measured
