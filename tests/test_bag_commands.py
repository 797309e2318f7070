"""``assist bag info|play`` on good, damaged and bad input (exit codes and messages)."""
import subprocess
import sys

import pytest
from mcap.writer import Writer
from rclpy.serialization import serialize_message
from std_msgs.msg import Header

from assist_bags.bag import BagWriter, TopicInfo, qos_dict
from assist_bringup.cli import main
from assist_bringup.testing import isolated_domain, ros_env


def _bag(d, n=3000, close=True):
    w = BagWriter(d, chunk_size=2048)
    w.add_topic(TopicInfo('/h', 'std_msgs/msg/Header', offered_qos_profiles=[qos_dict()]))
    w.add_topic(TopicInfo('/g', 'std_msgs/msg/Header'))
    for i in range(n):
        w.write('/h', serialize_message(Header(frame_id=str(i))), 10**18 + i * 10**6)
    if close:
        w.close()
    else:
        w._file.close()
    return d


def test_info_reports_counts_rates_and_unclosed(tmp_path, capsys):
    assert main(['bag', 'info', str(_bag(tmp_path / 'ok'))]) == 0
    out = capsys.readouterr().out
    assert 'State:             closed' in out and 'Count:    3000' in out and '1000.00 Hz' in out
    assert 'Duration:          2.999s' in out
    assert main(['bag', 'info', str(_bag(tmp_path / 'k', close=False))]) == 0
    out = capsys.readouterr().out
    assert 'NOT CLOSED' in out and 'not closed' in out


def test_bad_input_exits_2_with_a_message(tmp_path, capsys):
    (tmp_path / 'junk.mcap').write_bytes(b'\x00' * 100)
    for cmd in ('info', 'play'):
        assert main(['bag', cmd, str(tmp_path / 'junk.mcap')]) == 2
        assert 'not an MCAP file' in capsys.readouterr().err
        assert main(['bag', cmd, str(tmp_path / 'missing')]) == 2
        assert 'no such file' in capsys.readouterr().err
    f = _bag(tmp_path / 'b') / 'b_0.mcap'
    f.write_bytes(f.read_bytes()[:200])  # cut inside the first chunk: nothing intact
    assert main(['bag', 'info', str(tmp_path / 'b')]) == 2
    assert 'no readable messages' in capsys.readouterr().err
    assert main(['bag', 'play', str(_bag(tmp_path / 'r')), '--remap', 'nope']) == 2
    assert 'FROM:=TO' in capsys.readouterr().err


def _play(*args, timeout=60):
    with isolated_domain() as did:
        return subprocess.run([sys.executable, '-m', 'assist_bringup.cli', 'bag', 'play', *map(str, args),
                               '--delay', '0'], env=ros_env(did), capture_output=True, text=True, timeout=timeout)


def test_play_rejects_filter_matching_nothing_and_unknown_type(tmp_path):
    p = _play(_bag(tmp_path / 'b', n=10), '--topics', '/nothing', '/g')
    assert p.returncode == 2 and 'matches no recorded messages' in p.stderr
    f = tmp_path / 'u.mcap'
    with open(f, 'wb') as fh:
        w = Writer(fh)
        w.start('ros2', 'test')
        sid = w.register_schema('no_such_msgs/msg/Thing', 'ros2msg', b'int32 x\n')
        cid = w.register_channel('/t', 'cdr', sid)
        w.add_message(cid, 1, b'\x00\x01\x00\x00\x05\x00\x00\x00', 1)
        w.finish()
    p = _play(f)
    assert p.returncode == 2 and "unknown message type 'no_such_msgs/msg/Thing'" in p.stderr


def test_play_damaged_tail_plays_intact_part_and_says_what_was_skipped(tmp_path):
    d = _bag(tmp_path / 'd', n=600)
    f = d / 'd_0.mcap'
    data = f.read_bytes()
    f.write_bytes(data[:len(data) * 2 // 3])
    p = _play(d, '--rate', '20')
    assert p.returncode == 0, p.stderr
    n = int(p.stdout.split('played ')[1].split()[0])
    assert 100 < n < 600
    assert 'skipped' in p.stdout and 'd_0.mcap' in p.stdout
    assert 'playing what is intact' in p.stderr


@pytest.mark.parametrize('bad', [['--rate', '0'], ['--start-offset', '-1']])
def test_play_bad_rate_or_offset(tmp_path, bad, capsys):
    assert main(['bag', 'play', str(_bag(tmp_path / 'b', n=5)), *bad]) == 2
    assert 'rate' in capsys.readouterr().err
