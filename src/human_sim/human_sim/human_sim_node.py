"""human_sim: publishes the simulated person of a scenario, true and as measured.

Topics (frame ``world``; PART is head, torso, right_hand, left_hand, mouth_target,
shoulder; PATH is arm_axis):
  /assist/start                     std_msgs/Header   latched; stamp = task time 0
  /human/truth/PART/pose            geometry_msgs/PoseStamped   truth_rate_hz
  /human/truth/PART/twist           geometry_msgs/TwistStamped  (moving parts)
  /human/truth/PATH/path            nav_msgs/Path (A, B, C, D)
  /human/measured/...               the same, at the measurement rate, with noise,
                                    nothing during dropouts; stamp = sample time
  /human/markers                    visualization_msgs/MarkerArray, 10 Hz
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from assist_common.node_main import spin_node
from assist_common import qos
from assist_common.params.registry import SCENARIOS, task_of
from assist_common.ros_msgs import header, pose_stamped, to_seconds, to_time, twist_stamped
from assist_common.ros_params import declare_scenario
from human_sim.markers import person_markers
from human_sim.scene import HumanSim
from human_sim.snapshot import Snapshot


class HumanSimNode(Node):
    def __init__(self) -> None:
        super().__init__('human_sim')
        scenario = self.declare_parameter('scenario', SCENARIOS['feeding'][0]).value
        task = task_of(scenario) if scenario in sum(SCENARIOS.values(), ()) else 'feeding'
        self.undeclare_parameter('scenario')
        self.scenario = declare_scenario(self, task)
        rng = lambda lo, hi: ParameterDescriptor(floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)])
        self.truth_rate = self.declare_parameter('truth_rate_hz', 100.0, rng(1.0, 1000.0)).value
        delay = self.declare_parameter('start_delay_s', 2.0, rng(0.0, 60.0)).value
        self.sim = HumanSim.for_task(task, self.scenario.params)
        self.t0 = to_seconds(self.get_clock().now().to_msg()) + delay
        self.next_sample = 0
        self.pubs: dict[str, object] = {}
        start = self.create_publisher(Header, '/assist/start', qos.LATCHED)
        start.publish(Header(stamp=to_time(self.t0), frame_id='world'))
        self.markers = self.create_publisher(MarkerArray, '/human/markers', qos.STREAM)
        first = self.sim.truth(0.0)  # every publisher exists from the start, so DDS discovery has
        for prefix in ('/human/truth', '/human/measured'):  # matched subscribers by sample 0 (t = 0)
            self._declare(prefix, first)
        self.ticks = 0
        self.create_timer(1.0 / self.truth_rate, self.tick)
        self.get_logger().info(f'{task}/{self.scenario.name}: task starts in {delay:.1f} s; '
                               f'measured at {self.sim.measurement.rate_hz} Hz')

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
        for name, (p, q) in snap.poses.items():
            self._pub(f'{prefix}/{name}/pose', PoseStamped).publish(pose_stamped(stamp, p, q))
        for name, v in snap.twists.items():
            self._pub(f'{prefix}/{name}/twist', TwistStamped).publish(twist_stamped(stamp, v))
        for name, pts in snap.paths.items():
            msg = Path(header=header(stamp))
            msg.poses = [pose_stamped(stamp, p) for p in pts]
            self._pub(f'{prefix}/{name}/path', Path).publish(msg)

    def tick(self) -> None:
        now = to_seconds(self.get_clock().now().to_msg())
        t = now - self.t0
        truth = self.sim.truth(t)
        self.publish('/human/truth', truth, now)
        m = self.sim.measurement
        while t >= 0 and m.sample_time(self.next_sample) <= t + 1e-9:
            k = self.next_sample
            self.next_sample += 1
            snap = self.sim.measured(k)
            if snap is not None:
                self.publish('/human/measured', snap, self.t0 + m.sample_time(k))
        self.ticks += 1
        if self.ticks % max(1, int(self.truth_rate / 10)) == 0:
            length = getattr(self.scenario.params, 'human', None)
            torso_len = length.torso.length if length is not None else 0.5
            self.markers.publish(person_markers(truth, now, torso_len))


def main(args=None) -> int:
    return spin_node(HumanSimNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
