"""The glass loop of slosh_mpc without ROS: GlassLoop against the GlassPlant core, on
simulated time (plant 500 Hz, MPC 100 Hz, reference 10 Hz, as the graph runs them)."""
import math

import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_common.task_status import TaskState
from assist_mpc.cart_pendulum import CartPendulum
from assist_mpc.glass_loop import GlassLimits, GlassLoop, LoopConfig, default_force_limit
from assist_mpc.glass_plant import GlassPlant
from assist_mpc.glass_settle import GlassSettle
from assist_mpc.slosh_mpc import MpcSettings, SloshMpc

P = load_scenario('glass', 'step').params
MODEL = CartPendulum.from_params(P)
T0 = 100.0                      # stamp of the task start, s
PLANT_DT = 0.002
A_SAFE = 0.25 * MODEL.g * math.tan(MODEL.theta_max)
# The hold prescribes the glass a deceleration of at most a_safe and pays whatever force
# that takes against the water (glass_brake.py): bounded by the loop's force limit, not by
# (M + m) a_safe, which a swinging water overpowers.
BRAKE_MAX = default_force_limit(MODEL)
SPEED_TOL = 0.005               # m/s: the glass never speeds up while it holds


def make_loop(params=P, **limits) -> GlassLoop:
    model = CartPendulum.from_params(params)
    mpc = SloshMpc(model, MpcSettings.from_params(params, model))
    return GlassLoop(model, mpc, LoopConfig.from_params(params, 0.2),
                     GlassLimits.from_model(model, params.mpc.v_max, **limits), GlassSettle())


def step_ref(t):
    return (1.0 if t >= 0 else 0.0), 0.0


class Rig:
    """Plant, loop and reference on one simulated clock. ``ref(t)`` -> (z, v) or None (no
    sample); ``state_msg(k, now, s)`` -> (stamp, names, position, velocity) or None (no
    sample); ``ref_bad(t)`` -> a reason to refuse the reference sample at t (frame, NaN)."""

    def __init__(self, loop=None, ref=step_ref, state_msg=None, ref_bad=None, twist_bad=None):
        self.loop = loop or make_loop()
        self.plant = GlassPlant(MODEL)
        self.ref, self.state_msg, self.ref_bad, self.twist_bad = ref, state_msg, ref_bad, twist_bad
        self.k = 0
        self.log = []            # (t, state, reason, F, plant state)
        self.accepted_states = []

    def run(self, seconds):
        for _ in range(int(round(seconds / PLANT_DT))):
            k = self.k
            now = T0 - 0.5 + k * PLANT_DT
            t = now - T0
            s = self.plant.step(now)
            if self.state_msg is None:
                msg = (now, ['glass_x', 'slosh_theta'], [s[0], s[2]], [s[1], s[3]])
            else:
                msg = self.state_msg(k, now, s)
            if msg is not None:
                self.accepted_states.append(self.loop.glass_joint_state(msg[0], msg[1], msg[2], msg[3], now))
            if k % 50 == 0:
                if self.ref_bad is not None and self.ref_bad(t):
                    self.loop.reject('reference', self.ref_bad(t))
                else:
                    r = self.ref(t)
                    if r is not None:
                        self.loop.reference(now, r[0], now)
                        if self.twist_bad is not None and self.twist_bad(t):
                            self.loop.reject('twist', 'twist is not finite: [nan, 0.0, 0.0]')
                        else:
                            self.loop.reference_twist(now, r[1], now)
            if k % 5 == 0:
                out = self.loop.tick(now, t if t >= 0 else None)
                if out.force is not None:
                    assert math.isfinite(out.force)
                    self.plant.command(now, out.force, now)
                self.log.append((t, out.state, out.reason, out.force, s.copy()))
            self.k += 1
        return self

    def states(self, t_from=-1e9, t_to=1e9):
        return [r[1] for r in self.log if t_from <= r[0] < t_to]

    def plant_log(self, t_from=-1e9, t_to=1e9):
        return np.array([r[4] for r in self.log if t_from <= r[0] < t_to])

    def forces(self, t_from=-1e9, t_to=1e9):
        return np.array([r[3] for r in self.log if t_from <= r[0] < t_to and r[3] is not None])


def test_waits_for_the_start_and_sends_nothing_before():
    out = make_loop().tick(T0 - 1.0, None)
    assert out.state is TaskState.WAITING and out.force is None and out.estimate is None


