"""Stream gaps: the largest gap, where it is, the counts over K periods and a bound; the bag
command reads header stamps and receive times apart."""
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from assist_bags.bag import BagWriter, TopicInfo
from assist_bags.bag.stream_gaps import stream_gaps
from assist_bags.bag_commands import gaps_table

pytestmark = pytest.mark.unit


def test_a_stall_in_a_500_hz_stream_is_found_and_counted():
    t = list(np.arange(0, 1.0, 0.002))
    t = t[:200] + [x + 0.333 for x in t[200:]]       # a 335 ms stop after 0.398 s
    g = stream_gaps(t)
    assert g.period_s == pytest.approx(0.002)
    assert g.max_gap_s == pytest.approx(0.335)
    assert g.max_gap_at_s == pytest.approx(0.398)
    assert (g.over_periods, g.over_bound, g.backwards) == (1, 1, 0)


def test_jitter_below_the_bounds_is_no_stall_and_stamps_going_back_are_counted_apart():
    rng = np.random.default_rng(0)
    t = np.cumsum(0.002 + rng.uniform(-5e-4, 5e-4, 1000))
    g = stream_gaps(t)
    assert g.over_periods == 0 and g.over_bound == 0 and g.max_gap_s < 0.003
    back = stream_gaps([0.0, 0.002, 0.001, 0.004])
    assert back.backwards == 1 and back.max_gap_s == pytest.approx(0.003)
    assert stream_gaps([1.0]).count == 1 and stream_gaps([]).max_gap_s == 0.0


def test_a_nominal_period_overrides_the_median():
    g = stream_gaps([0.0, 0.012, 0.024, 0.036], period_s=0.002)
    assert g.period_s == 0.002 and g.over_periods == 3 and g.over_bound == 0


def test_bag_gaps_reads_the_loops_stamps_and_the_receive_times_apart(tmp_path):
    """The loop ran on (stamps every 2 ms); delivery stopped for 100 ms (receive times): the
    stall shows in the recorded column only. A message without a header has no stamp column."""
    d = tmp_path / 'b'
    w = BagWriter(d)
    w.add_topic(TopicInfo('/joint_states', 'sensor_msgs/msg/JointState'))
    w.add_topic(TopicInfo('/cmd', 'std_msgs/msg/Float64MultiArray'))
    t0 = 1_700_000_000 * 10**9
    for i in range(300):
        stamp = t0 + i * 2_000_000
        recv = stamp + (100_000_000 if i >= 150 else 0) + 300_000
        js = JointState()
        js.header.stamp.sec, js.header.stamp.nanosec = divmod(stamp, 10**9)
        w.write('/joint_states', serialize_message(js), recv)
        w.write('/cmd', serialize_message(Float64MultiArray(data=[0.0] * 6)), recv)
    w.close()
    table = gaps_table(d)
    js = table['/joint_states']
    assert js['stamp']['max_gap_s'] == pytest.approx(0.002) and js['stamp']['over_periods'] == 0
    assert js['recorded']['max_gap_s'] == pytest.approx(0.102)
    assert js['recorded']['max_gap_at_s'] == pytest.approx(0.298)
    assert js['recorded']['over_bound'] == 1
    assert table['/cmd']['stamp'] is None and table['/cmd']['recorded']['over_periods'] == 1
    assert list(gaps_table(d, ['/cmd'])) == ['/cmd']
