"""The planners' input streams and bounds: the person as measured passes, implausible
samples are refused, and a refusal holds the planner (X does not move) until the
stream has recovered."""
import math

import pytest

from assist_common.input_guard import InputGuard
from assist_common.params.registry import load_scenario
from assist_common.task_status import TaskState
from assist_planner import vec3
from assist_planner.feeding_controller import FeedingConfig, FeedingController, Obstacle
from assist_planner.planner_inputs import (ARM_AXIS, FEEDING_PARTS, HANDS, Plausibility, dressing_streams,
                                           feeding_streams, twist_stream)
from assist_planner.planner_run import PlannerRun
from human_sim.scene import HumanSim

B = Plausibility()
T0 = 500.0   # node-clock time of the task start [s]


def _feed_measured(task, scenario, overrides, until_s):
    """Every measured sample of the scenario through the planner's guard; the refusals."""
    p = load_scenario(task, scenario, overrides).params
    guard = InputGuard((feeding_streams if task == 'feeding' else dressing_streams)(p, B))
    human = HumanSim.for_task(task, p)
    refused = []
    for s in human.measured_until(until_s):
        now = T0 + s.t + 0.005                             # delivered 5 ms after the sample
        if task == 'feeding':
            items = [(part, s.position(part)) for part in FEEDING_PARTS]
            items += [(twist_stream(h), s.twists[h]) for h in HANDS]
        else:
            items = [(ARM_AXIS, s.paths['arm_axis'])]
        for name, value in items:
            if not guard.accept(name, T0 + s.t, value, now):
                refused.append((s.t, guard.last_reject))
    return refused, guard


@pytest.mark.parametrize('task, scenario, overrides', [
    ('feeding', 'moving_hand_f4', {}),                                    # fastest hand: 0.4 m/s
    ('feeding', 'moving_hand_f4', {'human.measurement.noise_std_m': 0.01}),
    ('feeding', 'two_hands', {'human.measurement.dropouts': [[1.0, 1.5]]}),
    ('dressing', 'dynamic_a1.5', {}),                                     # fastest arm
    ('dressing', 'dynamic_a1.5', {'measurement.noise_std_m': 0.005}),
])
def test_the_scenarios_person_as_measured_is_never_refused(task, scenario, overrides):
    refused, _ = _feed_measured(task, scenario, overrides, 12.0)
    assert refused == []


def test_hand_twist_is_optional_positions_required():
    p = load_scenario('feeding', 'no_obstacles').params
    specs = feeding_streams(p, B)
    assert set(specs) == {'head', 'right_hand', 'left_hand', 'right_hand_twist', 'left_hand_twist'}
    assert all(specs[part].required for part in FEEDING_PARTS)
    assert not any(specs[twist_stream(h)].required for h in HANDS)
    assert all(s.timeout_s == p.planner.input_timeout_s for s in specs.values())


def test_jump_tolerance_grows_with_the_measurement_noise():
    quiet = B.position(0.5, 0.0)
    noisy = B.position(0.5, 0.01)
    axis = B.position(0.5, 0.01, points=4)
    assert quiet.jump_tol == pytest.approx(0.05)
    assert noisy.jump_tol == pytest.approx(0.05 + 6 * math.sqrt(6) * 0.01)
    assert axis.jump_tol == pytest.approx(0.05 + 6 * math.sqrt(24) * 0.01)
    assert len(axis.box[0]) == 12


def _feeding_guard():
    return InputGuard(feeding_streams(load_scenario('feeding', 'no_obstacles').params, B), resume_after=3)


GOOD = {'head': (0.0, 0.0, 0.6), 'right_hand': (0.35, 0.0, 0.2), 'left_hand': (-0.35, 0.0, 0.2)}


