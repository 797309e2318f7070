"""human_sim and the planners as separate processes over Fast DDS."""
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_msgs.msg import Header

from assist_common.params.registry import load_scenario
from assist_common.ros_msgs import pose_stamped, to_time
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
    with isolated_domain() as did:
        with Listener(TOPICS) as lis, \
                NodeProcess('human_sim', 'human_sim', {'scenario': scenario, 'start_delay_s': 2.0}, domain_id=did) as hs, \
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
            time.sleep(0.5)
            tw = [m for rt, m in lis.messages['/assist/ee_twist'] if rt > held[2] + 0.2]
            tg = [m for rt, m in lis.messages['/assist/ee_target'] if rt > held[2] + 0.2]
            assert tw and all(m.twist.linear.x == m.twist.linear.y == m.twist.linear.z == 0.0 for m in tw)
            assert len({(m.pose.position.x, m.pose.position.y, m.pose.position.z) for m in tg}) == 1
