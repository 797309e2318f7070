"""human_sim and the planners as separate processes over Fast DDS."""
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_msgs.msg import Header

from assist_common.params.registry import load_scenario
from assist_common.ros_msgs import pose_stamped, to_seconds, to_time
from assist_bringup.testing import Listener, NodeProcess, isolated_domain
from assist_planner import dressing_sim, feeding_sim

TOPICS = {'/diagnostics': DiagnosticArray, '/assist/ee_target': PoseStamped, '/assist/ee_twist': TwistStamped}


def _status(lis, name):
    out = []
    for _, msg in list(lis.messages['/diagnostics']):
        for st in msg.status:
            if st.name == name:
                out.append((st, {kv.key: kv.value for kv in st.values}))
    return out


def _wait_state(lis, name, states, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        for st, vals in _status(lis, name):
            if vals.get('state') in states:
                return st, vals
        time.sleep(0.2)
    return None, None


def _run(task, scenario, planner, sim_mod, timeout=60):
    # 4 s to task time 0: a node that joins after human_sim's first discovery announcements
    # may hear the latched start only at the next periodic one (seen: 2.5 s after joining),
    # and a planner that hears it late starts late; the comparison is of the planning.
    with isolated_domain() as did:
        with Listener(TOPICS) as lis, \
                NodeProcess('human_sim', 'human_sim', {'scenario': scenario, 'start_delay_s': 4.0}, domain_id=did) as hs, \
                NodeProcess('assist_planner', planner, {'scenario': scenario}, domain_id=did) as pl:
            st, vals = _wait_state(lis, planner, ('done', 'failed'), timeout)
            assert st is not None, pl.log_tail() + '\n' + hs.log_tail()
    rate = load_scenario(task, scenario).params.planner.rate_hz
    ref = sim_mod.simulate(load_scenario(task, scenario, {'dt': 1.0 / rate}).params).metrics
    return vals, ref


def test_feeding_planner_reaches_B_like_the_sim():
    vals, ref = _run('feeding', 'no_obstacles', 'feeding_planner', feeding_sim)
    assert vals['state'] == 'done' and vals['success'] == 'true' and vals['collision'] == 'false'
    t = float(vals['completion_time_s'])
    assert abs(t - ref['completion_time_s']) <= 0.1 * ref['completion_time_s'], (t, ref['completion_time_s'])


def test_dressing_planner_reaches_shoulder_like_the_sim():
    vals, ref = _run('dressing', 'static_45', 'dressing_planner', dressing_sim)
    assert vals['state'] == 'done' and vals['success'] == 'true'
    t = float(vals['completion_time_s'])
    assert abs(t - ref['completion_time_s']) <= 0.1 * ref['completion_time_s'], (t, ref['completion_time_s'])


def _heard_after(lis, t, each_tick, n=10, timeout=30.0) -> bool:
    """Wait until ``n`` twists and ``n`` targets received after ``t`` (listener clock) are in,
    calling ``each_tick()`` every 1/30 s meanwhile (to keep a fault going)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if all(sum(1 for rt, _ in lis.snapshot(topic) if rt > t) >= n
               for topic in ('/assist/ee_twist', '/assist/ee_target')):
            return True
        each_tick()
        time.sleep(1 / 30)
    return False


def test_feeding_planner_holds_on_bad_input():
    with isolated_domain() as did:
        with Listener(TOPICS) as lis, NodeProcess('assist_planner', 'feeding_planner',
                                                  {'scenario': 'no_obstacles'}, domain_id=did) as pl:
            from assist_common.qos import LATCHED, STREAM
            start = lis.publisher(Header, '/assist/start', LATCHED)
            pubs = {p: lis.publisher(PoseStamped, f'/human/measured/{p}/pose', STREAM)
                    for p in ('head', 'right_hand', 'left_hand')}
            now = lambda: lis.node.get_clock().now().nanoseconds * 1e-9
            start.publish(Header(stamp=to_time(now()), frame_id='world'))
            assert _wait_state(lis, 'feeding_planner', ('holding',), 40)[0] is not None, pl.log_tail()
            good = {'head': [0, 0, 0.6], 'right_hand': [0.35, 0, 0.2], 'left_hand': [-0.35, 0, 0.2]}
            end = time.monotonic() + 30
            running = False
            while time.monotonic() < end and not running:
                for p, pos in good.items():
                    pubs[p].publish(pose_stamped(now(), pos))
                time.sleep(0.05)
                running = any(v.get('state') == 'running' for _, v in _status(lis, 'feeding_planner')[-3:])
            assert running, pl.log_tail()
            n0 = len(lis.messages['/diagnostics'])
            end = time.monotonic() + 30
            held = None
            while time.monotonic() < end and held is None:
                for p, pos in good.items():
                    msg = pose_stamped(now(), [float('nan'), 0, 0.6] if p == 'head' else pos)
                    pubs[p].publish(msg)
                time.sleep(0.05)
                for _, msg in lis.messages['/diagnostics'][n0:]:
                    for st in msg.status:
                        vals = {kv.key: kv.value for kv in st.values}
                        if vals.get('state') == 'holding':
                            held = (st, vals, time.monotonic())
            assert held is not None, pl.log_tail()
            assert 'head' in held[0].message and int(held[1]['rejected_inputs']) > 0
            # the setpoints the holding planner sends from 0.2 s after the hold was seen
            assert _heard_after(lis, held[2] + 0.2, lambda: None), pl.log_tail()
            tw = [m for rt, m in lis.snapshot('/assist/ee_twist') if rt > held[2] + 0.2]
            tg = [m for rt, m in lis.snapshot('/assist/ee_target') if rt > held[2] + 0.2]
            assert tw and all(m.twist.linear.x == m.twist.linear.y == m.twist.linear.z == 0.0 for m in tw)
            assert len({(m.pose.position.x, m.pose.position.y, m.pose.position.z) for m in tg}) == 1


def test_dressing_planner_starts_on_its_service_and_holds_on_a_10_m_jump():
    """No human_sim: the test starts the task through ``~/start`` and plays the person.
    The service publishes the latched /assist/start; a plausible arm runs the planner;
    an arm 10 m away is refused, the planner holds (zero twist, target unchanged) with
    the reason, and reports its loop timing beside the task status."""
    from nav_msgs.msg import Path
    from std_srvs.srv import Trigger

    from assist_common.qos import STREAM
    from assist_common.task_status import FIXED_KEYS
    from human_sim.scene import HumanSim

    p = load_scenario('dressing', 'static_45').params
    pts = HumanSim.for_task('dressing', p).truth(0.0).paths['arm_axis']
    with isolated_domain() as did:
        with Listener({**TOPICS, '/assist/start': Header}, latched=('/assist/start',)) as lis, \
                NodeProcess('assist_planner', 'dressing_planner', {'scenario': 'static_45'}, domain_id=did) as pl:
            now = lambda: lis.node.get_clock().now().nanoseconds * 1e-9
            pub = lis.publisher(Path, '/human/measured/arm_axis/path', STREAM)

            def path(offset=0.0):
                msg = Path()
                msg.header.stamp, msg.header.frame_id = to_time(now()), 'world'
                msg.poses = [pose_stamped(now(), [x + offset, y, z]) for x, y, z in pts]
                return msg

            assert _wait_state(lis, 'dressing_planner', ('waiting',), 40)[0] is not None, pl.log_tail()
            cli = lis.node.create_client(Trigger, '/dressing_planner/start')
            assert cli.wait_for_service(timeout_sec=30), pl.log_tail()
            fut = cli.call_async(Trigger.Request())
            end = time.monotonic() + 30
            while not fut.done() and time.monotonic() < end:
                time.sleep(0.05)
            assert fut.done() and fut.result().success, pl.log_tail()
            assert lis.wait_for('/assist/start', 1, timeout=30), 'the service did not publish /assist/start'
            st, vals = _wait_state(lis, 'dressing_planner', ('holding',), 30)
            assert st is not None and 'arm_axis' in st.message, pl.log_tail()   # no axis yet

            end = time.monotonic() + 30
            running = False
            while time.monotonic() < end and not running:
                pub.publish(path())
                time.sleep(1 / 30)
                running = any(v.get('state') == 'running' for _, v in _status(lis, 'dressing_planner')[-3:])
            assert running, pl.log_tail()
            n0 = len(lis.messages['/diagnostics'])
            end = time.monotonic() + 30
            held = None
            while time.monotonic() < end and held is None:
                pub.publish(path(offset=10.0))
                time.sleep(1 / 30)
                for _, msg in lis.messages['/diagnostics'][n0:]:
                    for s in msg.status:
                        v = {kv.key: kv.value for kv in s.values}
                        if s.name == 'dressing_planner' and v.get('state') == 'holding':
                            held = (s, v, time.monotonic(), [kv.key for kv in s.values])
            assert held is not None, pl.log_tail()
            assert 'arm_axis' in held[0].message and int(held[1]['rejected_inputs']) > 0
            assert tuple(held[3][:4]) == FIXED_KEYS and held[1]['reason'] == held[0].message
            # keep refusing until the setpoints from 0.2 s after the hold are heard
            assert _heard_after(lis, held[2] + 0.2, lambda: pub.publish(path(offset=10.0))), pl.log_tail()
            tw = [m for rt, m in lis.snapshot('/assist/ee_twist') if rt > held[2] + 0.2]
            tg = [m for rt, m in lis.snapshot('/assist/ee_target') if rt > held[2] + 0.2]
            assert tw and all(m.twist.linear.x == m.twist.linear.y == m.twist.linear.z == 0.0 for m in tw)
            assert len({(m.pose.position.x, m.pose.position.y, m.pose.position.z) for m in tg}) == 1
            loops = [s for _, msg in lis.messages['/diagnostics'] for s in msg.status
                     if s.name == 'dressing_planner/loop']
            assert loops, 'no loop timing status'
            keys = {kv.key for kv in loops[-1].values}
            assert {'rate_hz', 'nominal_hz', 'period_p99_ms', 'late_ticks', 'age_arm_axis_p99_ms'} <= keys


def test_a_node_parameter_out_of_range_exits_2_naming_it():
    with isolated_domain() as did:
        with NodeProcess('assist_planner', 'feeding_planner', {'input_max_speed_mps': -1.0}, domain_id=did) as pl:
            rc = pl.proc.wait(timeout=60)
            assert rc == 2, pl.log_tail()
            assert 'input_max_speed_mps' in pl.log_tail(), pl.log_tail()


def _dressing_lag(predict: bool, speed=0.05, age=0.25):
    """dressing_planner alone; the test plays an arm sliding sideways (+y) at ``speed``,
    each sample stamped ``age`` before it is sent. Returns the ring target's lag behind
    the axis where it is at the target's stamp [m] (median over 2–6 s of task time)."""
    from nav_msgs.msg import Path

    from assist_common.qos import LATCHED, STREAM
    from assist_common.ros_msgs import header
    from human_sim.scene import HumanSim

    pts = HumanSim.for_task('dressing', load_scenario('dressing', 'static_45').params).truth(0.0).paths['arm_axis']
    with isolated_domain() as did:
        with Listener(TOPICS) as lis, \
                NodeProcess('assist_planner', 'dressing_planner',
                            {'scenario': 'static_45', 'planner.predict_obstacles': predict}, domain_id=did) as pl:
            now = lambda: lis.node.get_clock().now().nanoseconds * 1e-9
            start = lis.publisher(Header, '/assist/start', LATCHED)
            pub = lis.publisher(Path, '/human/measured/arm_axis/path', STREAM)
            assert _wait_state(lis, 'dressing_planner', ('waiting',), 40)[0] is not None, pl.log_tail()
            t0 = now()
            start.publish(header(t0))
            end = time.monotonic() + 30
            while time.monotonic() < end:
                ts = now() - age
                msg = Path(header=header(ts))
                msg.poses = [pose_stamped(ts, [x, y + speed * (ts - t0), z]) for x, y, z in pts]
                pub.publish(msg)
                time.sleep(1 / 30)
                if now() - t0 > 6.5:
                    break
            targets = [m for _, m in lis.snapshot('/assist/ee_target')]
    lags = [speed * (to_seconds(m.header.stamp) - t0) - m.pose.position.y for m in targets
            if 2.0 <= to_seconds(m.header.stamp) - t0 <= 6.0]
    assert len(lags) > 100, pl.log_tail()
    return float(np.median(lags))


def test_dressing_planner_predicts_the_arm_from_its_stamps():
    """Samples 0.25 s old of an arm sliding 5 cm/s: with prediction the ring trails where the
    arm is now only by the field's own lag (β₂(x) = 5 cm/s at x = 15 mm); used as measured it
    trails by another ~0.25 s x 5 cm/s = 12.5 mm (and more for the transport)."""
    lag_pred = _dressing_lag(True)
    lag_raw = _dressing_lag(False)
    assert lag_raw - lag_pred > 0.008, (lag_pred, lag_raw)
    assert lag_pred < 0.022, lag_pred


def test_human_sim_latency_reaches_the_planner():
    """measurement.latency_s = 0.1 for both nodes: human_sim publishes each sample 0.1 s
    after its stamp, so the planner's input age (its loop status: now − stamp when used) is
    never below 0.1 s, and the planner, predicting the arm, runs to the shoulder (done)."""
    over = {'scenario': 'dynamic_a0.5', 'measurement.latency_s': 0.1}
    with isolated_domain() as did:
        with Listener(TOPICS) as lis, \
                NodeProcess('human_sim', 'human_sim', {**over, 'start_delay_s': 2.0}, domain_id=did) as hs, \
                NodeProcess('assist_planner', 'dressing_planner', over, domain_id=did) as pl:
            st, vals = _wait_state(lis, 'dressing_planner', ('done', 'failed'), 60)
            assert st is not None, pl.log_tail() + '\n' + hs.log_tail()
            loops = [s for _, msg in lis.messages['/diagnostics'] for s in msg.status
                     if s.name == 'dressing_planner/loop']
    assert vals['state'] == 'done', vals
    ages = {kv.key: float(kv.value) for kv in loops[-1].values if kv.key.startswith('age_arm_axis')}
    assert ages['age_arm_axis_p50_ms'] >= 100.0, ages
