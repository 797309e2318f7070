"""Ours beside the thesis's loop: the detour around a hand on A-B, the blocked goal, the
approach limit, the hand filter."""

import math

import pytest
from hypothesis import given, settings, strategies as st

from assist_common.params.registry import load_scenario
from assist_common.task_status import TaskState
from assist_planner import detour, feeding_sim, vec3
from assist_planner.approach_limit import approach_speed, limit_approach
from assist_planner.feeding_controller import FeedingConfig, FeedingController, Obstacle
from assist_planner.planner_run import PlannerRun

OURS = {'planner.detour': True, 'planner.approach_limit': True}
NO_ESCAPE = {'planner.escape_k': 1000, 'time_limit_s': 20.0}
HEAD = Obstacle((0.0, 0.0, 0.6), 0.1)
A, B = (0.0, 0.7, 0.3), (0.0, 0.18, 0.6)


def _ctrl(**over):
    p = load_scenario('feeding', 'no_obstacles', {**OURS, **over}).params
    return FeedingController(FeedingConfig.from_params(p)), p


# --- the detour path ------------------------------------------------------------------
def test_plan_is_straight_when_clear():
    assert detour.plan(A, B, [detour.KeepOut((0.35, 0.0, 0.2), 0.125)]) == [A, B]


def test_plan_goes_around_a_sphere_on_the_segment():
    keep = [detour.KeepOut((0.0, 0.44, 0.45), 0.125), detour.KeepOut(HEAD.center, 0.15)]
    path = detour.plan(A, B, keep)
    assert path is not None and len(path) >= 3 and path[0] == A and path[-1] == B
    for a, b in zip(path, path[1:]):
        for k in keep:
            assert detour.segment_distance(a, b, k.center) >= k.radius - 1e-9
    assert detour.path_length(path) < 1.6 * vec3.norm(vec3.sub(B, A))


def test_plan_from_inside_a_margin_does_not_go_deeper():
    """A hand came to 3 cm of X, right on the line to B (X inside its 5 cm planning margin):
    the path leaves along or away from it, not straight through it."""
    x = (0.0, 0.5, 0.4)
    v = vec3.unit(vec3.sub(B, x))
    hand = vec3.add(x, vec3.scale(v, 0.075 + 0.03))
    keep = [detour.KeepOut(hand, 0.125), detour.KeepOut(HEAD.center, 0.15)]
    path = detour.plan(x, B, keep)
    assert path is not None and len(path) >= 3
    first = vec3.unit(vec3.sub(path[1], x))
    assert vec3.dot(first, vec3.unit(vec3.sub(hand, x))) <= 1e-6      # not toward the hand
    for a, b in zip(path[1:], path[2:]):
        assert detour.segment_distance(a, b, hand) >= 0.125 - 1e-9


def test_detour_gets_around_a_hand_on_AB_where_the_field_stalls():
    """hand_on_AB without the escape loop: the thesis's field stalls in front of the hand
    (the aligned case); with the detour the spoon goes around it, never inside its margin."""
    thesis = feeding_sim.simulate(load_scenario('feeding', 'hand_on_AB', NO_ESCAPE).params).metrics
    ours = feeding_sim.simulate(load_scenario('feeding', 'hand_on_AB', {**NO_ESCAPE, **OURS}).params).metrics
    assert not thesis['success'] and thesis['final_distance_m'] > 0.1
    assert ours['success'] and not ours['collision'] and ours['escape_activations'] == 0
    assert ours['min_clearance_hand_m'] > 0.02 and ours['detour_s'] > 0.0
    assert ours['completion_time_s'] < 20.0


def test_detour_reaches_B_past_a_hand_near_B():
    """hand_critical: the thesis fails (β at B exceeds γ_min); the progress floor gets there."""
    thesis = feeding_sim.simulate(load_scenario('feeding', 'hand_critical').params).metrics
    ours = feeding_sim.simulate(load_scenario('feeding', 'hand_critical', OURS).params).metrics
    assert not thesis['success']
    assert ours['success'] and ours['min_clearance_hand_m'] > 0.02


