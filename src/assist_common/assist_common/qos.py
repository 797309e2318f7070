"""QoS profiles of the graph, each named for the kind of traffic it carries.

- ``STREAM``: sensor data (best effort, keep last 5, volatile). Every *reader* of a
  stream uses it, so both best-effort and reliable writers are heard: person
  measurements, estimates, markers, and ``/joint_states`` as read by the arm.
- ``INPUT``: how a control node reads what its loop acts on (best effort, keep last 1): a
  deeper queue builds a standing backlog whenever the executor falls behind the stream (a
  loaded machine), so every callback hands the input guard a sample several periods old and a
  bad sample is refused — and the tick holds — that much later; keep-last 1 bounds the delay to
  one period plus one executor cycle (a sample replaced unread was never acted on).
- ``JOINT_STATES``: how the UR driver's ``joint_state_broadcaster`` publishes
  ``/joint_states`` (``SystemDefaultsQoS``: reliable, volatile, keep last 10), so a
  reliable reader hears the mock exactly as it hears the real driver.
- ``SETPOINT``: reliable, keep last 1, volatile: targets, twists and forces, where only
  the newest value means anything.
- ``COMMAND``: reliable, keep last 10, volatile: ``/forward_position_controller/commands``
  (what the driver's forward controllers subscribe with).
- ``DIAGNOSTICS``: ``/diagnostics`` as ``diagnostic_updater`` publishes it (reliable,
  volatile, keep last 1); a reliable aggregator hears every node.
- ``LATCHED``: reliable, transient local, keep last 1: ``/robot_description``,
  ``/assist/start``, ``/assist/stop``, ``/assist/replan_from``, and the UR driver's
  ``/io_and_status_controller/robot_program_running`` (its GPIO controller publishes it
  transient local, keep last 1), so late joiners still get them.
- ``SPEED_SCALING``: how the UR driver's ``speed_scaling_state_broadcaster`` publishes
  ``/speed_scaling_state_broadcaster/speed_scaling`` (``SystemDefaultsQoS``: reliable,
  volatile, keep last 10); it is read with ``INPUT`` (best effort hears both kinds).
"""
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)


def _reliable(depth: int, durability=DurabilityPolicy.VOLATILE) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=durability)


STREAM = qos_profile_sensor_data
INPUT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=STREAM.reliability,
                   durability=STREAM.durability)
JOINT_STATES = _reliable(10)
SETPOINT = _reliable(1)
COMMAND = _reliable(10)
DIAGNOSTICS = _reliable(1)
LATCHED = _reliable(1, DurabilityPolicy.TRANSIENT_LOCAL)
SPEED_SCALING = _reliable(10)