def test_step_arrives_without_spilling_and_reports_done():
    rig = Rig().run(10.0)
    xs = rig.plant_log()
    assert np.max(np.abs(xs[:, 2])) < MODEL.theta_max
    assert np.max(np.abs(xs[:, 1])) <= 0.5 * 1.05
    assert abs(xs[-1, 0] - 1.0) < 0.02
    assert rig.states()[-1] is TaskState.DONE
    assert 'failed' not in rig.states() and TaskState.HOLDING not in rig.states(0.1)
    st = rig.loop.status()
    assert st.rejected_inputs == 0 and st.values['solve_time_p99_ms'] > 0
    assert st.values['mpc_steps'] > 800 and st.values['fallbacks'] <= 0.01 * st.values['mpc_steps']


def test_delay_compensation_propagates_the_measured_state_to_now():
    loop = make_loop()
    loop.reference(T0, 1.0, T0)
    loop.reference_twist(T0, 0.0, T0)
    s = np.array([0.1, 0.3, 0.05, -0.2])
    loop.glass_state(T0 - 0.004, s, T0)
    loop.f_sent = 0.8
    out = loop.tick(T0 + 0.006, 0.006)
    assert np.allclose(out.estimate, MODEL.rk4(s, 0.8, 0.01, 6), atol=1e-9)
    assert out.state is TaskState.RUNNING


def run_until_moving(rig, v=0.3):
    """Run the step until the glass moves faster than v (m/s); returns the time."""
    while True:
        rig.run(0.01)
        if rig.plant.s[1] > v:
            return rig.log[-1][0]


def assert_resumed_and_arrived(rig, t_from):
    assert TaskState.HOLDING not in rig.states(t_from)
    assert set(rig.states(t_from)) <= {TaskState.RUNNING, TaskState.DONE}
    xs = rig.plant_log()
    assert np.max(np.abs(xs[:, 2])) < MODEL.theta_max
    assert abs(xs[-1, 0] - 1.0) < 0.05


def assert_never_faster(xs):
    speed = np.abs(xs[:, 1])
    assert np.all(speed[1:] <= np.minimum.accumulate(speed)[:-1] + SPEED_TOL)   # |v| never grows


def assert_braked_to_rest(rig, t_from):
    xs = rig.plant_log(t_from)
    F = rig.forces(t_from)
    assert np.max(np.abs(xs[:, 2])) < MODEL.theta_max
    assert np.max(np.abs(F)) <= BRAKE_MAX + 1e-9                   # within the force bound
    assert_never_faster(xs)
    v0, x0 = xs[0, 1], xs[0, 0]
    # stops, does not keep going: within the stopping distance at a_safe, plus what the
    # water's own momentum drags the glass on by once the glass alone is at rest
    assert np.max(xs[:, 0]) <= x0 + v0 ** 2 / (2 * A_SAFE) + 0.1
    assert abs(xs[-1, 1]) < 0.01                                   # at rest


def test_a_bad_reference_pose_makes_the_glass_decelerate_to_rest():
    bad_from = [None]

    def ref_bad(t):
        return 'frame_id is \'map\', expected \'world\'' if bad_from[0] is not None and t >= bad_from[0] else None

    rig = Rig(ref_bad=ref_bad)
    t_bad = run_until_moving(rig)
    bad_from[0] = t_bad
    rig.run(3.0)
    assert set(rig.states(t_bad + 0.11)) == {TaskState.HOLDING}
    assert 'reference' in rig.log[-1][2] and "frame_id is 'map'" in rig.log[-1][2]
    assert_braked_to_rest(rig, t_bad + 0.11)
    assert rig.loop.guard.rejected >= 20


def test_a_nan_reference_twist_holds_and_the_loop_resumes_after_three_good_ones():
    window = [None]

    def twist_bad(t):
        return window[0] is not None and window[0] <= t < window[0] + 1.0

    rig = Rig(twist_bad=twist_bad)
    t_bad = run_until_moving(rig)
    window[0] = t_bad
    rig.run(1.0)
    assert set(rig.states(t_bad + 0.11, t_bad + 1.0)) == {TaskState.HOLDING}
    assert any('twist' in r[2] for r in rig.log[-50:])
    held = rig.plant_log(t_bad + 0.11, t_bad + 1.0)
    assert np.max(np.abs(held[:, 2])) < MODEL.theta_max and held[-1, 1] < held[0, 1]
    rig.run(8.0)
    assert TaskState.RUNNING in rig.states(t_bad + 1.25, t_bad + 1.4)    # 3 good samples at 10 Hz
    assert_resumed_and_arrived(rig, t_bad + 1.4)


