"""ur_mock plays the UR controller's states over its services and parameters, and publishes
them on the driver's topics with the driver's QoS: the speed slider, a program stop with a
hand-guided move, and a protective stop."""
import time

import numpy as np
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64, Float64MultiArray
from std_srvs.srv import Trigger

from assist_bringup.testing import Listener, NodeProcess, isolated_domain
from assist_common import qos, topics
from assist_common.ur_joints import JOINT_NAMES

TIMEOUT_S = 60.0


def _call(lis, srv_type, name, request):
    client = lis.node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=TIMEOUT_S), name
    future = client.call_async(request)
    end = time.monotonic() + TIMEOUT_S
    while not future.done() and time.monotonic() < end:
        time.sleep(0.05)
    assert future.done(), name
    return future.result()


def _trigger(lis, name) -> bool:
    return _call(lis, Trigger, f'/ur_mock/{name}', Trigger.Request()).success


def _set_scaling(lis, value) -> bool:
    req = SetParameters.Request(parameters=[Parameter(name='speed_scaling', value=ParameterValue(
        type=ParameterType.PARAMETER_DOUBLE, double_value=float(value)))])
    return _call(lis, SetParameters, '/ur_mock/set_parameters', req).results[0].successful


def _last(lis, topic):
    snap = lis.snapshot(topic)
    return snap[-1][1] if snap else None


def _wait(cond, timeout=TIMEOUT_S):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.05)
    return False


def _q(lis):
    m = _last(lis, topics.JOINT_STATES)
    return np.array([m.position[list(m.name).index(n)] for n in JOINT_NAMES])


def test_ur_mock_plays_the_driver_states():
    tops = {topics.JOINT_STATES: JointState, topics.SPEED_SCALING: Float64, topics.PROGRAM_RUNNING: Bool}
    with isolated_domain() as did, Listener(tops, latched=(topics.PROGRAM_RUNNING,)) as lis, \
            NodeProcess('assist_robot', 'ur_mock', {'scenario': 'no_obstacles'}, domain_id=did) as mock:
        assert _wait(lambda: lis.count(topics.SPEED_SCALING) and lis.count(topics.PROGRAM_RUNNING)
                     and lis.count(topics.JOINT_STATES)), mock.log_tail()
        assert _last(lis, topics.PROGRAM_RUNNING).data is True and _last(lis, topics.SPEED_SCALING).data == 1.0
        # the driver's QoS: speed scaling reliable keep-last 10, program running transient local
        info = {t: i for t in (topics.SPEED_SCALING, topics.PROGRAM_RUNNING)
                for i in lis.node.get_publishers_info_by_topic(t) if i.node_name == 'ur_mock'}
        assert info[topics.SPEED_SCALING].qos_profile.reliability == qos.SPEED_SCALING.reliability
        assert info[topics.PROGRAM_RUNNING].qos_profile.durability == qos.LATCHED.durability

        assert _set_scaling(lis, 0.3)
        assert _wait(lambda: _last(lis, topics.SPEED_SCALING).data == 0.3)
        assert not _set_scaling(lis, 1.5)                              # out of [0, 1]: refused
        assert _set_scaling(lis, 1.0)

        cmd = lis.publisher(Float64MultiArray, topics.JOINT_COMMANDS, qos.COMMAND)
        assert not _trigger(lis, 'hand_guide')                         # only with the program stopped
        assert _trigger(lis, 'stop_program')
        assert _wait(lambda: _last(lis, topics.PROGRAM_RUNNING).data is False)
        q0 = _q(lis)
        for _ in range(20):                                            # dropped: the arm stands
            cmd.publish(Float64MultiArray(data=(q0 + [0.01, 0, 0, 0, 0, 0]).tolist()))
            time.sleep(0.01)
        time.sleep(0.3)
        assert np.abs(_q(lis) - q0).max() < 1e-9
        assert _trigger(lis, 'hand_guide')                             # pushed 0.1 rad by hand
        assert _wait(lambda: abs(_q(lis)[0] - q0[0] - 0.1) < 1e-6), (_q(lis) - q0)
        assert _trigger(lis, 'play_program')
        assert _wait(lambda: _last(lis, topics.PROGRAM_RUNNING).data is True)
        time.sleep(0.3)
        assert abs(_q(lis)[0] - q0[0] - 0.1) < 1e-6                    # starts where it stands

        assert _trigger(lis, 'protective_stop')
        assert _wait(lambda: _last(lis, topics.SPEED_SCALING).data == 0.0
                     and _last(lis, topics.PROGRAM_RUNNING).data is False)
        assert not _trigger(lis, 'play_program')                       # unlock first
        assert _trigger(lis, 'unlock_protective_stop') and _trigger(lis, 'play_program')
        assert _wait(lambda: _last(lis, topics.SPEED_SCALING).data == 1.0
                     and _last(lis, topics.PROGRAM_RUNNING).data is True)
        assert mock.alive(), mock.log_tail()
