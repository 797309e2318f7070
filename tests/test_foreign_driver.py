"""Each task's controller chain driven by the outside world alone: no human_sim, no ur_mock.

The chain (``config/graphs/<task>.yaml`` without human_sim and ur_mock) runs as real node
processes; the test process is everything around it and speaks only the README's and the
UR driver's interfaces, as a camera tracker, a UR arm and an operator would:

- person tracker: publishes only ``/human/measured/...`` (the README's names and types,
  frame ``world``, stamp = sample time, best effort, at the scenario's measurement rate,
  nothing during dropouts). The values come from human_sim's ROS-free motion models: the
  test is the outside world, the nodes only see topics.
- UR driver: subscribes ``/forward_position_controller/commands`` with the COMMAND QoS
  (reliable, keep last 10, as the driver's forward controller), integrates them (each joint
  moves towards its latest command by at most v_max·Δt per step, v_max the arm model's
  joint speed limits) and publishes ``/joint_states`` reliable keep-last 10 at
  ``DRIVER_HZ``, as ``joint_state_broadcaster`` does, starting at the pose ur_mock would
  start at (:func:`assist_robot.placement.initial_configuration`). A command of the wrong
  length, not finite or beyond the joint limits is counted and ignored (asserted zero).
- operator: once every node is up, publishes the latched ``/assist/start`` (frame
  ``world``, stamp = now + ``START_DELAY_S`` = task time 0) itself.

Asserted: the controller's task status (parsed with
:func:`assist_common.diagnostics.task_status_of`) reaches ``done``; ik_node streamed
commands, all valid; the arm the test integrated ends at the controller's last target and
moved there from its start. ik_node keeps its default person monitoring (``required``):
the test publishes the person parts ik_node watches.
"""
from __future__ import annotations

import threading
import time
from contextlib import ExitStack

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, Header

from assist_bringup.graph import load_graph
from assist_bringup.testing import Listener, NodeProcess, isolated_domain
from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import task_status_of
from assist_common.params.registry import load_scenario
from assist_common.ros_msgs import WORLD, header, pose_stamped, to_seconds, twist_stamped
from assist_common.task_status import TaskState
from assist_common.ur_joints import JOINT_NAMES
from assist_robot.kinematics import RobotModel
from assist_robot.placement import initial_configuration
from human_sim.scene import HumanSim

CASES = {   # short scenarios; the chain is the graph's nodes minus human_sim and ur_mock
    'feeding': ('no_obstacles', ['feeding_planner', 'ik_node']),
    'dressing': ('static_45', ['dressing_planner', 'ik_node']),
    'transport': ('kf_ideal_dropout', ['hand_tracker', 'imitation_controller', 'ik_node']),
    'glass': ('slow', ['glass_plant', 'slosh_mpc', 'ik_node']),
}
OUTSIDE = ('human_sim', 'ur_mock')   # what the test process replaces
DRIVER_HZ = 250.0          # /joint_states rate of the test's driver (the UR driver's default is 500 Hz)
START_DELAY_S = 3.0        # from every node up to task time 0, as `assist run`
UP_TIMEOUT_S = 90.0        # generous waits: a loaded 2-core machine (not asserted durations)
END_MARGIN_S = 60.0
ARRIVED_M = 0.02           # the integrated arm's tcp within this of the controller's last target
MOVED_M = 0.05             # ... and that far from where it started