def test_a_stale_reference_holds_within_its_timeout():
    stop = [None]

    def ref(t):
        return None if stop[0] is not None and t >= stop[0] else step_ref(t)

    rig = Rig(ref=ref)
    t_stop = run_until_moving(rig)
    stop[0] = t_stop
    rig.run(3.0)
    timeout = P.mpc.input_timeout_s
    assert set(rig.states(t_stop + timeout + 0.1)) == {TaskState.HOLDING}
    assert 'reference is stale' in rig.log[-1][2]
    assert_braked_to_rest(rig, t_stop + timeout + 0.1)


NAMES = ['glass_x', 'slosh_theta']
# each: (now, s, t_bad) -> (stamp, names, position, velocity), sent for 0.5 s from t_bad
BAD_SAMPLES = {
    'nan': lambda now, s, tb: (now, NAMES, [s[0], math.nan], [s[1], s[3]]),
    'inf_velocity': lambda now, s, tb: (now, NAMES, [s[0], s[2]], [math.inf, s[3]]),
    'names': lambda now, s, tb: (now, ['glass_y', 'slosh_theta'], [s[0], s[2]], [s[1], s[3]]),
    'length': lambda now, s, tb: (now, NAMES, [s[0]], [s[1], s[3]]),
    'backwards': lambda now, s, tb: (T0 + tb - 0.01, NAMES, [s[0], s[2]], [s[1], s[3]]),
    'future': lambda now, s, tb: (now + 1.0, NAMES, [s[0], s[2]], [s[1], s[3]]),
    'x_jump': lambda now, s, tb: (now, NAMES, [s[0] + 2.0, s[2]], [s[1], s[3]]),
    'theta_box': lambda now, s, tb: (now, NAMES, [s[0], 2.0], [s[1], s[3]]),
    'speed': lambda now, s, tb: (now, NAMES, [s[0], s[2]], [5.0, s[3]]),
}


def good_sample(now, s):
    return now, NAMES, [s[0], s[2]], [s[1], s[3]]


@pytest.mark.parametrize('kind', sorted(BAD_SAMPLES))
def test_a_bad_glass_state_is_refused_and_holds_without_spilling(kind):
    window = [None]           # the first bad plant step

    def state_msg(k, now, s):
        if window[0] is not None and window[0] <= k < window[0] + 250:
            return BAD_SAMPLES[kind](now, s, (window[0] - 1) * PLANT_DT - 0.5)
        return good_sample(now, s)

    rig = Rig(state_msg=state_msg)
    t_bad = run_until_moving(rig)
    window[0] = rig.k
    n_before = len(rig.accepted_states)
    rig.run(0.5)
    refused = rig.accepted_states[n_before:]
    assert len(refused) >= 240 and not any(refused)               # every bad sample refused
    assert set(rig.states(t_bad + 0.01, t_bad + 0.5)) == {TaskState.HOLDING}
    assert rig.loop.guard.rejected >= len(refused)
    assert rig.loop.state is not TaskState.FAILED                 # a bad sample is no spill
    held = rig.plant_log(t_bad + 0.01, t_bad + 0.5)
    F = rig.forces(t_bad + 0.01, t_bad + 0.5)
    assert np.max(np.abs(held[:, 2])) < MODEL.theta_max
    assert np.max(np.abs(F)) <= BRAKE_MAX + 1e-9
    assert_never_faster(held)                                     # decelerating from the first tick
    assert held[-1, 1] < 0.5 * held[0, 1]
    rig.run(8.0)                                                  # good samples again: resumes, arrives
    assert_resumed_and_arrived(rig, t_bad + 0.6)


def test_a_spike_in_theta_is_refused_and_no_spill_is_judged_on_it():
    spike = [None]

    def state_msg(k, now, s):
        if spike[0] is not None and k == spike[0]:
            return now, NAMES, [s[0], s[2] + 0.6], [s[1], s[3]]      # beyond theta_max, 2 ms
        return good_sample(now, s)

    rig = Rig(state_msg=state_msg)
    run_until_moving(rig)
    spike[0] = rig.k + 3
    rig.run(0.1)
    assert rig.accepted_states.count(False) == 1
    assert TaskState.HOLDING in rig.states() and TaskState.FAILED not in rig.states()
    assert rig.log[-1][1] is TaskState.RUNNING                    # resumed after 3 good samples


def test_without_glass_states_the_estimate_is_dead_reckoned_and_brakes():
    stop = [None]

    def state_msg(k, now, s):
        if stop[0] is not None and now - T0 >= stop[0]:
            return None
        return now, ['glass_x', 'slosh_theta'], [s[0], s[2]], [s[1], s[3]]

    rig = Rig(state_msg=state_msg)
    t_stop = run_until_moving(rig)
    stop[0] = t_stop
    rig.run(3.0)
    assert set(rig.states(t_stop + 0.21)) == {TaskState.HOLDING}
    assert 'glass is stale' in rig.log[-1][2]
    assert_braked_to_rest(rig, t_stop + 0.21)


