"""Each task's controller chain driven by the outside world alone: no human_sim, no ur_mock.

The chain (``config/graphs/<task>.yaml`` without human_sim and ur_mock) runs as real node
processes; the test process is everything around it and speaks only the README's and the
UR driver's interfaces, as a camera tracker, a UR arm and an operator would:

- person tracker: publishes only ``/human/measured/...`` (the README's names and types,
  frame ``world``, stamp = sample time, best effort, at the scenario's measurement rate,
  nothing during dropouts). The values come from human_sim's ROS-free motion models: the
  test is the outside world, the nodes only see topics.
- UR driver: subscribes ``/forward_position_controller/commands`` reliable (as the driver's
  forward controller; keep last 5000, so none is lost for the step checks), reads them at
  the start of each of its ticks, integrates them (each joint
  moves towards its latest command by at most v_max·Δt per step, v_max the arm model's
  joint speed limits) and publishes ``/joint_states`` reliable keep-last 10 at
  ``DRIVER_HZ``, as ``joint_state_broadcaster`` does, starting at the pose ur_mock would
  start at (:func:`assist_robot.placement.initial_configuration`). A command of the wrong
  length, not finite or beyond the joint limits is counted and ignored (asserted zero).
  It plays the driver's states as the UR driver publishes them: speed scaling s
  (``/speed_scaling_state_broadcaster/speed_scaling``, reliable keep-last 10: the arm moves at
  most s·v_max·Δt a step; paused at 0: commands are kept and executed when it moves again,
  ``burst`` records how far the newest lay from the arm then), and program running
  (``/io_and_status_controller/robot_program_running``, latched: while false commands are
  dropped and the test may move the arm "by hand").
- operator: once every node is up, publishes the latched ``/assist/start`` (frame
  ``world``, stamp = now + ``START_DELAY_S`` = task time 0) itself; mid-task it stops the
  graph on ``/assist/stop`` and resumes it with every node's ``~/resume``.

Asserted: the controller's task status (parsed with
:func:`assist_common.diagnostics.task_status_of`) reaches ``done``; ik_node streamed
commands, all valid; the arm the test integrated ends at the controller's last target and
moved there from its start; while stopped the controller says ``stopped`` and ik_node holds.
ik_node keeps its default person monitoring (``required``): the test publishes the person
parts ik_node watches. The driver-state tests (feeding) assert per state what the arm would
have done: no step beyond s·v_max·Δt, nothing executed in a burst, no jump after a restart.
"""
from __future__ import annotations

import threading
import time
from contextlib import ExitStack

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64, Float64MultiArray, Header
from std_srvs.srv import Trigger

