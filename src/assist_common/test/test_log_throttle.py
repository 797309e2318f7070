"""LogThrottle on a fake clock: one line per period, the count of those left out."""
import pytest

from assist_common.log_throttle import LogThrottle


class _Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_one_line_per_period_with_the_count_left_out():
    clock, lines = _Clock(), []
    th = LogThrottle(1.0, clock)
    assert th.emit(lines.append, 'refused a')
    for _ in range(3):
        clock.t += 0.2
        assert not th.emit(lines.append, 'refused b')
    clock.t += 0.45                     # 1.05 s after the first line
    assert th.emit(lines.append, 'refused c')
    assert lines == ['refused a', 'refused c (3 more in the last 1 s)']
    clock.t += 1.0
    assert th.emit(lines.append, 'refused d') and lines[-1] == 'refused d'


@pytest.mark.parametrize('period', [0.0, -1.0, float('nan')])
def test_a_period_that_is_not_positive_is_refused(period):
    with pytest.raises(ValueError, match='period_s'):
        LogThrottle(period)
