"""QoS profiles used across the graph.

- ``STREAM``: sensor-data QoS (best effort, keep last 5) for measured and true
  human streams, joint states and markers.
- ``COMMAND``: reliable, keep last 10, volatile: targets and joint commands
  (what the UR driver's forward controllers use).
- ``LATCHED``: reliable, transient local, keep last 1: ``/robot_description``,
  ``/assist/start`` and final metrics, so late joiners still get them.
"""
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)

STREAM = qos_profile_sensor_data
COMMAND = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