# --- the blocked goal -----------------------------------------------------------------
def test_blocked_goal_holds_off_the_hand_and_resumes_when_it_leaves():
    ctrl, p = _ctrl()
    other = Obstacle((-0.35, 0.0, 0.2), 0.075)
    on_b = Obstacle((0.0, 0.2, 0.56), 0.075)            # B 4.5 cm inside its surface
    away = Obstacle((0.35, 0.0, 0.2), 0.075)
    x, dt, t = A, 0.01, 0.0
    states, trail = [], []
    while t < 15.0:                                     # the hand sits on B
        x, u, info = ctrl.step(x, [on_b, other], HEAD, dt)
        states.append(info.blocked)
        trail.append(x)
        gap = vec3.norm(vec3.sub(x, on_b.center)) - on_b.radius
        assert gap > p.robot.min_clearance_m
        t += dt
    assert all(states[1:]) and ctrl.block.blocked and not ctrl.reached(x)
    assert 'blocked' in ctrl.block.reason('right_hand') and 'right_hand' in ctrl.block.reason('right_hand')
    assert ctrl.block.blocked_s == pytest.approx(15.0, abs=0.02)
    last = trail[-100:]                                 # it holds: no creeping toward B in the last second
    assert max(vec3.norm(vec3.sub(q, last[0])) for q in last) < 0.002
    assert vec3.norm(vec3.sub(B, last[-1])) >= vec3.norm(vec3.sub(B, last[0])) - 0.001
    while t < 30.0 and not ctrl.reached(x):             # the hand leaves
        x, u, info = ctrl.step(x, [away, other], HEAD, dt)
        t += dt
    assert ctrl.reached(x) and not ctrl.block.blocked and ctrl.block.episodes == 1


def test_planner_run_reports_blocked_and_keeps_running():
    run = PlannerRun(10.0, 0.1)
    run.tick(0.0, 0.0, None)
    assert run.tick(0.05, 0.05, None).running
    run.block('goal B blocked: inside the keep-out of the right_hand', 0.05)
    assert run.state is TaskState.BLOCKED and run.state.level == 1 and not run.ended
    assert 'right_hand' in run.reason and run.blocked_s == pytest.approx(0.05)
    assert run.tick(0.1, 0.1, None).state is TaskState.RUNNING     # a tick later: the rules again
    run.tick(0.2, 10.5, None)
    assert run.state is TaskState.FAILED                            # blocked to the time limit: failed


def test_sim_reports_a_goal_blocked_for_the_whole_run():
    over = {**OURS, 'time_limit_s': 10.0, 'human.right_hand.center': [0.0, 0.2, 0.56]}
    m = feeding_sim.simulate(load_scenario('feeding', 'no_obstacles', over).params).metrics
    assert not m['success'] and not m['collision'] and m['blocked_at_end']
    assert m['blocked_s'] == pytest.approx(10.0, abs=0.2) and 'right_hand' in m['blocked_reason']
    assert m['min_clearance_hand_m'] > 0.02


# --- never toward a nearby hand -------------------------------------------------------
vecs = st.tuples(*[st.floats(-1.0, 1.0)] * 3)


@settings(max_examples=300, deadline=None)
@given(x=vecs, u=vecs, c1=vecs, c2=vecs, r=st.floats(0.01, 0.2))
def test_approach_limit_never_steps_toward_an_obstacle_within_the_margin(x, u, c1, c2, r):
    obs = [(c1, r), (c2, r)]
    u2, _ = limit_approach(x, u, obs, 0.02, 0.25)
    for c, rad in obs:
        d = vec3.norm(vec3.sub(c, x)) - rad
        if vec3.norm(vec3.sub(c, x)) > 0:
            assert approach_speed(x, u2, c) <= max(d - 0.02, 0.0) / 0.25 + 1e-9
    assert vec3.norm(u2) <= vec3.norm(u) + 1e-12


def test_spoon_never_steps_toward_a_hand_it_is_within_the_margin_of():
    """X squeezed between two hands 1.5 cm from either, their axis tilted toward B: their
    repulsions cancel, so the thesis's loop moves X toward one of them at γ (v·n); ours
    never moves toward a hand closer than the margin (robot.min_clearance_m, 2 cm)."""
    x = (0.0, 0.5, 0.4)
    v = vec3.unit(vec3.sub(B, x))
    e = vec3.unit(vec3.add(v, (1.0, 0.0, 0.0)))
    hands = [Obstacle(vec3.add(x, vec3.scale(e, 0.075 + 0.015)), 0.075),
             Obstacle(vec3.sub(x, vec3.scale(e, 0.075 + 0.015)), 0.075)]
    thesis = FeedingController(FeedingConfig.from_params(load_scenario('feeding', 'no_obstacles').params))
    ours, _ = _ctrl()
    toward = {}
    for name, ctrl in (('thesis', thesis), ('ours', ours)):
        u, _ = ctrl.velocity(x, hands, HEAD, 0.01)
        toward[name] = max(approach_speed(x, u, h.center) for h in hands)
        if name == 'ours':
            assert vec3.norm(u) > 0.01           # it still moves: along the gap, not into a hand
    assert toward['thesis'] > 0.05
    assert toward['ours'] <= 1e-9


