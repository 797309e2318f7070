"""Reader: intact part of killed/truncated/damaged files, and clear errors for non-bags."""
import pytest
from rclpy.serialization import serialize_message
from std_msgs.msg import Header

from assist_bags.bag import BagError, BagWriter, TopicInfo, decoded_messages, open_bag


def _unclosed(d, n=2000):
    """A bag as a SIGKILL leaves it: writer never closed."""
    w = BagWriter(d, chunk_size=2048)
    w.add_topic(TopicInfo('/h', 'std_msgs/msg/Header'))
    for i in range(n):
        w.write('/h', serialize_message(Header(frame_id=str(i))), 10**18 + i * 10**6)
    w._file.close()
    return d / f'{d.name}_0.mcap'


def test_unclosed_file_yields_a_prefix_and_says_not_closed(tmp_path):
    f = _unclosed(tmp_path / 'k')
    bag = open_bag(tmp_path / 'k')
    n = sum(1 for _ in bag.messages())
    ids = [int(m.frame_id) for _, m in decoded_messages(tmp_path / 'k')['/h']]
    assert 1000 < len(ids) < 2000 and ids == list(range(len(ids)))
    assert not bag.closed and bag.damaged and 'not closed' in bag.damaged[0].text()
    assert n == len(ids) and f.is_file()


@pytest.mark.parametrize('frac', [0.13, 0.5, 0.77, 0.999])
def test_truncated_anywhere_reads_intact_chunks(tmp_path, frac):
    d = tmp_path / 'b'
    w = BagWriter(d, chunk_size=2048)
    w.add_topic(TopicInfo('/h', 'std_msgs/msg/Header'))
    for i in range(3000):
        w.write('/h', serialize_message(Header(frame_id=str(i))), 10**18 + i)
    w.close()
    f = d / 'b_0.mcap'
    data = f.read_bytes()
    f.write_bytes(data[:int(len(data) * frac)])
    bag = open_bag(d)
    ids = [int(m.frame_id) for _, m in decoded_messages(d)['/h']] if frac > 0.05 else []
    assert ids == list(range(len(ids)))
    assert len(ids) >= 3000 * frac * 0.5
    list(bag.messages())
    assert not bag.closed


def test_corrupt_chunk_stops_there_and_reports(tmp_path):
    d = tmp_path / 'b'
    w = BagWriter(d, chunk_size=2048, compression='none')
    w.add_topic(TopicInfo('/h', 'std_msgs/msg/Header'))
    for i in range(3000):
        w.write('/h', serialize_message(Header(frame_id=f'{i:06d}')), 10**18 + i)
    w.close()
    f = d / 'b_0.mcap'
    data = bytearray(f.read_bytes())
    k = data.find(b'001500')
    data[k:k + 6] = b'XXXXXX'  # breaks the chunk's CRC
    f.write_bytes(bytes(data))
    bag = open_bag(d)
    n = sum(1 for _ in bag.messages())
    assert 1000 < n < 1500
    assert bag.damaged and 'damaged' in bag.damaged[0].text() and 'CRC' in bag.damaged[0].text().upper()


def test_not_a_bag(tmp_path):
    with pytest.raises(BagError, match='no such'):
        open_bag(tmp_path / 'nope')
    with pytest.raises(BagError, match='not a bag'):
        open_bag(tmp_path)
    (tmp_path / 'x.mcap').write_bytes(b'hello world, not mcap')
    with pytest.raises(BagError, match='not an MCAP'):
        open_bag(tmp_path / 'x.mcap')
    (tmp_path / 'm').mkdir()
    (tmp_path / 'm' / 'metadata.yaml').write_text('rosbag2_bagfile_information: {version: 9, storage_identifier: sqlite3, relative_file_paths: [a.db3]}\n')
    with pytest.raises(BagError, match='not mcap'):
        open_bag(tmp_path / 'm')
