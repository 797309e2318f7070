"""Speed and separation monitoring of the whole arm: the bound (separation.py) and what
IKTracker does with it - the speed toward a part bounded, backing away from an approaching
part, tracking again when it stops; closed loop with the mock arm's joint dynamics."""
import math

import numpy as np
import pytest

from assist_robot.clearance import Person, arm_clearance
from assist_robot.diff_ik import IKSettings
from assist_robot.joint_motion import JointTracker
from assist_robot.kinematics import RobotModel
from assist_robot.separation import (SeparationMonitor, SSMParams, SSMState, allowed_speed,
                                     iso_protective_distance, protective_distance)
from assist_robot.task_geometry import PersonPart
from assist_robot.tracking import IKTracker, TrackerConfig

Q0 = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
DT = 0.002
HAND = PersonPart('right_hand', 'pose', 0.075)
P = SSMParams()
SAMPLE_EVERY = 17            # person samples at 500 / 17 = 29 Hz, as the 30 Hz measured streams


def _robot():
    return RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))


def _true_clearance(robot, q, hand):
    person = Person()
    person.set('right_hand', hand, hand, HAND.radius)
    return arm_clearance(robot.capsule_points(q), robot.link_radius, 0.02, person).distance


# -- the formula ---------------------------------------------------------------------
def test_allowed_speed_is_the_root_of_the_protective_distance_and_within_iso():
    d = np.linspace(0.0, 0.5, 101)[:, None]
    v_h = np.array([0.0, 0.05, 0.2, 0.5, 1.5])[None, :]
    v = allowed_speed(d, v_h, P)
    ok = v >= 0
    assert ok.any() and (~ok).any()
    np.testing.assert_allclose(protective_distance(v, v_h, P)[ok], np.broadcast_to(d, v.shape)[ok], atol=1e-12)
    assert np.all(iso_protective_distance(v, v_h, P)[ok] <= np.broadcast_to(d, v.shape)[ok] + 1e-12)
    # Retreat owed exactly where the arm at rest is inside the protective distance.
    assert np.array_equal(~ok, np.broadcast_to(d, v.shape) < protective_distance(0.0, v_h, P) - 1e-12)
    assert np.all(np.diff(v, axis=0) > 0)          # more room, more speed
    assert np.all(np.diff(v, axis=1) < 0)          # a faster person, less speed
    # At C + Z the arm must leave as fast as the part comes (closing speed 0).
    np.testing.assert_allclose(allowed_speed(P.intrusion_m + P.uncertainty_m, v_h, P), -v_h, atol=1e-12)


@pytest.mark.parametrize('key, value', [('reaction_time_s', 0.0), ('stop_decel_mps2', -1.0),
                                        ('uncertainty_m', float('nan')), ('person_margin_mps', -0.1)])
def test_ssm_params_refuse_out_of_range(key, value):
    with pytest.raises(ValueError, match=key):
        SSMParams(**{key: value})


def test_the_pairs_give_the_whole_arm_clearance_and_the_speed_toward_each_part():
    robot = _robot()
    rng = np.random.default_rng(3)
    mon = SeparationMonitor(P, robot.link_radius, 0.02)
    for _ in range(50):
        q = rng.uniform(-2.0, 2.0, 6)
        person = Person()
        for j in range(3):
            a = rng.uniform(-0.6, 0.6, 3)
            person.set(f'p{j}', a, a + rng.uniform(-0.2, 0.2, 3), 0.05, tool=bool(j % 2))
        pts = robot.capsule_points(q)
        va = rng.normal(0.0, 0.3, (3, 3))
        pairs = mon.pairs(pts, person, va, va)
        assert pairs.d.min() == pytest.approx(arm_clearance(pts, robot.link_radius, 0.02, person).distance,
                                              abs=1e-12)
        np.testing.assert_allclose(np.linalg.norm(pairs.normal, axis=2), 1.0, atol=1e-9)
        # the arm moved rigidly by dx in one period: each pair's speed toward its part is -n.dx/P
        dx = rng.normal(0.0, 1e-3, 3)
        toward = pairs.toward(pts, pts + dx, DT)
        np.testing.assert_allclose(toward, -pairs.normal @ dx / DT, atol=1e-9)
        # a part moving with one velocity: its approach speed is its velocity along n, at least 0
        np.testing.assert_allclose(pairs.v_h - P.person_margin_mps,
                                   np.maximum(np.einsum('nmk,mk->nm', pairs.normal, va), 0.0), atol=1e-9)


