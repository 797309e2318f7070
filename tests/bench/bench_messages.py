"""What a control loop pays per tick for its messages, as message objects (the baseline) or
serialized through :mod:`assist_common.cdr_view` (what ik_node, ur_mock and slosh_mpc do).

Inputs (``inputs.take``):
One process publishes ik_node's heaviest input mix - a ``JointState`` every tick, a target
``PoseStamped`` and ``TwistStamped`` every fifth (100 Hz at 500 Hz) - and takes each message on
two polled subscriptions of the same topic: one hands the callback the message object and
checks it as ik_node did (``check_pose``, ``check_twist``, the joint names and positions), the
other hands it the bytes and reads them (``read_pose``, ``read_twist``, ``read_joint_state``,
then ``check_pose_values`` ...). Each tick sleeps 2 ms first, as the 500 Hz loop does (cold
caches), and times both paths in the same tick, in alternating order: the figure is thread
CPU per tick of each, and their ratio from the same run.

Outputs (``outputs.publish``): ik_node's command (Float64MultiArray, 6) and ur_mock's joint
state (JointState, 6 joints), published once per paced tick as a message object (the
baseline) and as bytes written by ``float64_array_bytes`` / ``JointStateWriter``, the two
ways alternating, to one subscriber that takes them.
"""
from __future__ import annotations

import time

import numpy as np

TICKS = 3000
NAMES = ['shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', 'wrist_1_joint', 'wrist_2_joint',
         'wrist_3_joint']


def _measure(ticks: int = TICKS) -> tuple[float, float, int, int]:
    import rclpy
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from assist_common import qos
    from assist_common.polled_subscriptions import PolledSubscriptions
    from assist_common.ros_msgs import (check_pose, check_pose_values, check_twist, check_twist_values,
                                        read_joint_state, read_pose, read_twist, to_seconds)

    rclpy.init()
    node = Node('bench_inputs')
    try:
        got = {'objects': 0, 'serialized': 0}
        index = np.arange(6)

        def obj_joints(msg):
            names = list(msg.name)
            assert names == NAMES and len(msg.position) == len(names)
            np.asarray(msg.position, float)[index]
            to_seconds(msg.header.stamp)
            got['objects'] += 1

        def obj_pose(msg):
            check_pose(msg)
            to_seconds(msg.header.stamp)
            got['objects'] += 1

        def obj_twist(msg):
            check_twist(msg)
            to_seconds(msg.header.stamp)
            got['objects'] += 1

        def raw_joints(buf):
            m = read_joint_state(buf)
            assert list(m.names) == NAMES and len(m.positions) == len(m.names)
            m.positions[index]
            got['serialized'] += 1

        def raw_pose(buf):
            m = read_pose(buf)
            check_pose_values(m.frame_id, m.values[:3], m.values[3:])
            got['serialized'] += 1

        def raw_twist(buf):
            m = read_twist(buf)
            check_twist_values(m.frame_id, m.values[:3], m.values[3:])
            got['serialized'] += 1

        objects, serialized = PolledSubscriptions(node), PolledSubscriptions(node)
        for kind, topic, cb_obj, cb_raw in ((JointState, '/bench/joint_states', obj_joints, raw_joints),
                                            (PoseStamped, '/bench/target', obj_pose, raw_pose),
                                            (TwistStamped, '/bench/twist', obj_twist, raw_twist)):
            objects.create(kind, topic, cb_obj, qos.JOINT_STATES)
            serialized.create(kind, topic, cb_raw, qos.JOINT_STATES, raw=True)
        pubs = [node.create_publisher(k, t, qos.JOINT_STATES)
                for k, t in ((JointState, '/bench/joint_states'), (PoseStamped, '/bench/target'),
                             (TwistStamped, '/bench/twist'))]
        js = JointState(name=NAMES, position=[0.1] * 6, velocity=[0.0] * 6, effort=[0.0] * 6)
        pose, twist = PoseStamped(), TwistStamped()
        pose.header.frame_id = twist.header.frame_id = 'world'
        pose.pose.orientation.w = 1.0
        deadline = time.monotonic() + 10.0      # both subscriptions matched
        while (pubs[0].get_subscription_count() < 2 or pubs[1].get_subscription_count() < 2
               or pubs[2].get_subscription_count() < 2) and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)
        cpu = {'objects': 0.0, 'serialized': 0.0}
        for k in range(ticks):
            stamp = node.get_clock().now().to_msg()
            js.header.stamp = stamp
            pubs[0].publish(js)
            if k % 5 == 0:
                pose.header.stamp = twist.header.stamp = stamp
                pubs[1].publish(pose)
                pubs[2].publish(twist)
            time.sleep(0.002)
            order = (('objects', objects), ('serialized', serialized))
            for name, subs in (order if k % 2 else order[::-1]):
                c = time.thread_time()
                subs.take_all()
                cpu[name] += time.thread_time() - c
        return cpu['objects'] / ticks, cpu['serialized'] / ticks, got['objects'], got['serialized']
    finally:
        node.destroy_node()
        rclpy.shutdown()


