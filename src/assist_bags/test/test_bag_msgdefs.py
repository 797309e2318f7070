"""ros2msg schema text: dependencies included once, in the rosbag2 layout, parsable by mcap-ros2-support."""
import pytest
from mcap_ros2._dynamic import generate_dynamic

from assist_bags.bag.msgdefs import SEPARATOR, UnknownMessageType, field_types, message_definition


def test_pose_stamped_definition_has_every_dependency_once():
    text = message_definition('geometry_msgs/msg/PoseStamped')
    deps = [line[5:] for line in text.splitlines() if line.startswith('MSG: ')]
    assert set(deps) == {'std_msgs/Header', 'builtin_interfaces/Time', 'geometry_msgs/Pose',
                         'geometry_msgs/Point', 'geometry_msgs/Quaternion'}
    assert len(deps) == len(set(deps))
    assert text.count(SEPARATOR) == len(deps)
    assert 'std_msgs/Header header' in text.split(SEPARATOR)[0]


def test_definition_is_decodable_by_independent_parser():
    for t in ('visualization_msgs/msg/MarkerArray', 'nav_msgs/msg/Path', 'diagnostic_msgs/msg/DiagnosticArray',
              'sensor_msgs/msg/JointState', 'rcl_interfaces/msg/Log'):
        decoders = generate_dynamic(t, message_definition(t))
        assert t in decoders or t.replace('/msg/', '/') in decoders


def test_field_types_skip_constants_primitives_and_bounds():
    text = 'int8 A=1\nstring<=5 s\nfloat64[3] v\nPoint[] pts  # same package\nstd_msgs/Header h\nHeader h2\n'
    assert field_types(text, 'geometry_msgs') == ['geometry_msgs/Point', 'std_msgs/Header', 'std_msgs/Header']


def test_unknown_type_is_a_clear_error():
    with pytest.raises(UnknownMessageType, match='no_such_msgs'):
        message_definition('no_such_msgs/msg/Thing')
    with pytest.raises(UnknownMessageType, match='not a message type'):
        message_definition('justaname')
