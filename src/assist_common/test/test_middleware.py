"""The DDS transport policy: which environment gets the UDP-only profile or switch, which is
left alone; a node started by spin_node maps no Fast DDS shared-memory segment and still talks
to a process with rmw's own localhost transports."""
import os
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET

import pytest

from assist_common.middleware import KEEP_SHM, LOCALHOST_UDP_PROFILE, discovery_label, transport_env

WAIT = 60.0   # "eventually" on a loaded machine
NS = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'


def test_localhost_becomes_the_udp_profile():
    out = transport_env({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'})
    assert out == {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT',
                   'FASTRTPS_DEFAULT_PROFILES_FILE': str(LOCALHOST_UDP_PROFILE),
                   'FASTDDS_DEFAULT_PROFILES_FILE': str(LOCALHOST_UDP_PROFILE)}
    assert discovery_label({**out}) == 'LOCALHOST discovery, UDP only'


@pytest.mark.parametrize('scope', ['', 'SUBNET', 'SYSTEM_DEFAULT'])
def test_wider_discovery_keeps_its_range_and_drops_shared_memory(scope):
    env = {'ROS_AUTOMATIC_DISCOVERY_RANGE': scope} if scope else {}
    assert transport_env(env) == {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
    assert discovery_label({**env, **transport_env(env)}).endswith('discovery, UDP only')


@pytest.mark.parametrize('choice', [
    {'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'},
    {'FASTRTPS_DEFAULT_PROFILES_FILE': '/etc/my_profile.xml'},
    {'FASTDDS_DEFAULT_PROFILES_FILE': '/etc/my_profile.xml'},
    {'FASTDDS_BUILTIN_TRANSPORTS': 'SHM'},
    {'ROS_LOCALHOST_ONLY': '1'},
    {'ROS_STATIC_PEERS': '192.168.1.20'},
    {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'OFF'},
    {KEEP_SHM: '1'},
])
def test_a_users_middleware_choice_is_left_alone(choice):
    assert transport_env({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', **choice}) == {}


def test_applying_twice_changes_nothing_more():
    env = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    env.update(transport_env(env))
    assert transport_env(env) == {}
    env = {}
    env.update(transport_env(env))
    assert transport_env(env) == {}


def test_the_profile_has_one_udp_transport_on_the_loopback_and_no_builtins():
    root = ET.parse(LOCALHOST_UDP_PROFILE).getroot()
    (desc,) = root.iter(f'{NS}transport_descriptor')
    assert desc.find(f'{NS}type').text == 'UDPv4'
    assert [a.text for a in desc.iter(f'{NS}address')] == ['127.0.0.1']
    (part,) = root.iter(f'{NS}participant')
    assert part.get('is_default_profile') == 'true'
    assert part.find(f'{NS}rtps/{NS}useBuiltinTransports').text == 'false'
    assert [t.text for t in part.iter(f'{NS}transport_id')] == [desc.find(f'{NS}transport_id').text]
    peers = part.find(f'{NS}rtps/{NS}builtin/{NS}initialPeersList')
    assert [a.text for a in peers.iter(f'{NS}address')] == ['127.0.0.1']


TALKER = textwrap.dedent('''
    import sys
    from assist_common.node_main import spin_node

    def factory():
        from rclpy.node import Node
        from std_msgs.msg import String

        class Talker(Node):
            def __init__(self):
                super().__init__('udp_talker')
                self.pub = self.create_publisher(String, 'middleware_probe', 10)
                self.create_timer(0.05, lambda: self.pub.publish(String(data='probe')))
        return Talker()

    sys.exit(spin_node(factory))
''')

LISTENER = textwrap.dedent('''
    import time
    import rclpy
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node('shm_capable_listener')
    got = []
    node.create_subscription(String, 'middleware_probe', lambda m: got.append(m.data), 10)
    t0 = time.monotonic()
    while not got and time.monotonic() - t0 < 50.0:
        rclpy.spin_once(node, timeout_sec=0.1)
    print('received' if got else 'nothing', flush=True)
''')


def _shm_segments(pid: int) -> list[str]:
    with open(f'/proc/{pid}/maps') as f:
        return sorted({line.split()[-1] for line in f if '/dev/shm/fastrtps_' in line})


def _run_talker(env: dict, did: int) -> tuple[list[str], str]:
    env = {**env, 'ROS_DOMAIN_ID': str(did)}
    talker = subprocess.Popen([sys.executable, '-c', TALKER], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
    try:
        plain = {k: v for k, v in os.environ.items() if k not in ('FASTDDS_BUILTIN_TRANSPORTS',
                 'FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE', KEEP_SHM)}
        listener = subprocess.run([sys.executable, '-c', LISTENER], capture_output=True, text=True, timeout=WAIT,
                                  env={**plain, 'ROS_DOMAIN_ID': str(did), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'})
        segments = _shm_segments(talker.pid)
        return segments, listener.stdout.strip()
    finally:
        talker.terminate()
        talker.wait(timeout=WAIT)


def test_a_node_maps_no_shared_memory_and_is_heard_by_rmws_localhost_transports():
    base = {k: v for k, v in os.environ.items() if k not in ('FASTDDS_BUILTIN_TRANSPORTS', KEEP_SHM,
            'FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')}
    base['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    did = 201 + os.getpid() % 20
    segments, heard = _run_talker(base, did)
    assert segments == [] and heard == 'received', (segments, heard)
    # the opt-out is measured by the same probe: rmw's own transports map shared memory
    segments, heard = _run_talker({**base, KEEP_SHM: '1'}, did)
    assert segments and heard == 'received', (segments, heard)