def _publish(ticks: int = TICKS) -> tuple[float, float]:
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from assist_common import qos
    from assist_common.cdr_view import JointStateWriter, float64_array_bytes

    rclpy.init()
    node = Node('bench_publish')
    try:
        cmd_pub = node.create_publisher(Float64MultiArray, '/bench/commands', qos.COMMAND)
        js_pub = node.create_publisher(JointState, '/bench/joint_states', qos.JOINT_STATES)
        subs = [node.create_subscription(k, t, lambda m: None, q, raw=True).handle
                for k, t, q in ((Float64MultiArray, '/bench/commands', qos.COMMAND),
                                (JointState, '/bench/joint_states', qos.JOINT_STATES))]
        deadline = time.monotonic() + 10.0
        while (cmd_pub.get_subscription_count() < 1 or js_pub.get_subscription_count() < 1) \
                and time.monotonic() < deadline:
            time.sleep(0.05)
        q = np.linspace(-1.0, 1.0, 6)
        cmd, js = Float64MultiArray(), JointState(name=NAMES)
        writer = JointStateWriter(NAMES)

        def objects():
            cmd.data = q.tolist()
            cmd_pub.publish(cmd)
            js.header.stamp = node.get_clock().now().to_msg()
            js.position, js.velocity = q.tolist(), q.tolist()
            js_pub.publish(js)

        def serialized():
            cmd_pub.publish(float64_array_bytes(q))
            sec, nanosec = divmod(node.get_clock().now().nanoseconds, 1_000_000_000)
            js_pub.publish(writer(sec, nanosec, q, q))

        cpu = [0.0, 0.0]
        for k in range(ticks):
            time.sleep(0.002)
            i = k % 2
            c = time.thread_time()
            (objects, serialized)[i]()
            cpu[i] += time.thread_time() - c
            for h in subs:
                h.take_message(Float64MultiArray if h is subs[0] else JointState, True)
        return cpu[0] / (ticks / 2), cpu[1] / (ticks / 2)
    finally:
        node.destroy_node()
        rclpy.shutdown()


def run():
    obj, raw, n_obj, n_raw = _measure()
    pub_obj, pub_raw = _publish()
    return [
        {'name': 'outputs.publish[objects]', 'value': pub_obj * 1e6, 'unit': 'us',
         'compared_with': 'per 500 Hz tick: a command (Float64MultiArray, 6) and a joint state '
                          '(JointState, 6 joints) published as message objects (baseline)'},
        {'name': 'outputs.publish[serialized]', 'value': pub_raw * 1e6, 'unit': 'us',
         'compared_with': f'the same written by cdr_view and published as bytes; '
                          f'serialized/objects = {pub_raw / pub_obj:.2f}'},
        {'name': 'inputs.take[objects]', 'value': obj * 1e6, 'unit': 'us',
         'compared_with': f'per 500 Hz tick: JointState every tick, target pose and twist every fifth, '
                          f'taken as message objects and checked (baseline; {n_obj} messages)'},
        {'name': 'inputs.take[serialized]', 'value': raw * 1e6, 'unit': 'us',
         'compared_with': f'the same messages taken serialized and read by cdr_view ({n_raw} messages); '
                          f'serialized/objects = {raw / obj:.2f}'},
    ]


if __name__ == '__main__':
    for row in run():
        print(f"{row['name']:28s} {row['value']:8.1f} {row['unit']}  {row['compared_with']}")