from assist_bringup.graph.description import load_graph
from assist_bringup.testing import Listener, NodeProcess, isolated_domain
from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import task_status_of
from assist_common.params.registry import load_scenario
from assist_common.polled_subscriptions import PolledSubscriptions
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
STOP_EXTRA_S = 20.0        # task time the tests' stops take, on top of the scenario's limit
ARRIVED_M = 0.02           # the integrated arm's tcp within this of the controller's last target
MOVED_M = 0.05             # ... and that far from where it started
#: The driver's command reader: reliable, deep enough to lose none (the step checks compare them).
LOG_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE)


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
        self.log: list[tuple[float, np.ndarray, float]] = []   # (receive time, command, s then)
        self.scaling: float | None = None                   # None: a driver without the topic
        self.running = True
        self.dropped = 0
        self.burst = 0.0
        self.hand: np.ndarray | None = None                 # a hand-guided move's goal
        self.paused: np.ndarray | None = None               # the command kept while paused
        self.restarts, self.stopped_at = [], -np.inf        # log index of each program start; last stop
        self.bad_commands: list[str] = []
        self.t0: float | None = None
        self.next_sample = 0
        self._last_due = -1                                 # the last sample sent (or skipped past)
        self.skipped = 0                                    # samples a late tick did not send
        self.published = 0
        self.commands_in = PolledSubscriptions(lis.node, max_per_take=5000)   # read by the driver's tick
        self.commands_in.create(Float64MultiArray, topics.JOINT_COMMANDS, self._on_command, LOG_QOS)
        self.joint_pub = lis.publisher(JointState, topics.JOINT_STATES, qos.JOINT_STATES)
        self.start_pub = lis.publisher(Header, topics.START, qos.LATCHED)
        self.scaling_pub = lis.publisher(Float64, topics.SPEED_SCALING, qos.SPEED_SCALING)
        self.program_pub = lis.publisher(Bool, topics.PROGRAM_RUNNING, qos.LATCHED)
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
        with self._lock:
            self.log.append((time.monotonic(), q, 1.0 if self.scaling is None else self.scaling))
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            self.bad_commands.append(f'{list(msg.data)}')
            return
        if np.any(q < self.lower) or np.any(q > self.upper):
            self.bad_commands.append(f'beyond joint limits: {q.round(3).tolist()}')
            return
        with self._lock:
            if not self.running:
                self.dropped += 1
                return
            self.cmd = q
            self.commands += 1

    def set_program(self, running: bool) -> None:
        with self._lock:
            self.running = running
            if running:               # the controller starts again where the arm stands
                self.cmd, self.hand = self.q.copy(), None
                self.restarts.append(len(self.log))
            else:
                self.stopped_at = time.monotonic()
        self.program_pub.publish(Bool(data=running))

    def start(self, delay_s: float) -> float:
        t0 = self.now() + delay_s
        self.start_pub.publish(header(t0, WORLD))
        self.t0 = t0
        return t0

    def tick(self, dt: float) -> None:
        self.commands_in.take_all()
        now = self.now()
        with self._lock:
            cmd, s, hand = self.cmd, (1.0 if self.scaling is None else self.scaling), self.hand
            if self.scaling is not None:
                self.scaling_pub.publish(Float64(data=float(self.scaling)))
        step = min(dt, 0.02)
        if hand is not None and step > 0:
            self.q = self.q + np.clip(hand - self.q, -0.2 * step, 0.2 * step)   # pushed by hand
        elif s == 0.0 or not self.running:
            self.v = np.zeros(6)
            self.paused = cmd
        elif cmd is not None and step > 0:
            if self.paused is not None:
                self.burst, self.paused = max(self.burst, float(np.abs(cmd - self.q).max())), None
            dq = np.clip(cmd - self.q, -s * self.v_max * step, s * self.v_max * step)
            self.q = self.q + dq
            self.v = dq / step
        js = JointState(header=header(now, ''), name=list(JOINT_NAMES),
                        position=[float(x) for x in self.q], velocity=[float(x) for x in self.v])
        self.joint_pub.publish(js)
        if self.t0 is None:
            return
        m = self.sim.measurement
        due = None
        while m.sample_time(self.next_sample) <= now - self.t0 + 1e-9:
            due = self.next_sample
            self.next_sample += 1
        if due is None:
            return
        # a tracker publishes its newest frame: a tick that comes late (the test process starved
        # on a loaded machine) skips the older ones instead of sending a backlog of stale samples
        self.skipped += due - self._last_due - 1
        self._last_due = due
        snap = self.sim.measured(due)
        if snap is not None:
            self._publish_person(snap, self.t0 + m.sample_time(due))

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


def _call(lis: Listener, service: str) -> bool:
    client = lis.node.create_client(Trigger, service)
    assert client.wait_for_service(timeout_sec=UP_TIMEOUT_S), f'{service} not offered'
    future = client.call_async(Trigger.Request())
    end = time.monotonic() + UP_TIMEOUT_S
    while not future.done() and time.monotonic() < end:
        time.sleep(0.05)
    return future.done() and future.result().success


def _state(lis: Listener, node: str) -> TaskState | None:
    s = _status(lis, node)
    return None if s is None else s.state