def test_slow_hand_on_the_path_is_passed_beyond_the_planning_margin():
    """A hand on A-B moving at 0.1 m/s (below β_max), sensed at 30 Hz with 50 ms latency:
    the thesis's field brushes past it at 2.4 cm from its surface; ours keeps the planning
    keep-out (5 cm) around it, beyond the sensing error."""
    over = {'human.right_hand.center': [0.0, 0.42, 0.46],
            'human.right_hand.motion.kind': 'sine_z', 'human.right_hand.motion.amplitude_m': 0.05,
            'human.right_hand.motion.frequency': 2.0,
            'human.measurement.in_sim': True, 'human.measurement.latency_s': 0.05, 'dt': 0.01}
    thesis = feeding_sim.simulate(load_scenario('feeding', 'hand_on_AB', over).params).metrics
    ours = feeding_sim.simulate(load_scenario('feeding', 'hand_on_AB', {**over, **OURS}).params).metrics
    assert thesis['min_clearance_hand_m'] < 0.03
    assert ours['success'] and ours['min_clearance_hand_m'] > 0.05


# --- the hand filter ------------------------------------------------------------------


def test_spoon_gets_into_the_free_windows_of_a_hand_oscillating_through_the_goal():
    """A hand swinging ±5 cm through B's keep-out, free near one end of its swing for ~2 s of
    each 5.3 s: waiting 5 cm back and creeping in at γ_min (the field's β of the hand 3–5 cm
    away cancels γ there) never reaches B; waiting 1 cm beyond the keep-out and entering at the
    entry speed while the hand recedes does, and never closer than the clearance margin."""
    over = {**OURS, 'dt': 0.01, 'time_limit_s': 30.0, 'planner.tool_body': True,
            'human.left_hand.center': [0.035, 0.153, 0.534],
            'human.left_hand.motion.kind': 'sine_z', 'human.left_hand.motion.amplitude_m': 0.051,
            'human.left_hand.motion.frequency': 1.18}
    for standoff, entry, ok in ((0.05, 0.0, False), (0.01, 0.05, True)):
        p = load_scenario('feeding', 'no_obstacles',
                          {**over, 'planner.hold_standoff_m': standoff, 'planner.entry_speed_mps': entry}).params
        m = feeding_sim.simulate(p).metrics
        assert m['blocked_episodes'] >= 1 and not m['collision']
        assert m['success'] is ok, (standoff, entry, m['final_distance_m'])
        assert m['min_clearance_hand_m'] > p.robot.min_clearance_m


def test_entry_floor_yields_to_a_hand_closing_on_the_spoon():
    """Beside a free goal a hand hovers near, the floor along v is the entry speed while the hand
    recedes; a hand closing on X faster than β_max / 2 gets back the field's retreat (γ_min)."""
    ctrl, p = _ctrl(**{'planner.entry_speed_mps': 0.05})
    x = (0.0, 0.24, 0.56)                                 # 7 cm short of B
    c = (0.0, 0.18, 0.6 + 0.075 + 0.03)                   # the hand's surface 3 cm above B
    along = []
    for vz in (0.15, -0.15):                              # receding from X, then closing on it
        ctrl.reset()
        hand = Obstacle(c, 0.075, (0.0, 0.0, vz))
        u, info = ctrl.velocity(x, [hand], HEAD, 0.01)
        assert not info.blocked
        along.append(vec3.dot(u, vec3.unit(vec3.sub(B, x))))
    assert along[0] == pytest.approx(0.05, abs=1e-9)
    assert along[1] < 0.05 - 1e-3


# --- a goal blocked a moment ago, the hold point followed -------------------------------


