"""The DDS transport every process of a graph uses: Fast DDS over UDP, without shared memory.

Why. Fast DDS (2.14, the one rmw_fastrtps ships in Jazzy) opens a reader's shared-memory port
the first time a DataWriter sends there, inside ``write`` - so inside rclpy's ``publish``,
with the GIL held - and first runs ``SharedMemGlobal::Port::healthy_check``: if the port's
listeners have not answered yet, it sleeps ``healthy_check_timeout_ms / 3`` = 333 ms before it
looks again. Whenever a reader joins (a node starting, the recorder, ``ros2 topic echo``,
Foxglove), a 500 Hz loop that publishes to it can stop for a third of a second, which a UR
driver's watchdog and the person next to the arm would both notice. UDP on the loopback has
no such check (measured: docs/performance.md, "The start-up stall").

What. :func:`transport_env` gives the variables that select it, from a process environment:

- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (``assist run``'s default): rmw_fastrtps then
  always adds its own shared-memory transport, so the range becomes ``SYSTEM_DEFAULT`` and
  ``FASTRTPS_DEFAULT_PROFILES_FILE`` (``FASTDDS_DEFAULT_PROFILES_FILE`` for Fast DDS 3) names
  :data:`LOCALHOST_UDP_PROFILE`: the same localhost-only discovery (unicast to 127.0.0.1, up to
  32 participants, no multicast), UDP on 127.0.0.1 as the only transport.
- range unset, ``SUBNET`` or ``SYSTEM_DEFAULT``: ``FASTDDS_BUILTIN_TRANSPORTS=UDPv4`` (Fast
  DDS's own switch, which rmw_fastrtps leaves alone there); discovery is unchanged.
- nothing, when the middleware is the user's choice: another RMW, a Fast DDS profile file or
  ``FASTDDS_BUILTIN_TRANSPORTS`` already set, ``ROS_LOCALHOST_ONLY=1``, ``ROS_STATIC_PEERS``
  with LOCALHOST, range ``OFF``, or ``ASSIST_FASTDDS_SHM=1`` (keep rmw's shared memory).

Participants configured either way talk to each other and to a shell's defaults (shared
memory is only ever an extra path between two processes that both offer it). The variables
must be in place before ``rclpy.init``: :func:`assist_common.node_main.spin_node` applies
them to its own process, the bring-up's process environments to every child.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Mapping

LOCALHOST_UDP_PROFILE = Path(str(resources.files('assist_common'))) / 'config' / 'fastdds' / 'localhost_udp.xml'
#: Set to 1 to keep rmw_fastrtps's shared-memory transport.
KEEP_SHM = 'ASSIST_FASTDDS_SHM'
_FAST_DDS_RMWS = ('', 'rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp')
_USER_CHOICES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE', 'FASTDDS_BUILTIN_TRANSPORTS')


def transport_env(env: Mapping[str, str]) -> dict[str, str]:
    """The variables to add to ``env`` (empty: leave it as it is)."""
    if env.get(KEEP_SHM, '').strip().lower() in ('1', 'true', 'yes', 'on'):
        return {}
    if env.get('RMW_IMPLEMENTATION', '').strip() not in _FAST_DDS_RMWS:
        return {}
    if any(env.get(k, '').strip() for k in _USER_CHOICES) or env.get('ROS_LOCALHOST_ONLY', '').strip() == '1':
        return {}
    scope = env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip()
    if scope == 'LOCALHOST':
        if env.get('ROS_STATIC_PEERS', '').strip():
            return {}
        profile = str(LOCALHOST_UDP_PROFILE)
        return {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT',
                'FASTRTPS_DEFAULT_PROFILES_FILE': profile, 'FASTDDS_DEFAULT_PROFILES_FILE': profile}
    if scope in ('', 'SUBNET', 'SYSTEM_DEFAULT'):
        return {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
    return {}


def discovery_label(env: Mapping[str, str]) -> str:
    """How a process with ``env`` discovers and talks, for a start-up line."""
    if env.get('FASTRTPS_DEFAULT_PROFILES_FILE', '') == str(LOCALHOST_UDP_PROFILE):
        return 'LOCALHOST discovery, UDP only'
    scope = env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '') or 'SUBNET'
    return f'{scope} discovery' + (', UDP only' if env.get('FASTDDS_BUILTIN_TRANSPORTS') == 'UDPv4' else '')
