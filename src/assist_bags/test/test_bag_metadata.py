"""metadata.yaml: rosbag2 v9 keys, round trip, and clear errors."""
import pytest

from assist_bags.bag import metadata as md


def test_info_dict_counts_times_and_state(tmp_path):
    f0, f1 = md.FileStats('b_0.mcap'), md.FileStats('b_1.mcap')
    for t in (5, 3, 9):
        f0.add(t)
    f1.add(20)
    topics = [md.TopicInfo('/a', 'std_msgs/msg/Header', offered_qos_profiles=[md.qos_dict()])]
    info = md.bag_info_dict(topics, {'/a': 4}, [f0, f1], closed=False)
    assert info['starting_time']['nanoseconds_since_epoch'] == 3
    assert info['duration']['nanoseconds'] == 17
    assert info['files'][0]['duration']['nanoseconds'] == 6
    assert info['relative_file_paths'] == ['b_0.mcap', 'b_1.mcap']
    assert info['custom_data'][md.STATE_KEY] == 'recording'
    md.write(tmp_path, info)
    back = md.read(tmp_path)
    assert back == info


def test_read_rejects_non_rosbag2_yaml(tmp_path):
    (tmp_path / 'metadata.yaml').write_text('foo: 1\n')
    with pytest.raises(md.MetadataError, match='rosbag2_bagfile_information'):
        md.read(tmp_path)
    (tmp_path / 'metadata.yaml').write_text('a: [\n')
    with pytest.raises(md.MetadataError, match='not YAML'):
        md.read(tmp_path)


def test_qos_yaml_round_trip():
    q = [md.qos_dict(reliability='best_effort', depth=5)]
    assert md.parse_qos_yaml(md.qos_yaml(q)) == q
    assert md.parse_qos_yaml('') == [] and md.parse_qos_yaml('[') == []