class OutsideWorld:
    """The person tracker and the UR driver, ticking in one loop thread of the test process."""

    def __init__(self, lis: Listener, task: str, params):
        self.lis = lis
        self.sim = HumanSim.for_task(task, params)
        self.robot = RobotModel.for_task(task, params)
        self.q0, ok = initial_configuration(task, params, self.robot)
        assert ok, 'start pose not solved'
        lim = self.robot.limits
        self.v_max = np.asarray(lim.velocity, float)
        self.lower, self.upper = np.asarray(lim.lower, float), np.asarray(lim.upper, float)
        self.q = self.q0.copy()
        self.v = np.zeros(6)
        self._lock = threading.Lock()
        self.cmd: np.ndarray | None = None
        self.commands = 0
        self.bad_commands: list[str] = []
        self.t0: float | None = None
        self.next_sample = 0
        self.published = 0
        lis.subscribe(Float64MultiArray, topics.JOINT_COMMANDS, self._on_command, qos.COMMAND)
        self.joint_pub = lis.publisher(JointState, topics.JOINT_STATES, qos.JOINT_STATES)
        self.start_pub = lis.publisher(Header, topics.START, qos.LATCHED)
        self.person_pubs = {}
        first = self.sim.truth(0.0)   # every person publisher exists before t = 0 (discovery)
        for name in first.poses:
            self._person_pub(topics.measured(name, 'pose'), PoseStamped)
        for name in first.twists:
            self._person_pub(topics.measured(name, 'twist'), TwistStamped)
        for name in first.paths:
            self._person_pub(topics.measured(name, 'path'), Path)
        self.loop = ControlLoop(DRIVER_HZ, self.tick, 'outside_world')

    def _person_pub(self, topic, kind):
        if topic not in self.person_pubs:
            self.person_pubs[topic] = self.lis.publisher(kind, topic, qos.STREAM)
        return self.person_pubs[topic]

    def now(self) -> float:
        return self.lis.node.get_clock().now().nanoseconds * 1e-9

    def _on_command(self, msg: Float64MultiArray) -> None:
        q = np.asarray(msg.data, float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            self.bad_commands.append(f'{list(msg.data)}')
            return
        if np.any(q < self.lower) or np.any(q > self.upper):
            self.bad_commands.append(f'beyond joint limits: {q.round(3).tolist()}')
            return
        with self._lock:
            self.cmd = q
            self.commands += 1

    def start(self, delay_s: float) -> float:
        t0 = self.now() + delay_s
        self.start_pub.publish(header(t0, WORLD))
        self.t0 = t0
        return t0

    def tick(self, dt: float) -> None:
        now = self.now()
        with self._lock:
            cmd = self.cmd
        step = min(dt, 0.02)
        if cmd is not None and step > 0:
            dq = np.clip(cmd - self.q, -self.v_max * step, self.v_max * step)
            self.q = self.q + dq
            self.v = dq / step
        js = JointState(header=header(now, ''), name=list(JOINT_NAMES),
                        position=[float(x) for x in self.q], velocity=[float(x) for x in self.v])
        self.joint_pub.publish(js)
        if self.t0 is None:
            return
        m = self.sim.measurement
        while m.sample_time(self.next_sample) <= now - self.t0 + 1e-9:
            k = self.next_sample
            self.next_sample += 1
            snap = self.sim.measured(k)
            if snap is not None:
                self._publish_person(snap, self.t0 + m.sample_time(k))

    def _publish_person(self, snap, stamp: float) -> None:
        for name, (p, quat) in snap.poses.items():
            self._person_pub(topics.measured(name, 'pose'), PoseStamped).publish(pose_stamped(stamp, p, quat))
        for name, v in snap.twists.items():
            self._person_pub(topics.measured(name, 'twist'), TwistStamped).publish(twist_stamped(stamp, v))
        for name, pts in snap.paths.items():
            msg = Path(header=header(stamp))
            msg.poses = [pose_stamped(stamp, p) for p in pts]
            self._person_pub(topics.measured(name, 'path'), Path).publish(msg)
        self.published += 1

    def stop(self) -> None:
        self.loop.stop()


def _status(lis: Listener, node: str):
    for _, arr in reversed(lis.snapshot(topics.DIAGNOSTICS)):
        for st in arr.status:
            if st.name == node:
                status = task_status_of(st)
                if status is not None:
                    return status
    return None


def _logs(procs) -> str:
    return '\n'.join(f'--- {p.name}\n{p.log_tail(25)}' for p in procs)


def _wait(cond, timeout: float, procs) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        dead = [p for p in procs if not p.alive()]
        assert not dead, f'{dead[0].name} exited with {dead[0].proc.returncode}:\n{_logs(procs)}'
        time.sleep(0.1)
    return False


@pytest.mark.parametrize('task', list(CASES))
def test_chain_reaches_done_with_a_foreign_tracker_and_driver(task):
    scenario, chain = CASES[task]
    scen = load_scenario(task, scenario)
    graph = load_graph(task)
    nodes = [n for n in graph.active_nodes(scen.params) if n.executable not in OUTSIDE]
    assert [n.node_name for n in nodes] == chain           # the graph minus what the test plays
    lis_topics = {topics.DIAGNOSTICS: DiagnosticArray, topics.EE_TARGET: PoseStamped, topics.START: Header}
    with isolated_domain() as did, ExitStack() as stack:
        lis = stack.enter_context(Listener(lis_topics, latched=(topics.START,), name='outside_world'))
        world = OutsideWorld(lis, task, scen.params)
        stack.callback(world.stop)
        procs = [stack.enter_context(NodeProcess(n.package, n.executable, {'scenario': scenario, **n.params},
                                                 domain_id=did, nice=n.nice,
                                                 rt_priority=n.realtime_priority)) for n in nodes]
        assert _wait(lambda: set(chain) <= set(lis.node_names()), UP_TIMEOUT_S, procs), _logs(procs)
        # ik_node, fed /joint_states by the test's driver, holds the arm where it is until the start
        assert _wait(lambda: world.commands >= 10, UP_TIMEOUT_S, procs), _logs(procs)
        assert not set(OUTSIDE) & set(lis.node_names())
        t0 = world.start(START_DELAY_S)
        limit = START_DELAY_S + scen.params.time_limit_s + END_MARGIN_S
        assert _wait(lambda: (s := _status(lis, graph.controller)) is not None and s.state.terminal,
                     limit, procs), (f'{graph.controller} never finished: {_status(lis, graph.controller)}\n'
                                     + _logs(procs))
        final = _status(lis, graph.controller)
        time.sleep(1.0)                                     # the arm settles on the last command
        q_end = world.q.copy()
        targets = [m for _, m in lis.snapshot(topics.EE_TARGET) if to_seconds(m.header.stamp) >= t0]
        starts = lis.snapshot(topics.START)
        assert final.state is TaskState.DONE, f'{final}\n{_logs(procs)}'
        assert final.t is not None and final.t > 0
    assert len(starts) == 1 and to_seconds(starts[0][1].stamp) == pytest.approx(t0, abs=1e-6)
    assert world.published > 0 and world.commands > 0
    assert world.bad_commands == [], world.bad_commands[:5]
    assert targets, 'no /assist/ee_target during the task'
    last = targets[-1].pose.position
    tcp_end = np.asarray(world.robot.tcp_position(q_end))
    tcp_start = np.asarray(world.robot.tcp_position(world.q0))
    assert np.linalg.norm(tcp_end - [last.x, last.y, last.z]) < ARRIVED_M, (tcp_end, last)
    assert np.linalg.norm(tcp_end - tcp_start) > MOVED_M, (tcp_start, tcp_end)
