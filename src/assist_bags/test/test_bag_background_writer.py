"""BackgroundWriter: the receiving side only queues; the writer thread writes a valid bag,
bounds its backlog, counts what it could not write, and flushes chunks on time."""
import errno
import threading

import pytest
from mcap_ros2.reader import read_ros2_messages
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Header

from assist_bags.bag import BagWriter, TopicInfo, open_bag
from assist_bags.bag.background_writer import BackgroundWriter
from assist_bags.bag.msgdefs import UnknownMessageType

HDR = 'std_msgs/msg/Header'


def _msg(topic, i):
    return (topic, serialize_message(Header(frame_id=f'{topic}:{i}')), 10**18 + i * 10**6, 10**18 + i * 10**6 - 7)


def test_batches_from_another_thread_make_a_bag_independent_readers_decode(tmp_path):
    d = tmp_path / 'bag'
    bw = BackgroundWriter(BagWriter(d, chunk_size=4096))
    for t in ('/a', '/b'):
        bw.add_topic(TopicInfo(t, HDR))

    def producer():
        for k in range(50):     # 50 polls of 20 messages, alternating topics
            assert bw.put([_msg('/a' if i % 2 else '/b', k * 20 + i) for i in range(20)]) == 0
    th = threading.Thread(target=producer)
    th.start()
    th.join()
    s = bw.close()
    assert s.counts == {'/a': 500, '/b': 500} and not any(s.failed.values())
    assert bw.written == 1000 and bw.queued == 0 and bw.queued_max >= 20
    ts = get_typestore(Stores.ROS2_JAZZY)
    with Reader(d) as r:
        ids = [ts.deserialize_cdr(raw, c.msgtype).frame_id for c, _, raw in r.messages()]
    assert len(ids) == 1000
    mc = list(read_ros2_messages(str(d / 'bag_0.mcap')))
    assert [m.ros_msg.frame_id for m in mc] == [f"{'/a' if i % 2 else '/b'}:{i}" for i in range(1000)]
    assert mc[5].log_time_ns - mc[5].publish_time_ns == 7


def test_unknown_type_is_refused_in_the_callers_thread(tmp_path):
    bw = BackgroundWriter(BagWriter(tmp_path / 'bag'))
    with pytest.raises(UnknownMessageType):
        bw.add_topic(TopicInfo('/x', 'no_such_pkg/msg/Nothing'))
    bw.close()


def test_full_backlog_drops_whole_batches_and_counts_them_failed(tmp_path):
    w = BagWriter(tmp_path / 'bag')
    gate, entered = threading.Event(), threading.Event()
    real_write = w.write

    def slow_write(*a):       # the disk stalls on the first message
        entered.set()
        gate.wait()
        real_write(*a)
    w.write = slow_write
    bw = BackgroundWriter(w, max_queued=100)
    bw.add_topic(TopicInfo('/a', HDR))
    assert bw.put([_msg('/a', 0)]) == 0
    assert entered.wait(30)
    assert bw.put([_msg('/a', i) for i in range(1, 91)]) == 0        # 91 waiting: fits
    assert bw.put([_msg('/a', i) for i in range(91, 111)]) == 20     # 111 > 100: dropped whole
    assert bw.dropped == 20 and bw.queued == 91 and bw.queued_max == 91
    gate.set()
    s = bw.close()
    assert s.counts == {'/a': 91} and s.failed == {'/a': 20}
    assert 'backlog full' in s.text() and '20 NOT written' in s.text()
    assert sum(1 for _ in open_bag(tmp_path / 'bag').messages()) == 91


def test_write_errors_are_counted_reported_and_the_bag_still_closes(tmp_path):
    w = BagWriter(tmp_path / 'bag', chunk_size=1024)
    errors = []
    bw = BackgroundWriter(w, on_error=errors.append)
    bw.add_topic(TopicInfo('/a', HDR))
    bw.put([_msg('/a', i) for i in range(10)])
    assert bw.sync(30)

    def full(_data):
        raise OSError(errno.ENOSPC, 'No space left on device')
    real = w._file.write
    w._file.write = full
    bw.put([_msg('/a', i) for i in range(10, 200)])
    assert bw.sync(30)
    w._file.write = real
    s = bw.close()
    assert bw.failed > 0 and s.failed['/a'] == bw.failed == len(errors)
    assert 'No space left' in str(errors[0])
    assert s.counts['/a'] == 200 - bw.failed


def test_pending_chunk_reaches_the_file_within_the_flush_interval(tmp_path):
    d = tmp_path / 'bag'
    bw = BackgroundWriter(BagWriter(d, chunk_size=1 << 20), flush_interval_s=0.05)
    bw.add_topic(TopicInfo('/a', HDR))
    bw.put([_msg('/a', i) for i in range(30)])     # far below one chunk
    done = threading.Event()
    for _ in range(600):                           # liveness bound only (30 s), no timing assert
        if sum(1 for _ in open_bag(d).messages()) == 30:
            done.set()
            break
        done.wait(0.05)
    assert done.is_set(), 'the pending chunk never reached the file before close'
    assert not open_bag(d).closed
    bw.close()
    assert open_bag(d).closed


def test_put_after_close_is_dropped_not_lost_silently(tmp_path):
    bw = BackgroundWriter(BagWriter(tmp_path / 'bag'))
    bw.add_topic(TopicInfo('/a', HDR))
    bw.put([_msg('/a', 0)])
    s = bw.close()
    assert s.counts == {'/a': 1}
    assert bw.put([_msg('/a', 1), _msg('/a', 2)]) == 2 and bw.dropped == 2
    assert bw.close().failed == {'/a': 2}