def _chain(stack: ExitStack, task: str, driver_topics: bool = False):
    """The task's chain up and started, with the test as the outside world."""
    scenario, chain = CASES[task]
    scen = load_scenario(task, scenario)
    graph = load_graph(task)
    nodes = [n for n in graph.active_nodes(scen.params) if n.executable not in OUTSIDE]
    assert [n.node_name for n in nodes] == chain           # the graph minus what the test plays
    lis_topics = {topics.DIAGNOSTICS: DiagnosticArray, topics.EE_TARGET: PoseStamped, topics.START: Header,
                  topics.EE_TWIST: TwistStamped, topics.REPLAN_FROM: PoseStamped}
    did = stack.enter_context(isolated_domain())
    lis = stack.enter_context(Listener(lis_topics, latched=(topics.START, topics.REPLAN_FROM),
                                       name='outside_world'))
    world = OutsideWorld(lis, task, scen.params)
    stack.callback(world.stop)
    if driver_topics:
        world.scaling = 1.0
        world.set_program(True)
    more = {'time_limit_s': scen.params.time_limit_s + STOP_EXTRA_S}     # the stops take task time
    procs = [stack.enter_context(NodeProcess(n.package, n.executable, {'scenario': scenario, **n.params, **more},
                                             domain_id=did, nice=n.nice,
                                             rt_priority=n.realtime_priority)) for n in nodes]
    assert _wait(lambda: set(chain) <= set(lis.node_names()), UP_TIMEOUT_S, procs), _logs(procs)
    # ik_node, fed /joint_states by the test's driver, holds the arm where it is until the start
    assert _wait(lambda: world.commands >= 10, UP_TIMEOUT_S, procs), _logs(procs)
    assert not set(OUTSIDE) & set(lis.node_names())
    t0 = world.start(START_DELAY_S)
    return lis, world, procs, graph, scen, t0


def _finished(lis, world, procs, graph, scen):
    limit = START_DELAY_S + scen.params.time_limit_s + STOP_EXTRA_S + END_MARGIN_S
    assert _wait(lambda: (s := _status(lis, graph.controller)) is not None and s.state.terminal,
                 limit, procs), (f'{graph.controller} never finished: {_status(lis, graph.controller)}\n'
                                 + _logs(procs))
    return _status(lis, graph.controller)


def _running(lis, world, procs, graph, after_s: float = 1.0) -> None:
    """Wait until the controller has run ``after_s`` of task time and the arm moves."""
    assert _wait(lambda: (s := _status(lis, graph.controller)) is not None and s.state is TaskState.RUNNING
                 and s.t is not None and s.t > after_s and np.abs(world.v).max() > 1e-3,
                 UP_TIMEOUT_S, procs), (_status(lis, graph.controller), _logs(procs))


def _stop_and_resume(lis, world, procs, graph, chain) -> None:
    """/assist/stop: the controller says stopped, the twist is zero, ik_node holds; ~/resume."""
    stop_pub = lis.publisher(Header, topics.STOP, qos.LATCHED)
    stop_pub.publish(header(world.now(), WORLD))
    assert _wait(lambda: _state(lis, graph.controller) is TaskState.STOPPED
                 and _state(lis, 'ik_node') is TaskState.STOPPED, UP_TIMEOUT_S, procs), _logs(procs)
    t_stopped, n = time.monotonic(), len(world.log)
    time.sleep(1.0)
    held = [q for t, q, _ in world.log[n:]]
    assert held and all(np.array_equal(q, held[0]) for q in held)           # ik_node holds
    assert _state(lis, graph.controller) is TaskState.STOPPED
    if graph.controller != 'slosh_mpc':          # the glass brakes to rest in a stop
        twists = [m for t, m in lis.snapshot(topics.EE_TWIST) if t > t_stopped]
        targets = [m.pose.position for t, m in lis.snapshot(topics.EE_TARGET) if t > t_stopped]
        assert twists and all(m.twist.linear.x == m.twist.linear.y == m.twist.linear.z == 0.0 for m in twists)
        assert targets and all((p.x, p.y, p.z) == (targets[0].x, targets[0].y, targets[0].z) for p in targets)
    for node in chain:
        if node in (graph.controller, 'ik_node'):
            assert _call(lis, f'/{node}/resume'), node
    assert _wait(lambda: _state(lis, graph.controller) is not TaskState.STOPPED
                 and _state(lis, 'ik_node') is not TaskState.STOPPED, UP_TIMEOUT_S, procs), _logs(procs)


