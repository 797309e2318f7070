"""Which measurement samples human_sim publishes when (SampleSchedule, no ROS)."""
import pytest

from human_sim.sample_schedule import SampleSchedule


def test_nothing_before_the_start_then_each_sample_once_in_order():
    s = SampleSchedule(30.0)
    assert list(s.due(-0.5)) == []
    assert list(s.due(-1e-3)) == []
    assert list(s.due(0.0)) == [0]
    assert list(s.due(0.0)) == []                 # never twice
    assert list(s.due(0.1)) == [1, 2, 3]          # t_k = k/30 <= 0.1
    seen = [0, 1, 2, 3]
    t = 0.1
    while t < 2.0:
        t += 0.013                                # a loop period unrelated to the sample period
        seen += list(s.due(t))
    assert seen == list(range(len(seen)))
    assert seen[-1] == int(t * 30 + 1e-9)
    assert s.skipped == 0


def test_a_start_heard_late_skips_only_the_stale_backlog():
    s = SampleSchedule(10.0, max_backlog_s=1.0)
    due = list(s.due(5.05))                       # start stamp 5.05 s in the past
    assert due == list(range(41, 51))             # t_k in (4.05, 5.05]: the last second
    assert s.skipped == 41
    assert list(s.due(5.2)) == [51, 52]


def test_rejects_nonsense():
    with pytest.raises(ValueError):
        SampleSchedule(0.0)
    with pytest.raises(ValueError):
        SampleSchedule(10.0, max_backlog_s=-1.0)