# -- the bound on the arm's speed ----------------------------------------------------
def test_the_speed_toward_a_part_is_bounded_by_the_ssm():
    """A target behind a resting hand: the arm slows down on its way and no link point ever
    moves toward the hand faster than allowed_speed(d, v_h)."""
    robot = _robot()
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(predict_person=True), (HAND,))
    mon = SeparationMonitor(P, robot.link_radius, tr.cfg.tool_radius_m)
    pts = robot.capsule_points(Q0)
    tcp, ahead = pts[-1], (pts[-1] - pts[-2]) / np.linalg.norm(pts[-1] - pts[-2])   # along the tool
    goal = tcp + 0.25 * ahead
    hand = tcp + 0.2 * ahead
    q = Q0.copy()
    for k in range(3):
        tr.set_joints(q, (k - 2) * DT, (k - 2) * DT)
    person = Person()
    person.set('right_hand', hand, hand, HAND.radius)
    zero = np.zeros((1, 3))
    fastest, limited, closest = 0.0, 0, np.inf
    for k in range(1500):
        t = k * DT
        tr.set_joints(q, t, t)
        tr.set_target(goal, None, t, t)
        if k % SAMPLE_EVERY == 0:
            tr.set_person('right_hand', hand, t, t)
            tr.set_person_twist('right_hand', [0.0, 0.0, 0.0], t, t)
        res = tr.tick(t, DT)
        pairs = mon.pairs(robot.capsule_points(q), person, zero, zero)
        toward = pairs.toward(robot.capsule_points(q), robot.capsule_points(res.q_cmd), DT)
        fastest = max(fastest, float((toward - pairs.v_allow)[pairs.v_allow >= 0].max()))
        limited += res.ssm is SSMState.LIMITED
        closest = min(closest, res.clearance.distance)
        q = res.q_cmd
    assert limited > 0 and closest < 0.04            # it did come close, slowed down
    assert fastest <= 1e-3                            # m/s beyond the bound (first order in the step)


# -- backing away ------------------------------------------------------------------------
def _approach(robot, start, velocity, schedule, ssm=P, goal=None):
    """Closed loop: IKTracker -> JointTracker (the mock arm's speed and acceleration limits)
    -> /joint_states; the hand moves with ``velocity`` [m/s] while schedule(t) is 1, back
    while it is -1, stands while 0, sampled at 29 Hz with its measured twist. Returns the
    ticks' results, the true clearance of the arm (at its measured q) and the arm."""
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(predict_person=True, ssm=ssm), (HAND,))
    lim = robot.limits
    arm = JointTracker(Q0, lim.velocity, lim.acceleration, lim.lower, lim.upper)
    goal = robot.tcp_position(Q0) if goal is None else goal
    for k in range(3):
        tr.set_joints(Q0, (k - 2) * DT, (k - 2) * DT)
    hand = np.asarray(start, float).copy()
    out, clear = [], []
    for k in range(int(round(schedule.duration / DT))):
        t = k * DT
        sign = schedule(t)
        hand = hand + sign * np.asarray(velocity) * DT
        tr.set_joints(arm.q, t, t)
        tr.set_target(goal, None, t, t)
        if k % SAMPLE_EVERY == 0:
            tr.set_person('right_hand', hand, t, t)
            tr.set_person_twist('right_hand', sign * np.asarray(velocity), t, t)
        res = tr.tick(t, DT)
        arm.command(res.q_cmd)
        arm.step(DT)
        out.append((t, res))
        clear.append(_true_clearance(robot, arm.q, hand))
    return out, np.array(clear), arm


class Phases:
    """1 (approach) until t1, 0 (stand) until t2, -1 (leave) until t3, then 0."""

    def __init__(self, t1, t2=None, t3=None, duration=None):
        self.t1, self.t2 = t1, t1 if t2 is None else t2
        self.t3 = self.t2 if t3 is None else t3
        self.duration = duration or self.t3 + 1.0

    def __call__(self, t):
        return 1.0 if t < self.t1 else 0.0 if t < self.t2 else -1.0 if t < self.t3 else 0.0


def _onto(robot, link, frac, normal, distance):
    """A hand start ``distance`` [m] from the surface of ``link`` (chain segment index) at
    ``frac`` of its length, along ``normal``, and the unit velocity direction onto it."""
    pts = robot.capsule_points(Q0)
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    e = pts[link + 1] - pts[link]
    n = n - (n @ e) / (e @ e) * e
    n /= np.linalg.norm(n)
    on = pts[link] + frac * e
    return on + n * (robot.link_radius + HAND.radius + distance), -n


