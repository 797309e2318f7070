"""human_sim (glass) + slosh_mpc + glass_plant as separate processes over Fast DDS:
the glass arrives at the step's final position without spilling, and the task reports done."""
import math
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from assist_common.params.registry import load_scenario
from assist_bringup.testing import Listener, NodeProcess, isolated_domain
from assist_mpc.cart_pendulum import CartPendulum


def _state(msg):
    for st in msg.status:
        if st.name == 'slosh_mpc':
            return {kv.key: kv.value for kv in st.values}
    return None


def test_glass_graph_arrives_without_spilling():
    theta_max = CartPendulum.from_params(load_scenario('glass', 'step').params).theta_max
    topics = {'/glass/joint_states': JointState, '/glass/force_command': WrenchStamped,
              '/assist/ee_target': PoseStamped, '/diagnostics': DiagnosticArray, '/assist/start': Header}
    with isolated_domain() as did, Listener(topics, latched=('/assist/start',)) as lis:
        nodes = [NodeProcess('assist_mpc', 'glass_plant', {'scenario': 'step'}, domain_id=did),
                 NodeProcess('assist_mpc', 'slosh_mpc', {'scenario': 'step'}, domain_id=did),
                 NodeProcess('human_sim', 'human_sim', {'scenario': 'step', 'start_delay_s': 5.0},
                             domain_id=did)]
        try:
            logs = lambda: '\n'.join(f'--- {n.name}\n{n.log_tail()}' for n in nodes)
            assert lis.wait_for('/glass/joint_states', 10, 40), logs()
            done = False
            end = time.monotonic() + 45
            while time.monotonic() < end and not done:
                time.sleep(0.5)
                with lis._lock:
                    diags = [_state(m) for _, m in lis.messages['/diagnostics']]
                states = [d['state'] for d in diags if d]
                assert 'failed' not in states, logs()
                done = 'done' in states
            assert done, f'states seen: {sorted(set(states))}\n{logs()}'
            with lis._lock:
                js = [m for _, m in lis.messages['/glass/joint_states']]
                targets = [m for _, m in lis.messages['/assist/ee_target']]
                forces = [m for _, m in lis.messages['/glass/force_command']]
                loops = {name: st for name in ('slosh_mpc/loop', 'glass_plant/loop', 'glass_plant')
                         if (st := _status(lis.messages['/diagnostics'], name)) is not None}
        finally:
            for n in nodes:
                n.stop()
    theta = np.array([m.position[1] for m in js])
    x = np.array([m.position[0] for m in js])
    assert np.all(np.abs(theta) < theta_max), f'max |theta| {np.abs(theta).max():.3f}'
    assert abs(x[-1] - 1.0) < 0.05
    # v_max = 0.5 m/s is the MPC's bound; a late controller tick may add a little (the plant
    # drops a command older than 50 ms), the figures of both loops say how late it was.
    timing = {n: {kv.key: kv.value for kv in st.values if kv.key in
                  ('period_max_ms', 'late_ticks', 'lateness_max_ms', 'unforced_steps', 'rate_hz')}
              for n, st in loops.items()}
    assert np.max(np.abs([m.velocity[0] for m in js])) < 0.5 * 1.2, timing
    assert len(forces) > 50 and all(math.isfinite(f.wrench.force.x) for f in forces)
    tgt = targets[-1]
    assert tgt.header.frame_id == 'world'
    assert abs(tgt.pose.position.x - 1.0) < 0.05 and tgt.pose.orientation.w == 1.0
    assert abs(tgt.pose.position.y - 0.4) < 1e-9 and abs(tgt.pose.position.z - 0.3) < 1e-9


def _status(msgs, name):
    for _, m in reversed(msgs):
        for st in m.status:
            if st.name == name:
                return st
    return None


