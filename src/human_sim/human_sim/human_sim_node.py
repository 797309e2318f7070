"""human_sim: publishes the simulated person of a scenario, true and as measured.

Topics (frame ``world``; PART is head, torso, right_hand, left_hand, mouth_target,
shoulder; PATH is arm_axis):
  /assist/start                     std_msgs/Header   latched; stamp = task time 0
                                    (published only with ``publish_start``; always read)
  /human/truth/PART/pose            geometry_msgs/PoseStamped   truth_rate_hz
  /human/truth/PART/twist           geometry_msgs/TwistStamped  (moving parts)
  /human/truth/PATH/path            nav_msgs/Path (A, B, C, D)
  /human/measured/...               the same, at the measurement rate, with noise,
                                    nothing during dropouts (windows and dropout_prob);
                                    stamp = sample time t_k, published at t_k + latency_s
                                    (the scenario's measurement block)
  /human/markers                    visualization_msgs/MarkerArray, 10 Hz
  /diagnostics                      TaskStatus 'human_sim' (waiting / running) and the
                                    publishing loop's timing 'human_sim/loop', 2 Hz

Time: the scripted motion's time 0 is the stamp of the first ``/assist/start`` the node
hears, from anyone (``assist run``, a launch file, a controller's ``~/start``, a user).
With ``publish_start`` (default true, so ``ros2 run`` / ``ros2 launch`` work with nothing
else) the node itself publishes it, ``start_delay_s`` after it starts, and follows its own;
``assist run`` passes false and publishes the start itself. Before the start the person
stands at its t = 0 pose (truth only, nothing measured).

Parameters: ``scenario`` and the scenario keys; ``truth_rate_hz`` [1, 1000] (the loop rate),
``start_delay_s`` [0, 60], ``publish_start`` (bool).

The publishing loop is a :class:`~assist_common.control_loop.ControlLoop` thread at
``truth_rate_hz``; markers and diagnostics run on executor timers.
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from assist_common import qos, topics
from assist_common.control_loop import ControlLoop
from assist_common.diagnostics import StatusPublisher, log_loop_stop, loop_stopped_reason
from assist_common.node_main import spin_node
from assist_common.param_ranges import declare
from assist_common.params.registry import SCENARIOS, task_of
from assist_common.ros_msgs import WORLD, header, pose_stamped, pose_stamped_bytes, twist_stamped_bytes
from assist_common.ros_params import declare_scenario
from assist_common.task_clock import TaskClock
from assist_common.task_status import TaskState, TaskStatus
from human_sim.markers import person_markers
from human_sim.sample_schedule import SampleSchedule
from human_sim.scene import HumanSim
from human_sim.snapshot import Snapshot

MAX_BACKLOG_S = 1.0   # a start heard later than this: older measurement samples are skipped


class HumanSimNode(Node):
    def __init__(self) -> None:
        super().__init__('human_sim')
        scenario = self.declare_parameter('scenario', SCENARIOS['feeding'][0]).value
        task = task_of(scenario) if scenario in sum(SCENARIOS.values(), ()) else 'feeding'
        self.undeclare_parameter('scenario')
        self.scenario = declare_scenario(self, task)
        self.task = task
        self.truth_rate = declare(self, 'truth_rate_hz', 100.0, 1.0, 1000.0,
                                  'rate of the truth topics and of the publishing loop [Hz]')
        delay = declare(self, 'start_delay_s', 2.0, 0.0, 60.0,
                        'with publish_start: from the node start to task time 0 [s]')
        publish_start = declare(self, 'publish_start', True, description=(
            'publish the latched /assist/start (stamp = now + start_delay_s); false when the '
            'graph (assist run, a user) publishes it'))
        self.sim = HumanSim.for_task(task, self.scenario.params)
        self.schedule = SampleSchedule(self.sim.measurement.rate_hz, MAX_BACKLOG_S)
        self.published_samples = 0
        self.dropped_samples = 0
        self.pubs: dict[str, object] = {}
        self.clock = TaskClock(self, service=False)
        self.start_pub = None
        if publish_start:
            t0 = self.clock.now() + delay
            self.start_pub = self.create_publisher(Header, topics.START, qos.LATCHED)
            self.start_pub.publish(header(t0, WORLD))
            self.clock.start(t0, 'published by human_sim')
        self.markers = self.create_publisher(MarkerArray, topics.HUMAN_MARKERS, qos.STREAM)
        first = self.sim.truth(0.0)  # every publisher exists from the start, so DDS discovery has
        for prefix in ('/human/truth', '/human/measured'):  # matched subscribers by sample 0 (t = 0)
            self._declare(prefix, first)
        self.latest: tuple[Snapshot, float] | None = None
        human = getattr(self.scenario.params, 'human', None)
        self.torso_len = human.torso.length if human is not None else 0.5
        self.status = StatusPublisher(self, 'human_sim')
        self.loop = ControlLoop(self.truth_rate, self.tick, 'human_sim', on_error=log_loop_stop(self.get_logger()))
        self.create_timer(0.1, self.publish_markers)
        self.create_timer(0.5, self.publish_diagnostics)
        when = f'task starts in {delay:.1f} s' if publish_start else 'task starts on /assist/start'
        self.get_logger().info(f'{task}/{self.scenario.name}: {when}; '
                               f'measured at {self.sim.measurement.rate_hz} Hz, '
                               f'published {self.sim.measurement.latency_s * 1000:g} ms after the stamp')

    def stop(self) -> None:
        self.loop.stop()

    def _pub(self, topic: str, kind):
        if topic not in self.pubs:
            self.pubs[topic] = self.create_publisher(kind, topic, qos.STREAM)
        return self.pubs[topic]

    def _declare(self, prefix: str, snap: Snapshot) -> None:
        for name in snap.poses:
            self._pub(f'{prefix}/{name}/pose', PoseStamped)
        for name in snap.twists:
            self._pub(f'{prefix}/{name}/twist', TwistStamped)
        for name in snap.paths:
            self._pub(f'{prefix}/{name}/path', Path)

    def publish(self, prefix: str, snap: Snapshot, stamp: float) -> None:
        for name, (p, q) in snap.poses.items():     # serialized (cdr_view): no message objects
            self._pub(f'{prefix}/{name}/pose', PoseStamped).publish(pose_stamped_bytes(stamp, p, q))
        for name, v in snap.twists.items():
            self._pub(f'{prefix}/{name}/twist', TwistStamped).publish(twist_stamped_bytes(stamp, v))
        for name, pts in snap.paths.items():
            msg = Path(header=header(stamp))
            msg.poses = [pose_stamped(stamp, p) for p in pts]
            self._pub(f'{prefix}/{name}/path', Path).publish(msg)

    # -- the publishing loop (ControlLoop thread) ------------------------------
    def tick(self, dt: float) -> None:
        now = self.clock.now()
        t0 = self.clock.t0
        t = 0.0 if t0 is None else now - t0
        truth = self.sim.truth(t)          # t < 0 (or no start yet): the person at its t = 0 pose
        self.publish('/human/truth', truth, now)
        self.latest = (truth, now)
        if t0 is None:
            return
        m = self.sim.measurement
        for k in self.schedule.due(t - m.latency_s):     # sample k is published at t_k + latency_s
            snap = self.sim.measured(k)
            if snap is None:
                self.dropped_samples += 1
                continue
            self.publish('/human/measured', snap, t0 + m.sample_time(k))
            self.published_samples += 1

    # -- executor timers -------------------------------------------------------
    def publish_markers(self) -> None:
        if self.latest is not None:
            truth, stamp = self.latest
            self.markers.publish(person_markers(truth, stamp, self.torso_len))

    def publish_diagnostics(self) -> None:
        values = {'task': self.task, 'scenario': self.scenario.name,
                  'measured_rate_hz': float(self.sim.measurement.rate_hz),
                  'measured_latency_s': float(self.sim.measurement.latency_s),
                  'published_samples': self.published_samples, 'dropped_samples': self.dropped_samples,
                  'skipped_samples': self.schedule.skipped}
        started = self.clock.started
        status = TaskStatus(TaskState.RUNNING if started else TaskState.WAITING,
                            '' if started else f'waiting for {topics.START}', self.clock.t(), values=values)
        self.status.publish(status, loop=self.loop)
        if self.loop.error is not None:
            raise SystemExit(f'human_sim: {loop_stopped_reason(self.loop.error)}')


def main(args=None) -> int:
    return spin_node(HumanSimNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