def _arrival_error(world, lis, t0) -> float:
    """Distance [m] of the arm's tcp (where the test's driver has it) from the last target."""
    targets = [m for _, m in lis.snapshot(topics.EE_TARGET) if to_seconds(m.header.stamp) >= t0]
    if not targets:
        return float('inf')
    last = targets[-1].pose.position
    return float(np.linalg.norm(np.asarray(world.robot.tcp_position(world.q.copy())) - [last.x, last.y, last.z]))


def _assert_arrived(world, lis, t0, q_end) -> None:
    targets = [m for _, m in lis.snapshot(topics.EE_TARGET) if to_seconds(m.header.stamp) >= t0]
    assert targets, 'no /assist/ee_target during the task'
    last = targets[-1].pose.position
    tcp_end = np.asarray(world.robot.tcp_position(q_end))
    tcp_start = np.asarray(world.robot.tcp_position(world.q0))
    assert np.linalg.norm(tcp_end - [last.x, last.y, last.z]) < ARRIVED_M, (tcp_end, last)
    assert np.linalg.norm(tcp_end - tcp_start) > MOVED_M, (tcp_start, tcp_end)


@pytest.mark.parametrize('task', list(CASES))
def test_chain_reaches_done_with_a_foreign_tracker_and_driver(task):
    """... and obeys /assist/stop mid-task, going on after ~/resume."""
    with ExitStack() as stack:
        lis, world, procs, graph, scen, t0 = _chain(stack, task)
        _running(lis, world, procs, graph)
        _stop_and_resume(lis, world, procs, graph, CASES[task][1])
        final = _finished(lis, world, procs, graph, scen)
        # the arm settles on the last command (asserted below: within ARRIVED_M of the target)
        if final.state is TaskState.DONE:
            _wait(lambda: _arrival_error(world, lis, t0) < ARRIVED_M, UP_TIMEOUT_S, procs)
        q_end = world.q.copy()
        starts = lis.snapshot(topics.START)
        assert final.state is TaskState.DONE, f'{final}\n{_logs(procs)}'
        assert final.t is not None and final.t > 0
        _assert_arrived(world, lis, t0, q_end)
    assert len(starts) == 1 and to_seconds(starts[0][1].stamp) == pytest.approx(t0, abs=1e-6)
    assert world.published > 0 and world.commands > 0
    assert world.bad_commands == [], world.bad_commands[:5]


def _steps_within(world, robot_period: float, slack_s: float = 0.3) -> float:
    """Largest step between consecutive commands (``LOG_QOS``: none lost) as a fraction of
    s·v_max·period, s the largest speed scaling of the ``slack_s`` before the command came
    (delivery: a command computed just before a change); the first command after a program
    start is compared with the arm (asserted apart)."""
    log, worst = world.log, 0.0
    for k in range(1, len(log)):
        if k in world.restarts:
            continue
        t, q, _ = log[k]
        s = max(x for tt, _, x in log[max(0, k - 500):k + 1] if tt >= t - slack_s)
        if s > 0:
            worst = max(worst, float((np.abs(q - log[k - 1][1]) / (s * world.v_max * robot_period)).max()))
    return worst


def _ik_period(scen) -> float:
    return 1.0 / scen.params.robot.control_rate_hz


def test_speed_scaling_mid_task_bounds_every_step_and_the_task_completes():
    with ExitStack() as stack:
        lis, world, procs, graph, scen, t0 = _chain(stack, 'feeding', driver_topics=True)
        _running(lis, world, procs, graph)
        world.scaling = 0.3
        assert _wait(lambda: (s := _status(lis, 'ik_node')) is not None and s.values.get('speed_scaling') == 0.3,
                     UP_TIMEOUT_S, procs), _logs(procs)
        time.sleep(2.0)
        world.scaling = 1.0
        final = _finished(lis, world, procs, graph, scen)
        assert final.state is TaskState.DONE, f'{final}\n{_logs(procs)}'
        assert any(s == 0.3 for _, _, s in world.log), (len(world.log), sorted({s for _, _, s in world.log}))
        assert _steps_within(world, _ik_period(scen)) <= 1.0 + 1e-6


