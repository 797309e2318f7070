"""Root pytest configuration: markers from the path, and a ROS domain for in-process tests.

Markers (registered in pytest.ini), applied by :func:`pytest_collection_modifyitems`:

- ``unit``: ``src/<pkg>/test/`` — package unit tests, no node processes (``make test-unit``).
- ``graph``: ``tests/test_graph_*.py``, ``tests/test_foreign_driver.py``,
  ``tests/test_bag_replay.py`` — whole task graphs or bags replayed through them.
- ``process``: every other file in ``tests/`` except :data:`STATIC` — tests that start node
  processes (``assist node``, ``assist bag``, ``ros2 run``) (``make test-process``).

Files in :data:`STATIC` (checks on the sources, no processes) get no marker; ``make test``
runs everything, marked or not.

Fixture ``ros_domain``: a ``ROS_DOMAIN_ID`` of its own (one per test session, locked by
:func:`assist_bringup.testing.allocate_domain_id`) and localhost discovery, set in this
process's environment for the test, so in-process rclpy contexts created during the test
(``rclpy.init(context=...)``) never meet another run's nodes.
"""
from __future__ import annotations

import fnmatch
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent
GRAPH = ('test_graph_*.py', 'test_foreign_driver.py', 'test_bag_replay.py')
STATIC = ('test_package_manifests.py',)


def marker_for(path: Path) -> str | None:
    """``unit``, ``graph``, ``process`` or None for a test file (see module doc)."""
    try:
        rel = Path(path).resolve().relative_to(ROOT)
    except ValueError:
        return None
    parts = rel.parts
    if len(parts) >= 3 and parts[0] == 'src' and 'test' in parts[2:-1]:
        return 'unit'
    if len(parts) == 2 and parts[0] == 'tests':
        name = parts[1]
        if any(fnmatch.fnmatch(name, g) for g in GRAPH):
            return 'graph'
        if name in STATIC:
            return None
        return 'process'
    return None


def pytest_collection_modifyitems(config, items):
    for item in items:
        mark = marker_for(Path(str(item.path)))
        if mark is not None:
            item.add_marker(getattr(pytest.mark, mark))


@pytest.fixture(scope='session')
def _session_domain_id() -> int:
    from assist_bringup.testing import allocate_domain_id
    return allocate_domain_id()


@pytest.fixture
def ros_domain(_session_domain_id):
    from assist_bringup.graph.processes import use_domain
    with use_domain(_session_domain_id) as did:
        yield did


@pytest.fixture
def ros_context(ros_domain):
    """An rclpy context of its own, initialised in the test's ROS domain, shut down after."""
    import rclpy
    c = rclpy.Context()
    rclpy.init(context=c)
    yield c
    rclpy.shutdown(context=c)


#: The topic and type of :func:`player_bag`'s messages.
PLAYER_TOPIC = '/test/player_bag'


@pytest.fixture(scope='session')
def player_bag(tmp_path_factory) -> Path:
    """A 2 s rosbag2 folder with 20 ``std_msgs/Header`` on :data:`PLAYER_TOPIC` (10 Hz), for
    tests that start the player node."""
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Header

    from assist_bags.bag import BagWriter, TopicInfo, qos_dict
    path = tmp_path_factory.mktemp('player_bag') / 'bag'
    w = BagWriter(path)
    w.add_topic(TopicInfo(PLAYER_TOPIC, 'std_msgs/msg/Header', offered_qos_profiles=[qos_dict()]))
    t0 = 1_700_000_000 * 10**9
    for i in range(20):
        t = t0 + i * 10**8
        msg = Header(frame_id='world')
        msg.stamp.sec, msg.stamp.nanosec = divmod(t, 10**9)
        w.write(PLAYER_TOPIC, serialize_message(msg), t, t)
    w.close()
    return path