def test_goal_block_counts_the_time_since_the_goal_was_last_blocked():
    from assist_planner.goal_block import GoalBlock
    blk = GoalBlock(0.02, 0.01, 0.01)
    assert blk.free_s == math.inf                      # never blocked
    blk.update(B, [(B, 0.075)], 0.01)
    assert blk.blocked and blk.free_s == 0.0
    for _ in range(50):
        blk.update(B, [((0.0, 0.18, 1.0), 0.075)], 0.01)
    assert not blk.blocked and blk.free_s == pytest.approx(0.5)
    blk.reset()
    assert blk.free_s == math.inf


def _along_goal(ctrl, x, hands):
    u, info = ctrl.velocity(x, hands, HEAD, 0.01)
    assert not info.blocked
    return vec3.dot(u, vec3.unit(vec3.sub(B, x)))


def test_a_goal_blocked_a_moment_ago_is_entered_at_the_entry_speed():
    """A hand that blocked B and swung 40 cm away leaves B free and far from contested in
    space; for ``entry_memory_s`` after the block the spoon 3 cm short of B still enters at the
    entry speed (the thesis's γ there is about γ_min), also while the hand comes back, if it is
    too far to reach the spoon's keep-out before the spoon reaches B; after that, γ again."""
    far = (0.0, 0.18, 1.0)                              # 40 cm above B
    x = (0.0, 0.21, 0.6)
    for memory in (0.0, 1.0):
        ctrl, p = _ctrl(**{'planner.entry_memory_s': memory, 'planner.entry_speed_mps': 0.1})
        ctrl.block.update(B, [(B, 0.075)], 0.01)           # blocked a tick ago
        along = _along_goal(ctrl, x, [Obstacle(far, 0.075, (0.0, 0.0, -0.15))])   # coming back
        if memory == 0.0:
            assert along < 0.05
            continue
        assert along == pytest.approx(0.1, abs=1e-9)
        for _ in range(100):                            # 1 s later: the memory is over
            ctrl.velocity(x, [Obstacle(far, 0.075, (0.0, 0.0, 0.0))], HEAD, 0.01)
        assert _along_goal(ctrl, x, [Obstacle(far, 0.075, (0.0, 0.0, 0.0))]) < 0.05


def test_the_hold_point_is_followed_at_the_entry_speed():
    """While B is blocked the spoon heads for the hold point at min(entry speed, distance /
    0.5 s) with ``hold_follow`` (the thesis's γ near B, γ_min, without), unless a hand closes
    on it."""
    hand = Obstacle((0.0, 0.18, 0.6 + 0.09), 0.075, (0.0, 0.0, 0.0))   # 9 cm above B: blocked
    x = (0.0, 0.18 + 0.03, 0.6 - 0.03)                                # 4 cm from B, 3 cm from H
    speeds = []
    for follow in (False, True):
        ctrl, p = _ctrl(**{'planner.hold_follow': follow, 'planner.entry_speed_mps': 0.1})
        u, info = ctrl.velocity(x, [hand], HEAD, 0.01)
        assert info.blocked
        speeds.append(vec3.dot(u, vec3.unit(vec3.sub(info.waypoint, x))))
    assert speeds[1] > speeds[0] + 0.02
    ctrl, p = _ctrl(**{'planner.hold_follow': True, 'planner.entry_speed_mps': 0.1})
    closing = Obstacle(hand.center, hand.radius, (0.0, 0.15, -0.15))
    u, info = ctrl.velocity(x, [closing], HEAD, 0.01)
    assert vec3.dot(u, vec3.unit(vec3.sub(info.waypoint, x))) < speeds[1] - 0.02


def test_spoon_gets_in_between_two_hands_swinging_through_the_goal():
    """Two hands swinging ±20 cm through B at 1.5 rad/s, 0.3 m/s peak (the truth, no sensing
    error): B is free only in short windows between their passes. Remembering that a hand
    blocked B (contested for ``entry_memory_s`` after), following the hold point and entering
    at 0.1 m/s gets the spoon in; without, it is pushed back each time and ends short after
    20 s."""
    over = {**OURS, 'planner.tool_body': True, 'dt': 0.01, 'time_limit_s': 20.0,
            'human.right_hand.center': [-0.055, 0.16, 0.42], 'human.left_hand.center': [0.097, 0.15, 0.472]}
    for side in ('right', 'left'):
        over.update({f'human.{side}_hand.motion.kind': 'sine_z', f'human.{side}_hand.motion.amplitude_m': 0.2,
                     f'human.{side}_hand.motion.frequency': 1.5})
    runs = {}
    for name, opts in (('without', {'planner.entry_memory_s': 0.0, 'planner.hold_follow': False}),
                       ('with', {'planner.entry_memory_s': 5.0, 'planner.hold_follow': True})):
        p = load_scenario('feeding', 'no_obstacles', {**over, **opts, 'planner.entry_speed_mps': 0.1}).params
        runs[name] = feeding_sim.simulate(p).metrics
    assert not runs['without']['success'] and runs['without']['blocked_episodes'] >= 4
    assert runs['with']['success'] and not runs['with']['collision']