@pytest.mark.parametrize('name, value, words', [
    ('head', (10.0, 0.0, 0.6), 'outside the plausible box'),  # 10 m away
    ('head', (0.0, 2.5, 0.6), 'jumps by'),                     # 2.5 m in 33 ms, inside the box
    ('right_hand', (0.35, 0.0, 0.2 + 0.2), 'jumps by'),        # 20 cm in 33 ms: 6 m/s
    ('left_hand', (-0.35, 0.0, -4.0), 'outside the plausible box'),
])
def test_implausible_positions_are_refused(name, value, words):
    g = _feeding_guard()
    for part, pos in GOOD.items():
        assert g.accept(part, T0, pos, T0)
    assert not g.accept(name, T0 + 1 / 30, value, T0 + 1 / 30)
    assert words in g.last_reject
    assert g.value(name) == GOOD[name]                       # the refused sample is not stored
    assert name in g.hold_reason(T0 + 1 / 30)


def test_a_far_first_sample_is_refused_by_the_box():
    g = _feeding_guard()
    assert not g.accept('head', T0, (0.0, 10.0, 0.6), T0)
    assert 'outside the plausible box' in g.last_reject


def test_twists_are_checked_and_a_refused_twist_holds():
    g = _feeding_guard()
    for part, pos in GOOD.items():
        assert g.accept(part, T0, pos, T0)
    assert g.hold_reason(T0) is None                          # no twist yet: optional
    assert g.accept('right_hand_twist', T0, (0.0, 0.0, 0.4), T0)
    assert not g.accept('right_hand_twist', T0 + 0.03, (0.0, 0.0, 9.0), T0 + 0.03)
    assert 'right_hand_twist' in g.hold_reason(T0 + 0.03)
    assert g.fresh_value('right_hand_twist', T0 + 0.03) is None


def test_a_stale_twist_is_not_used_and_does_not_hold():
    g = _feeding_guard()
    assert g.accept('right_hand_twist', T0, (0.0, 0.0, 0.4), T0)
    later = T0 + 0.6
    for part, pos in GOOD.items():
        assert g.accept(part, later, pos, later)
    assert g.hold_reason(later) is None
    assert g.fresh_value('right_hand_twist', later) is None


def test_after_a_refusal_the_planner_holds_until_the_stream_recovers():
    """The node's tick, without ROS: guard → run → controller. A 10 m jump of the head
    stops X at once (zero twist, last target, the reason), and X moves again only after
    ``resume_after`` good head samples — never on the samples from before the refusal."""
    p = load_scenario('feeding', 'no_obstacles').params
    guard = _feeding_guard()
    run = PlannerRun(p.time_limit_s, 0.1)
    ctrl = FeedingController(FeedingConfig.from_params(p))
    radii = {part: getattr(p.human, part).radius for part in FEEDING_PARTS}
    x = vec3.as_vec(p.path.start)
    trace = []

    def tick(now):
        nonlocal x
        hold = guard.hold_reason(now)
        k = run.tick(now, now - T0, hold)
        u = vec3.ZERO
        if k.running and k.dt > 0:
            pos = {part: guard.value(part) for part in FEEDING_PARTS}
            hands = [Obstacle(pos[h], radii[h]) for h in HANDS]
            x, u, _ = ctrl.step(x, hands, Obstacle(pos['head'], radii['head']), k.dt)
        trace.append((k.state, k.reason, x, u))

    def sample(now, head=GOOD['head']):
        for part, pos in GOOD.items():
            guard.accept(part, now, head if part == 'head' else pos, now)

    now = T0
    for i in range(30):                       # 0.3 s running: samples at 100 Hz, ticks at 100 Hz
        sample(now)
        tick(now)
        now += 0.01
    assert trace[-1][0] is TaskState.RUNNING and vec3.norm(trace[-1][3]) > 0
    x_before = x
    sample(now, head=(10.0, 0.0, 0.6))        # the jump
    tick(now)
    state, reason, x_held, u_held = trace[-1]
    assert state is TaskState.HOLDING and 'head' in reason and u_held == vec3.ZERO and x_held == x_before
    for i in range(2):                        # two good samples: still holding
        now += 0.01
        sample(now)
        tick(now)
        assert trace[-1][0] is TaskState.HOLDING and trace[-1][2] == x_before
    now += 0.01
    sample(now)                               # the third: resumes, with one tick's step
    tick(now)
    assert trace[-1][0] is TaskState.RUNNING
    assert 0 < vec3.norm(vec3.sub(trace[-1][2], x_before)) <= p.planner.gamma_max * 0.01 + 1e-12