def test_speed_scaling_zero_holds_and_nothing_is_executed_in_a_burst():
    with ExitStack() as stack:
        lis, world, procs, graph, scen, t0 = _chain(stack, 'feeding', driver_topics=True)
        _running(lis, world, procs, graph)
        world.scaling = 0.0
        assert _wait(lambda: (s := _status(lis, 'ik_node')) is not None and s.reason == 'robot paused',
                     UP_TIMEOUT_S, procs), _logs(procs)
        n = len(world.log)
        time.sleep(2.0)
        paused = [(t, q) for t, q, _ in world.log[n:]]
        moved = [(round(t - paused[0][0], 4), float(np.abs(q - paused[0][1]).max())) for t, q in paused
                 if not np.array_equal(q, paused[0][1])]
        diag = [(st.state.value, st.reason, st.values.get('speed_scaling')) for _, arr in lis.snapshot(topics.DIAGNOSTICS)
                for x in arr.status if x.name == 'ik_node' and (st := task_status_of(x)) is not None][-15:]
        assert paused and not moved, (len(paused), moved[:3], diag)
        world.scaling = 1.0
        final = _finished(lis, world, procs, graph, scen)
        assert final.state is TaskState.DONE, f'{final}\n{_logs(procs)}'
        # the kept command lay within one step of the arm: nothing was made up later in a burst
        assert world.burst <= float((world.v_max * _ik_period(scen)).max()) + 1e-9, world.burst


def _hand_offset(world, metres: float) -> np.ndarray:
    """A shoulder-pan push that moves the tcp by ``metres``."""
    e = np.array([1e-3, 0, 0, 0, 0, 0])
    rate = np.linalg.norm(world.robot.tcp_position(world.q + e) - world.robot.tcp_position(world.q)) / 1e-3
    return e / 1e-3 * metres / rate


def _restart_without_a_jump(lis, world, procs, graph, scen, protective: bool) -> None:
    if protective:               # a protective stop: paused and the program stopped, the arm halts
        world.scaling = 0.0
    world.set_program(False)
    assert _wait(lambda: (s := _status(lis, 'ik_node')) is not None and s.reason == 'program not running',
                 UP_TIMEOUT_S, procs), _logs(procs)
    if not protective:
        with world._lock:
            world.hand = world.q + _hand_offset(world, 0.05)
        assert _wait(lambda: np.abs(world.q - world.hand).max() < 1e-6, UP_TIMEOUT_S, procs)
    else:
        time.sleep(1.0)
        world.scaling = 1.0      # unlocked
    n, q_new = len(world.log), world.q.copy()
    late = [t for t, _, _ in world.log if t > world.stopped_at + 0.5]
    assert not late, f'{len(late)} commands sent while the program did not run'
    world.set_program(True)
    assert _wait(lambda: len(world.log) > n, UP_TIMEOUT_S, procs), _logs(procs)
    first = world.log[n][1]
    assert float((np.abs(first - q_new) / (world.v_max * _ik_period(scen))).max()) <= 1.0 + 1e-6
    assert _wait(lambda: lis.count(topics.REPLAN_FROM) >= 1, UP_TIMEOUT_S, procs), _logs(procs)


@pytest.mark.parametrize('protective', [False, True], ids=['hand_guided', 'protective_stop'])
def test_program_stopped_then_restarted_reseeds_where_the_arm_is(protective):
    with ExitStack() as stack:
        lis, world, procs, graph, scen, t0 = _chain(stack, 'feeding', driver_topics=True)
        _running(lis, world, procs, graph)
        _restart_without_a_jump(lis, world, procs, graph, scen, protective)
        final = _finished(lis, world, procs, graph, scen)
        assert final.state is TaskState.DONE, f'{final}\n{_logs(procs)}'
        assert _steps_within(world, _ik_period(scen)) <= 1.0 + 1e-6      # never a jump
        assert world.bad_commands == [], world.bad_commands[:5]