def test_the_followed_detour_is_kept_while_a_hand_swings_beside_it():
    """Two hands swinging ±15.5 cm at 1.9 rad/s on either side of A-B near A (the truth, no
    sensing error). The shortest path around them flips from one side to the other as they
    swing; re-planned each 0.1 s without hysteresis, the spoon turns with it and is still at A
    after 40 s. Keeping the followed path while it is clear and at most 1.1 times as long as
    the newest gets it to B, touching neither hand."""
    over = {**OURS, 'planner.tool_body': True, 'planner.hand_filter': 'kalman', 'dt': 0.01,
            'human.right_hand.center': [-0.0064, 0.5997, 0.4555], 'human.left_hand.center': [0.0843, 0.4493, 0.4979]}
    for side in ('right', 'left'):
        over.update({f'human.{side}_hand.motion.kind': 'sine_z', f'human.{side}_hand.motion.amplitude_m': 0.155,
                     f'human.{side}_hand.motion.frequency': 1.895})
    runs = {h: feeding_sim.simulate(load_scenario('feeding', 'no_obstacles',
                                                  {**over, 'planner.detour_hysteresis': h}).params).metrics
            for h in (0.0, 0.1)}
    assert not runs[0.0]['success'] and runs[0.0]['final_distance_m'] > 0.5
    assert runs[0.1]['success'] and not runs[0.1]['collision'] and runs[0.1]['min_clearance_hand_m'] > 0.0


def test_a_blocked_path_or_a_much_longer_one_is_replaced():
    """The followed path stays only while every leg from X is clear and it is at most
    (1 + detour_hysteresis) times as long as the new plan."""
    ctrl, _ = _ctrl(**{'planner.detour_hysteresis': 0.25})
    x, goal = (0.0, 0.7, 0.3), B
    side = [x, (0.2, 0.45, 0.45), goal]
    ctrl.path = list(side)
    straight = [x, goal]
    length = detour.path_length(straight)
    assert ctrl._keeps_path(x, goal, [x, (0.15, 0.45, 0.45), goal], [])          # about as long
    assert detour.path_length(side) <= 1.25 * length and ctrl._keeps_path(x, goal, straight, [])
    hand_on_leg = detour.KeepOut((0.1, 0.575, 0.375), 0.05)
    assert not ctrl._keeps_path(x, goal, straight, [hand_on_leg])                 # blocked leg
    far = [x, (0.6, 0.45, 0.45), goal]
    ctrl.path = far
    assert not ctrl._keeps_path(x, goal, straight, [])                            # much longer
    ctrl.path = side
    assert not ctrl._keeps_path(x, (0.0, 0.3, 0.6), straight, [])                 # another target
    off, _ = _ctrl(**{'planner.detour_hysteresis': 0.0})
    off.path = list(side)
    assert not off._keeps_path(x, goal, straight, [])


def test_a_blocked_goal_is_free_again_block_release_m_beyond_the_keep_out():
    """A hand resting at the border of B's keep-out: blocked below it, free again only
    ``block_release_m`` beyond it (6 mm: measurement noise on a filtered hand), or 1 cm."""
    for release in (0.006, 0.01):
        ctrl, p = _ctrl(**{'planner.block_release_m': release})
        keep = 0.075 + p.robot.min_clearance_m
        assert ctrl.block.release == release
        for gap, blocked in ((-0.001, True), (0.004, True), (0.008, release > 0.008), (0.011, False)):
            hand = (B[0], B[1], B[2] - keep - gap)
            ctrl.block.update(B, [(hand, 0.075)], 0.01)
            assert ctrl.block.blocked is blocked, (release, gap)