def test_glass_holds_on_a_nan_twist_started_by_the_service():
    """No human_sim: the test starts the task with slosh_mpc's ~/start, plays the hand,
    then sends a NaN twist while the glass moves. slosh_mpc holds (reason and rejected
    count on /diagnostics), the glass decelerates and does not spill; the force, the
    diagnostics and the loop timing are published as the node kit says."""
    from assist_common.diagnostics import task_status_of
    from assist_common.ros_msgs import pose_stamped, twist_stamped
    from geometry_msgs.msg import TwistStamped
    from std_srvs.srv import Trigger

    theta_max = CartPendulum.from_params(load_scenario('glass', 'step').params).theta_max
    topics = {'/glass/joint_states': JointState, '/glass/force_command': WrenchStamped,
              '/diagnostics': DiagnosticArray, '/assist/start': Header}
    with isolated_domain() as did, Listener(topics, latched=('/assist/start',),
                                            reliable=('/glass/force_command', '/glass/joint_states',
                                                      '/diagnostics')) as lis:
        nodes = [NodeProcess('assist_mpc', 'glass_plant', {'scenario': 'step'}, domain_id=did),
                 NodeProcess('assist_mpc', 'slosh_mpc', {'scenario': 'step'}, domain_id=did)]
        pose_pub = lis.publisher(PoseStamped, '/human/measured/right_hand/pose')
        twist_pub = lis.publisher(TwistStamped, '/human/measured/right_hand/twist')
        now = lambda: lis.node.get_clock().now().nanoseconds * 1e-9
        logs = lambda: '\n'.join(f'--- {n.name}\n{n.log_tail()}' for n in nodes)

        def hand(vx):
            t = now()
            pose_pub.publish(pose_stamped(t, [1.0, 0.4, 0.3]))
            twist_pub.publish(twist_stamped(t, [vx, 0.0, 0.0]))

        try:
            assert lis.wait_for('/glass/joint_states', 10, 40), logs()
            client = lis.node.create_client(Trigger, '/slosh_mpc/start')
            assert client.wait_for_service(timeout_sec=20), logs()
            fut = client.call_async(Trigger.Request())
            end = time.monotonic() + 10
            while not fut.done() and time.monotonic() < end:
                time.sleep(0.05)
            assert fut.done() and fut.result().success, logs()
            assert lis.wait_for('/assist/start', 1, 10)
            moving = False
            end = time.monotonic() + 20
            while time.monotonic() < end and not moving:
                hand(0.0)
                time.sleep(0.1)
                with lis._lock:
                    js = [m for _, m in lis.messages['/glass/joint_states']]
                moving = bool(js) and js[-1].velocity[0] > 0.2
            assert moving, logs()
            with lis._lock:
                n_before = len(lis.messages['/glass/joint_states'])

            def held_at_rest():
                with lis._lock:
                    st = task_status_of(_status(list(lis.messages['/diagnostics']), 'slosh_mpc'))
                    js = lis.messages['/glass/joint_states'][n_before:]
                return (st is not None and st.state.value == 'holding' and st.rejected_inputs >= 10
                        and bool(js) and abs(js[-1][1].velocity[0]) < 0.05)

            # NaN twists for at least 1.5 s, until slosh_mpc says it holds and the glass is at rest
            end, sent = time.monotonic() + 30, 0
            while sent < 15 or (not held_at_rest() and time.monotonic() < end):
                hand(math.nan)
                sent += 1
                time.sleep(0.1)
            with lis._lock:
                js = [m for _, m in lis.messages['/glass/joint_states']][n_before:]
                diags = list(lis.messages['/diagnostics'])
                forces = [m for _, m in lis.messages['/glass/force_command']]
        finally:
            for n in nodes:
                n.stop()
    st = task_status_of(_status(diags, 'slosh_mpc'))
    assert st is not None and st.state.value == 'holding', st
    assert 'twist' in st.reason and st.rejected_inputs >= 10
    assert 'solve_time_p99_ms' in st.values and st.values['mpc_steps'] > 0
    loop = _status(diags, 'slosh_mpc/loop')
    assert loop is not None and any(kv.key == 'rate_hz' for kv in loop.values)
    plant = task_status_of(_status(diags, 'glass_plant'))
    assert plant is not None and plant.state.value == 'running' and plant.values['spilled'] is False
    assert _status(diags, 'glass_plant/loop') is not None
    theta = np.array([m.position[1] for m in js])
    v = np.array([m.velocity[0] for m in js])
    assert np.all(np.abs(theta) < theta_max), f'max |theta| {np.abs(theta).max():.3f}'
    assert abs(v[-1]) < 0.05 and np.max(v[len(v) // 2:]) < 0.1      # braked to rest
    assert len(forces) > 100 and all(math.isfinite(f.wrench.force.x) for f in forces)   # reliable writer
