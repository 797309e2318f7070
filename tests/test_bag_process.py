"""Recorder and player as real processes over Fast DDS, checked with independent decoders.

- a human_sim run recorded by the recorder node: every message decodes with
  mcap-ros2-support and rosbags and equals what a Listener received;
- the bag played back by ``assist bag play`` reaches another process unchanged;
- a recorder killed with SIGKILL leaves a bag whose intact part is readable.
"""
import io
import os
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import PoseStamped
from mcap.exceptions import McapError
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader
from mcap_ros2.reader import read_ros2_messages
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Header

from assist_bags.bag import decoded_messages, open_bag
from assist_bags.bag import metadata as md
from assist_bringup.testing import Listener, NodeProcess, isolated_domain, ros_env

MEAS = '/human/measured/right_hand/pose'
TRUTH = '/human/truth/right_hand/pose'


def _key(stamp):
    return (stamp.sec, stamp.nanosec)


def _wait_log(node, text, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if text in node.log_path.read_text(errors='replace'):
            return True
        time.sleep(0.1)
    return False


def _messages_on_disk(bag, topic):
    """Messages of ``topic`` in the bag's .mcap files as they are on disk at this moment, read
    with mcap's own stream reader (independent of assist_bags). A file still being written
    ends in a partial record: counting stops there, at the last complete chunk."""
    n = 0
    for f in sorted(bag.glob('*.mcap')):
        channels = {}
        try:
            for r in StreamReader(io.BytesIO(f.read_bytes()), validate_crcs=True).records:
                if isinstance(r, Channel):
                    channels[r.id] = r.topic
                elif isinstance(r, Message) and channels.get(r.channel_id) == topic:
                    n += 1
        except (McapError, EOFError, ValueError):
            pass
    return n


def _wait_on_disk(bag, topic, n, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if _messages_on_disk(bag, topic) >= n:
            return True
        time.sleep(0.1)
    return False


def _record_run(did, bag, lis, n_meas=45):
    rec = NodeProcess('assist_bringup', 'recorder', {'bag_dir': str(bag), 'discovery_period_s': 0.2},
                      domain_id=did)
    assert _wait_log(rec, 'recording'), rec.log_tail()
    with NodeProcess('human_sim', 'human_sim', {'scenario': 'moving_hand_f2', 'start_delay_s': 0.5},
                     domain_id=did) as sim:
        assert _wait_log(rec, f'subscribed to {MEAS}', 60), rec.log_tail()
        assert _wait_log(rec, f'subscribed to {TRUTH}', 60), rec.log_tail()
        assert lis.wait_for(MEAS, lis.count(MEAS) + n_meas, 60), sim.log_tail()
    # the last messages reach the recorder: on disk (chunks flushed every second) nearly all
    # that the listener heard, less the few a brand-new topic's discovery may cost; the
    # assertions after the stop decide
    for topic in (MEAS, TRUTH):
        _wait_on_disk(bag, topic, int(0.98 * lis.count(topic)) - 5, timeout=20)
    return rec


def test_record_decode_independently_and_play_back(tmp_path):
    bag = tmp_path / 'run'
    with isolated_domain() as did:
        with Listener({MEAS: PoseStamped, TRUTH: PoseStamped, '/assist/start': Header},
                      latched=('/assist/start',)) as lis:
            rec = _record_run(did, bag, lis)
            rc = rec.stop(timeout=20)
            log = rec.log_path.read_text()
            seen = {t: {_key(m.header.stamp): m for _, m in lis.messages[t]} for t in (MEAS, TRUTH)}
        assert rc == 0, log
        assert 'messages on' in log and MEAS in log  # per-topic summary at the end

        # metadata.yaml is rosbag2 metadata; rosbags opens the folder and decodes every message
        info = md.read(bag)
        assert info['custom_data'][md.STATE_KEY] == 'closed'
        ts = get_typestore(Stores.ROS2_JAZZY)
        rb = {}
        with Reader(bag) as r:
            assert r.message_count == info['message_count'] > 0
            for c, _, raw in r.messages():
                rb.setdefault(c.topic, []).append(ts.deserialize_cdr(raw, c.msgtype))
        mc = {}
        for f in info['relative_file_paths']:
            for m in read_ros2_messages(str(bag / f)):
                mc.setdefault(m.channel.topic, []).append(m.ros_msg)
        assert {t: len(v) for t, v in mc.items()} == {t: len(v) for t, v in rb.items()}
        assert sum(len(v) for v in mc.values()) == info['message_count']
        start_qos = [t['topic_metadata']['offered_qos_profiles'] for t in info['topics_with_message_count']
                     if t['topic_metadata']['name'] == '/assist/start'][0]
        assert start_qos[0]['durability'] == 'transient_local'
        assert len(rb['/assist/start']) == 1  # latched message published before subscribing

        # values: every message the Listener saw after the recorder's first one is in the bag, equal
        for t in (MEAS, TRUTH):
            bag_msgs = {(m.header.stamp.sec, m.header.stamp.nanosec): m for m in rb[t]}
            assert len(mc[t]) == len(bag_msgs)
            first = min(bag_msgs)
            expected = [k for k in seen[t] if k >= first]
            missing = [k for k in expected if k not in bag_msgs]
            assert len(expected) > 20 and len(missing) <= 0.02 * len(expected), (t, len(missing), len(expected))
            for k in expected:
                if k in bag_msgs:
                    a, b = seen[t][k].pose.position, bag_msgs[k].pose.position
                    assert (a.x, a.y, a.z) == (b.x, b.y, b.z)
            for m in mc[t]:
                b = bag_msgs[(m.header.stamp.sec, m.header.stamp.nanosec)]
                assert m.pose.position.z == b.pose.position.z and m.header.frame_id == 'world'

        # play back (remapping the measured stream) into another process; 4 s before the first
        # message, so the listener has discovered the player (a late join can take 2.5 s)
        recorded = decoded_messages(bag, [MEAS, TRUTH])
        with isolated_domain() as did2:
            with Listener({'/replay/meas': PoseStamped, TRUTH: PoseStamped}) as lis2:
                p = subprocess.run([sys.executable, '-m', 'assist_bringup.cli', 'bag', 'play', str(bag),
                                    '--topics', MEAS, TRUTH, '--remap', f'{MEAS}:=/replay/meas',
                                    '--delay', '4'], env=ros_env(did2), capture_output=True, text=True,
                                   timeout=120)
                assert p.returncode == 0, p.stderr
                lis2.wait_for('/replay/meas', len(recorded[MEAS]), 10)
                got = {'/replay/meas': lis2.messages['/replay/meas'], TRUTH: lis2.messages[TRUTH]}
        for src, dst in ((MEAS, '/replay/meas'), (TRUTH, TRUTH)):
            want = [_key(m.header.stamp) for _, m in recorded[src]]
            have = [_key(m.header.stamp) for _, m in got[dst]]
            assert len(have) >= 0.98 * len(want) and set(have) <= set(want)
            assert have == sorted(have)  # original order
            by = {_key(m.header.stamp): m for _, m in recorded[src]}
            for _, m in got[dst]:
                assert m.pose.position.z == by[_key(m.header.stamp)].pose.position.z
        # original timing: the replayed span is the recorded span (loose: loaded machine)
        rec_span = recorded[MEAS][-1][0] - recorded[MEAS][0][0]
        play_span = got['/replay/meas'][-1][0] - got['/replay/meas'][0][0]
        assert 0.7 * rec_span < play_span < 1.5 * rec_span + 0.5


def test_sigkill_leaves_intact_chunks_readable(tmp_path):
    bag = tmp_path / 'killed'
    with isolated_domain() as did:
        rec = NodeProcess('assist_bringup', 'recorder',
                          {'bag_dir': str(bag), 'chunk_size': 4096, 'flush_interval_s': 0.2}, domain_id=did)
        assert _wait_log(rec, 'recording'), rec.log_tail()
        with NodeProcess('human_sim', 'human_sim', {'scenario': 'moving_hand_f2', 'start_delay_s': 0.2},
                         domain_id=did) as sim:
            # the condition asserted below, before the kill: complete chunks on disk
            assert _wait_on_disk(bag, MEAS, 20), (rec.log_tail(), sim.log_tail())
            written = _messages_on_disk(bag, MEAS)
            os.killpg(rec.proc.pid, signal.SIGKILL)
            rec.proc.wait(10)
        rec.stop()
    b = open_bag(bag)
    msgs = decoded_messages(bag, [MEAS])
    assert len(msgs[MEAS]) >= written >= 20
    assert not b.closed
    p = subprocess.run([sys.executable, '-m', 'assist_bringup.cli', 'bag', 'info', str(bag)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert 'NOT CLOSED' in p.stdout and 'not closed' in p.stdout
    assert MEAS in p.stdout
