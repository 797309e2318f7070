"""BagWriter: files that independent readers (rosbags, mcap-ros2-support) decode completely."""
import errno

import pytest
from geometry_msgs.msg import PoseStamped
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Header

from assist_bags.bag import BagWriteError, BagWriter, TopicInfo, open_bag, qos_dict
from assist_bags.bag.writer import BagExistsError

POSE = 'geometry_msgs/msg/PoseStamped'


def _pose(i: int) -> bytes:
    m = PoseStamped()
    m.header.frame_id = 'world'
    m.header.stamp.sec, m.header.stamp.nanosec = 100 + i // 100, (i % 100) * 10_000_000
    m.pose.position.x, m.pose.orientation.w = float(i), 1.0
    return serialize_message(m)


def _write(d, n=500, **kw):
    w = BagWriter(d, **kw)
    w.add_topic(TopicInfo('/p', POSE, offered_qos_profiles=[qos_dict(reliability='best_effort', depth=5)]))
    w.add_topic(TopicInfo('/h', 'std_msgs/msg/Header', offered_qos_profiles=[qos_dict(durability='transient_local')]))
    for i in range(n):
        w.write('/p', _pose(i), 10**18 + i * 10**7, 10**18 + i * 10**7 - 1000)
        if i % 10 == 0:
            w.write('/h', serialize_message(Header(frame_id=f'h{i}')), 10**18 + i * 10**7 + 1)
    return w


@pytest.mark.parametrize('compression', ['zstd', 'lz4', 'none'])
def test_independent_readers_decode_every_message(tmp_path, compression):
    d = tmp_path / 'bag'
    summary = _write(d, chunk_size=8192, compression=compression).close()
    assert summary.counts == {'/p': 500, '/h': 50} and summary.total == 550
    ts = get_typestore(Stores.ROS2_JAZZY)
    with Reader(d) as r:  # rosbags reads the folder through metadata.yaml
        assert r.message_count == 550
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in r.connections}
        assert qos['/p'].reliability.name == 'BEST_EFFORT' and qos['/h'].durability.name == 'TRANSIENT_LOCAL'
        xs = [ts.deserialize_cdr(raw, c.msgtype).pose.position.x for c, _, raw in r.messages() if c.topic == '/p']
    assert xs == [float(i) for i in range(500)]
    msgs = list(read_ros2_messages(str(d / 'bag_0.mcap')))
    assert len(msgs) == 550
    p = [m for m in msgs if m.channel.topic == '/p']
    assert [m.ros_msg.pose.position.x for m in p] == xs
    assert p[3].log_time_ns - p[3].publish_time_ns == 1000
    with open(d / 'bag_0.mcap', 'rb') as f:
        rd = make_reader(f)
        s = rd.get_summary()
        assert rd.get_header().profile == 'ros2'
        assert {sc.encoding for sc in s.schemas.values()} == {'ros2msg'}
        assert {c.message_encoding for c in s.channels.values()} == {'cdr'}
        assert len(s.chunk_indexes) > 3
        assert {ci.compression for ci in s.chunk_indexes} == {'' if compression == 'none' else compression}
        assert 'rosbag2' in {m.name for m in rd.iter_metadata()}


def test_split_by_size_and_duration_keeps_every_message(tmp_path):
    for kw in ({'max_file_size': 4000}, {'max_file_duration_ns': 10**9}):
        d = tmp_path / f'b{len(kw)}{list(kw)[0]}'
        s = _write(d, chunk_size=4096, **kw).close()
        assert len(s.files) > 2
        assert sum(f.message_count for f in s.files) == 550
        if 'max_file_duration_ns' in kw:
            assert all(f.end_ns - f.start_ns < 10**9 for f in s.files)
        with Reader(d) as r:
            assert r.message_count == 550 and len(list(r.messages())) == 550
        assert sum(1 for _ in open_bag(d).messages()) == 550


def test_refuses_existing_folder_and_bad_options(tmp_path):
    (tmp_path / 'x').mkdir()
    (tmp_path / 'x' / 'f').write_text('')
    with pytest.raises(BagExistsError):
        BagWriter(tmp_path / 'x')
    with pytest.raises(ValueError, match='compression'):
        BagWriter(tmp_path / 'y', compression='gzip')


def test_write_failure_is_counted_and_raised(tmp_path):
    w = _write(tmp_path / 'b', n=10, chunk_size=1024)

    def full(_data):
        raise OSError(errno.ENOSPC, 'No space left on device')
    w._file.write = full
    failures = 0
    for i in range(100):
        try:
            w.write('/p', _pose(i), 2 * 10**18 + i)
        except BagWriteError as exc:
            failures += 1
            assert 'No space left' in str(exc)
    assert failures > 0 and w.failed['/p'] == failures
    assert w.counts['/p'] == 10 + 100 - failures
