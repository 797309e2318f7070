"""Playback timing, /clock time and remap parsing."""
import pytest

from assist_bags.bag.schedule import bag_time_ns, parse_remap, schedule


def test_schedule_scales_by_rate_and_skips_before_offset():
    items = [(1_000_000_000 + i * 100_000_000, i) for i in range(10)]  # 10 Hz from t=1 s
    out = list(schedule(items, 1_000_000_000, rate=2.0, start_offset_s=0.25))
    assert [i for _, _, i in out] == list(range(3, 10))
    assert out[0][0] == pytest.approx(0.05 / 2.0)
    assert out[-1][0] - out[0][0] == pytest.approx(0.6 / 2.0)


def test_clock_time_matches_schedule():
    for rate in (0.5, 1.0, 3.0):
        for t, log_ns, _ in schedule([(2_500_000_000, None)], 1_000_000_000, rate, 0.5):
            assert abs(bag_time_ns(t, 1_000_000_000, rate, 0.5) - log_ns) <= 1


@pytest.mark.parametrize('rate,offset', [(0.0, 0.0), (-1.0, 0.0), (float('nan'), 0.0), (1.0, -1.0)])
def test_bad_rate_or_offset(rate, offset):
    with pytest.raises(ValueError):
        list(schedule([(0, None)], 0, rate, offset))


def test_parse_remap():
    assert parse_remap(['/a:=/b', '/c:=/d/e']) == {'/a': '/b', '/c': '/d/e'}
    for bad in ('/a', '/a:=', ':=/b', '/a=/b'):
        with pytest.raises(ValueError, match='FROM:=TO'):
            parse_remap([bad])
