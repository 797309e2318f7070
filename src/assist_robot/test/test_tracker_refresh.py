"""IKTracker's person refresh: the person, its prediction and the clearance anchor are
renewed when a person sample came or the refresh is ``refresh_period_s`` old, not every
tick; between refreshes every distance is taken less by δ = (v_p + m_h)·(t − t_ref), so the
clearance a tick acts on is never above the one to the person predicted to that tick."""
import numpy as np
import pytest

from assist_robot.clearance import arm_clearance
from assist_robot.diff_ik import IKSettings
from assist_robot.kinematics import RobotModel
from assist_robot.separation import SSMParams
from assist_robot.task_geometry import PersonPart
from assist_robot.tracking import IKTracker, TrackerConfig

Q0 = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
DT = 0.002
HAND = PersonPart('right_hand', 'pose', 0.075)


def _tracker(**cfg):
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(predict_person=True, **cfg), (HAND,))
    refreshes = []
    person_at = tr.person_at

    def counted(now):
        refreshes.append(now)
        return person_at(now)
    tr.person_at = counted
    return robot, tr, refreshes


def _start(robot, tr, hand, v, t=0.0):
    for k in range(3):
        tk = t - (2 - k) * DT
        assert tr.set_joints(Q0, tk, tk)
    assert tr.set_target(robot.tcp_position(Q0) + [0.05, 0.0, 0.0], None, t, t)
    assert tr.set_person('right_hand', hand, t, t)
    assert tr.set_person_twist('right_hand', v, t, t)


def test_the_person_is_refreshed_at_the_sample_rate_not_every_tick():
    robot, tr, refreshes = _tracker()
    hand = robot.capsule_points(Q0)[4] + [0.0, 0.0, 0.4]
    _start(robot, tr, hand, [0.0, 0.0, -0.1])
    q = Q0
    for k in range(50):                       # 100 ms at 500 Hz, one sample at 30 Hz (k = 0, 17, 33)
        t = k * DT
        tr.set_joints(q, t, t)
        tr.set_target(robot.tcp_position(Q0) + [0.05, 0.0, 0.0], None, t, t)
        if k in (17, 33):
            assert tr.set_person('right_hand', hand + [0.0, 0.0, -0.1 * t], t, t)
        res = tr.tick(t, DT)
        assert res.state == 'running', res.reason
        q = res.q_cmd
    ticks = np.round(np.array(refreshes) / DT).astype(int).tolist()
    # every 10 ms (5 ticks), and at the tick right after each sample (17, 33)
    assert ticks == [0, 5, 10, 15, 17, 22, 27, 32, 33, 38, 43, 48]
    assert len(refreshes) <= 50 / 5 + 2


def test_between_refreshes_the_clearance_is_less_by_the_drift_margin():
    """A hand coming down at 0.5 m/s onto the forearm: every tick's clearance is at most the
    exact one to the hand predicted to the tick time, and the margin is (v_p + m_h)·Δt."""
    m_h = 0.05
    robot, tr, _ = _tracker(ssm=SSMParams(person_margin_mps=m_h), person_filter=False)
    pts = robot.capsule_points(Q0)
    hand = 0.5 * (pts[3] + pts[4]) + [0.0, 0.0, 0.5]
    v = np.array([0.0, 0.0, -0.5])
    _start(robot, tr, hand, v)
    q, seen = Q0, 0
    for k in range(40):
        t = k * DT
        tr.set_joints(q, t, t)
        tr.set_target(robot.tcp_position(Q0) + [0.05, 0.0, 0.0], None, t, t)
        res = tr.tick(t, DT)
        since = t - tr._ref_t
        assert tr._delta == pytest.approx((0.5 + m_h) * since)
        predicted = tr.motion.at(t)                     # the person a per-tick prediction sees
        exact = arm_clearance(robot.capsule_points(res.q_cmd), robot.link_radius, tr.cfg.tool_radius_m,
                              predicted).distance
        assert res.clearance.distance <= exact + 1e-12
        if since > 0:
            seen += 1
            assert res.clearance.distance < exact       # the margin is applied, not only the bound
        q = res.q_cmd
    assert seen >= 30


def test_without_prediction_the_measured_person_needs_no_margin():
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(predict_person=False), (HAND,))
    hand = robot.capsule_points(Q0)[4] + [0.0, 0.0, 0.3]
    _start(robot, tr, hand, [0.0, 0.0, -0.5])
    q = Q0
    for k in range(20):
        t = k * DT
        tr.set_joints(q, t, t)
        tr.set_target(robot.tcp_position(Q0) + [0.05, 0.0, 0.0], None, t, t)
        res = tr.tick(t, DT)
        assert tr._delta == 0.0
        assert res.clearance.distance <= tr.clearance(res.q_cmd).distance + 1e-12
        q = res.q_cmd


def test_a_refused_person_sample_still_holds_the_next_tick():
    robot, tr, _ = _tracker()
    hand = robot.capsule_points(Q0)[4] + [0.0, 0.0, 0.4]
    _start(robot, tr, hand, [0.0, 0.0, 0.0])
    assert tr.tick(0.0, DT).state == 'running'
    tr.set_joints(Q0, DT, DT)
    tr.set_target(robot.tcp_position(Q0) + [0.05, 0.0, 0.0], None, DT, DT)
    tr.refuse('right_hand', 'a bad quaternion')
    res = tr.tick(DT, DT)                                # 2 ms after the refresh: no refresh due
    assert res.state == 'holding' and 'right_hand' in res.reason