def test_a_hand_approaching_a_resting_arm_makes_it_back_away_then_tracking_resumes():
    """A hand comes down onto the forearm of an arm holding its pose at 0.3 m/s, stands,
    then leaves: the arm backs away (the target released, said in the status), stops backing
    away once the hand stands, never touches it, and returns to its target after."""
    robot = _robot()
    start, direction = _onto(robot, 3, 0.5, [0.0, 0.0, 1.0], 0.2)
    phases = Phases(1.0, 1.8, 2.8, 4.5)
    out, clear, arm = _approach(robot, start, 0.3 * direction, phases)
    backing = [(t, r) for t, r in out if r.ssm is SSMState.BACKING_AWAY]
    assert backing and all(r.state == 'holding' and r.reason == 'backing away from right_hand'
                           and r.ssm_part == 'right_hand' for _, r in backing)
    moved = max(float(np.abs(r.q_cmd - Q0).max()) for _, r in backing)
    assert moved > 0.1                                       # rad: it got out of the way
    assert clear.min() >= 0.0                                 # never touched
    standing = [r for t, r in out if phases.t1 + 0.3 < t < phases.t2]
    assert standing and not any(r.ssm is SSMState.BACKING_AWAY for r in standing)
    t_end, last = out[-1]
    assert last.state == 'running' and last.ssm is not SSMState.BACKING_AWAY
    np.testing.assert_allclose(robot.tcp_position(arm.q), robot.tcp_position(Q0), atol=0.005)


def test_without_ssm_the_same_hand_runs_into_the_resting_arm():
    """The scene of the test above is a collision course: the clearance stop alone lets the
    hand into the arm."""
    robot = _robot()
    start, direction = _onto(robot, 3, 0.5, [0.0, 0.0, 1.0], 0.2)
    _, clear, _ = _approach(robot, start, 0.3 * direction, Phases(1.0, duration=1.5), ssm=None)
    assert clear.min() < -0.05


@pytest.mark.parametrize('link, frac, normal', [
    (2, 0.5, [0.0, 0.0, 1.0]),          # upper arm, from above
    (3, 0.3, [0.0, 1.0, 0.0]),          # forearm, from the side
    (3, 0.8, [0.0, -1.0, 0.3]),         # forearm near the wrist, from the other side
    (5, 0.5, [1.0, 0.0, 0.0]),          # wrist
])
@pytest.mark.parametrize('speed', [0.1, 0.2])
def test_a_hand_slower_than_the_retreat_speed_never_touches_the_arm(link, frac, normal, speed):
    """Hands at and below the spoon's largest retreat speed (feeding beta_max, 0.2 m/s)
    driving 10 cm into any link of a resting arm: the whole arm keeps clear, closed loop."""
    robot = _robot()
    start, direction = _onto(robot, link, frac, normal, 0.15)
    out, clear, _ = _approach(robot, start, speed * direction, Phases(0.25 / speed, duration=0.25 / speed + 0.5))
    assert any(r.ssm is SSMState.BACKING_AWAY for _, r in out)
    assert clear.min() >= 0.0, f'clearance {clear.min():.4f} m'


def test_it_backs_away_while_the_target_is_stale_but_not_on_stale_person_data():
    """No target (it went stale): a hand coming at the resting arm still makes it back away;
    with the hand's stream stale, nothing moves (the arm cannot know where the hand is)."""
    robot = _robot()
    start, direction = _onto(robot, 3, 0.5, [0.0, 0.0, 1.0], 0.02)
    for stale_hand in (False, True):
        tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(predict_person=True), (HAND,))
        for k in range(3):
            tr.set_joints(Q0, (k - 2) * DT, (k - 2) * DT)
        tr.set_target(robot.tcp_position(Q0), None, 0.0, 0.0)
        t = 1.0                                          # the target is 1 s old: stale
        tr.set_joints(Q0, t, t)
        stamp = t - 1.0 if stale_hand else t
        tr.set_person('right_hand', start, stamp, t)
        tr.set_person_twist('right_hand', 0.3 * direction, stamp, t)
        res = tr.tick(t, DT)
        if stale_hand:
            assert res.state == 'holding' and res.ssm is not SSMState.BACKING_AWAY
            np.testing.assert_array_equal(res.q_cmd, Q0)
        else:
            assert res.reason == 'backing away from right_hand' and np.abs(res.q_cmd - Q0).max() > 0


def test_the_scalar_allowed_speed_is_the_array_one():
    """The float version the all-pairs bound uses against the array reference."""
    from assist_robot.separation import allowed_speed_scalar
    rng = np.random.default_rng(3)
    for p in (P, SSMParams(reaction_time_s=0.13, stop_decel_mps2=0.5, intrusion_m=0.02, uncertainty_m=0.0)):
        for d, v_h in zip(rng.uniform(-0.1, 1.0, 300), rng.uniform(0.0, 2.0, 300)):
            assert allowed_speed_scalar(d, v_h, p) == pytest.approx(float(allowed_speed(d, v_h, p)), abs=1e-12)
        assert allowed_speed_scalar(math.inf, 0.0, p) == math.inf
        assert math.isnan(allowed_speed_scalar(math.nan, 0.0, p))