def test_a_spill_fails_the_task_and_brakes_the_glass_to_rest():
    loop = make_loop()
    loop.reference(T0, 1.0, T0)
    loop.reference_twist(T0, 0.0, T0)
    assert loop.glass_state(T0, [0.2, 0.4, 0.6, 0.0], T0)        # measured beyond theta_max
    out = loop.tick(T0 + 0.001, 1.0)
    assert out.state is TaskState.FAILED and 'spilled' in out.reason
    assert -BRAKE_MAX - 1e-9 <= out.force < 0                     # against the motion (and the water)
    plant = GlassPlant(MODEL)
    plant.s = np.array([0.2, 0.4, 0.0, 0.0])
    now = T0
    for k in range(400):                                          # 4 s of good samples after it
        now += 0.01
        s = plant.step(now)
        loop.glass_state(now, s, now)
        loop.reference(now, 1.0, now)
        loop.reference_twist(now, 0.0, now)
        out = loop.tick(now, now - T0 + 1.0)
        assert out.state is TaskState.FAILED
        plant.command(now, out.force, now)
    # at rest, and nothing pushes it anywhere: the force only holds it against the water,
    # which still rings (m g theta is the water's push on a still glass)
    assert abs(plant.s[1]) < 0.01
    assert abs(out.force) <= MODEL.m * MODEL.g * abs(math.sin(plant.s[2])) + 0.05


def test_the_time_limit_fails_the_task():
    p = load_scenario('glass', 'step', {'time_limit_s': 1.0}).params
    rig = Rig(loop=make_loop(p)).run(1.6)
    assert rig.states()[-1] is TaskState.FAILED and 'time limit' in rig.log[-1][2]


def test_the_force_is_bounded():
    assert default_force_limit(MODEL) == pytest.approx((MODEL.M + MODEL.m) * 9.81 * math.tan(MODEL.theta_max))
    free = Rig().run(2.0).forces()
    assert np.max(np.abs(free)) < default_force_limit(MODEL)      # the default never binds here
    rig = Rig(loop=make_loop(force_abs_n=0.5)).run(2.0)
    F = rig.forces()
    assert np.max(np.abs(F)) == pytest.approx(0.5) and rig.loop.clamped > 0
    assert np.max(np.abs(rig.plant_log()[:, 2])) < MODEL.theta_max


def test_reference_out_of_the_plausible_box_is_refused():
    loop = make_loop()
    assert not loop.reference(T0, 7.5, T0)
    assert not loop.reference_twist(T0, 25.0, T0)
    assert loop.guard.rejected == 2
    assert loop.reference(T0, 1.0, T0) and loop.reference_twist(T0, 0.5, T0)


def test_a_10_m_s_reference_twist_and_a_hand_5_m_below_the_seat_are_refused():
    """The fault suite's bounds: 10 m/s is refused, well above the fastest reference of the
    scenarios, 1.5 m/s (fast)."""
    loop = make_loop()
    assert loop.lim.hand_speed_abs_mps == 3.0
    assert not loop.reference_twist(T0, 10.0, T0)
    assert loop.reference_twist(T0, 1.5, T0)
    start = np.array(P.glass.start)
    assert not loop.reference(T0, 0.0, T0, position=start + [0.0, 0.0, -5.0])    # x fine, z not
    assert "outside the workspace" in loop.guard.last_reject
    assert not loop.reference(T0, 0.0, T0, position=[np.nan, 0.0, 0.0])
    assert loop.guard.rejected == 3
    assert loop.reference(T0, 0.2, T0, position=start + [0.2, 0.0, 0.0])


def test_the_published_target_stays_continuous_when_the_estimate_snaps():
    """A glass state after a gap: the dead-reckoned estimate snaps to it, the target does not."""
    loop = make_loop()
    loop.reference(T0, 1.0, T0)
    loop.reference_twist(T0, 0.0, T0)
    loop.glass_state(T0, [0.0, 0.0, 0.0, 0.0], T0)
    out = loop.tick(T0 + 0.01, 0.01)
    x0 = out.target[0]
    loop.glass_state(T0 + 0.02, [0.045, 0.3, 0.0, 0.0], T0 + 0.02)   # the estimate jumps 45 mm
    xs = [x0]
    for k in range(2, 15):
        now = T0 + 0.01 * k
        loop.reference(now, 1.0, now)
        out = loop.tick(now, now - T0)
        xs.append(out.target[0])
    assert out.estimate[0] > 0.045                                   # the estimate took the snap
    steps = np.abs(np.diff(xs))
    assert np.max(steps) <= loop.lim.target_speed_mps * 0.01 + 1e-9   # 1 m/s: 10 mm a tick
    assert abs(xs[-1] - out.estimate[0]) < 0.01                      # and caught up
    assert loop.status().values['target_limited'] > 0


