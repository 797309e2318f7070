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
                 NodeProcess('human_sim', 'human_sim', {'scenario': 'step', 'start_delay_s': 3.0},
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
        finally:
            for n in nodes:
                n.stop()
    theta = np.array([m.position[1] for m in js])
    x = np.array([m.position[0] for m in js])
    assert np.all(np.abs(theta) < theta_max), f'max |theta| {np.abs(theta).max():.3f}'
    assert abs(x[-1] - 1.0) < 0.05
    assert np.max(np.abs([m.velocity[0] for m in js])) < 0.5 * 1.2
    assert len(forces) > 50 and all(math.isfinite(f.wrench.force.x) for f in forces)
    tgt = targets[-1]
    assert tgt.header.frame_id == 'world'
    assert abs(tgt.pose.position.x - 1.0) < 0.05 and tgt.pose.orientation.w == 1.0
    assert abs(tgt.pose.position.y - 0.4) < 1e-9 and abs(tgt.pose.position.z - 0.3) < 1e-9