def test_after_a_hold_the_mpc_starts_from_the_glass_not_from_the_far_reference():
    loop = make_loop()
    loop.reference(T0, 0.0, T0)
    loop.reference_twist(T0, 0.0, T0)
    loop.glass_state(T0, [0.0, 0.0, 0.0, 0.0], T0)
    assert loop.tick(T0 + 0.01, 0.01).state is TaskState.RUNNING
    loop.reject('reference', "frame_id is 'map'")
    assert loop.tick(T0 + 0.02, 0.02).state is TaskState.HOLDING
    for k in range(3):
        now = T0 + 0.03 + 0.01 * k
        loop.reference(now, 1.0, now)                                 # the hand went on: 1 m ahead
        loop.glass_state(now, [0.0, 0.0, 0.0, 0.0], now)
    out = loop.tick(T0 + 0.06, 0.06)
    assert out.state is TaskState.RUNNING and loop.resume.active
    assert loop.resume.x_r < 0.01                                     # tracking from the glass


class _Stopped:
    """The loop with the graph stopped between task times ``a`` and ``b``."""

    def __init__(self, loop, a, b):
        self.loop, self.a, self.b = loop, a, b

    def __getattr__(self, name):
        return getattr(self.loop, name)

    def tick(self, now, t):
        stop = 'stopped by /assist/stop' if t is not None and self.a <= t < self.b else None
        return self.loop.tick(now, t, stop)


def test_a_graph_stop_brakes_the_glass_to_rest_without_spilling_and_it_goes_on_after():
    rig = Rig(loop=_Stopped(make_loop(), 0.0, 0.0))
    t_stop = run_until_moving(rig)
    rig.loop.a, rig.loop.b = t_stop, t_stop + 4.0
    rig.run(4.0)
    assert set(rig.states(t_stop + 0.02, t_stop + 4.0)) == {TaskState.STOPPED}
    assert_braked_to_rest(rig, t_stop + 0.02)
    rig.run(8.0)
    assert_resumed_and_arrived(rig, t_stop + 4.5)


def make_spill_loop(params):
    from assist_mpc.spill_limits import from_params
    model = CartPendulum.from_params(params)
    mpc = SloshMpc(model, MpcSettings.from_params(params, model))
    return GlassLoop(model, mpc, LoopConfig.from_params(params, 0.2),
                     GlassLimits.from_model(model, params.mpc.v_max), GlassSettle(), spill=from_params(params, model))


def test_fill_level_limits_slow_the_step_to_what_the_glass_may_follow():
    """The 1 m step for a glass filled near the rim: the loop's reference moves within the
    fill level's acceleration and speed, so the glass stays far below the spill angle."""
    p = load_scenario('glass', 'step', {'glass.pendulum_length': 0.145, 'mpc.limits': 'fill_level'}).params
    rig = Rig(loop=make_spill_loop(p)).run(10.0)
    xs = rig.plant_log()
    m = CartPendulum.from_params(p)
    assert np.max(np.abs(xs[:, 2])) < 0.5 * m.theta_max
    assert np.max(xs[:, 0]) <= 1.0 + 0.02
    assert rig.states()[-1] is TaskState.DONE
    assert rig.loop.status().values['reference_limited'] > 0


def test_a_move_that_cannot_fit_the_time_limit_is_infeasible_from_the_start_and_goes_on_slower():
    p = load_scenario('glass', 'step', {'glass.pendulum_length': 0.145, 'mpc.limits': 'fill_level',
                                        'time_limit_s': 3.0}).params
    rig = Rig(loop=make_spill_loop(p)).run(2.0)
    running = [r for r in rig.log if r[0] >= 0.05]
    assert running and all(r[1] is TaskState.INFEASIBLE for r in running)
    assert 'time limit' in running[0][2]
    xs = rig.plant_log(0.0)
    assert np.max(np.abs(xs[:, 2])) < 0.5 * CartPendulum.from_params(p).theta_max
    assert xs[-1, 0] > 0.1                          # it moves, at its limits
