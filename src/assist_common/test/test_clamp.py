"""clamp and elapsed: bounds, the cap, and what a stamp ahead of now or a NaN gives."""
import math

import pytest

from assist_common.clamp import clamp, elapsed


@pytest.mark.parametrize('x, want', [(-1.0, 0.0), (0.0, 0.0), (0.3, 0.3), (1.0, 1.0), (2.5, 1.0)])
def test_clamp_bounds_to_the_range(x, want):
    assert clamp(x, 0.0, 1.0) == want


def test_clamp_keeps_nan_as_np_clip_does():
    assert math.isnan(clamp(math.nan, 0.0, 1.0))
    assert clamp(-math.inf, 0.0, 1.0) == 0.0 and clamp(math.inf, 0.0, 1.0) == 1.0


def test_elapsed_is_the_time_since_bounded_by_the_cap():
    assert elapsed(10.25, 10.0, 0.5) == pytest.approx(0.25)
    assert elapsed(12.0, 10.0, 0.5) == 0.5                   # an old sample: at most the cap
    assert elapsed(10.0, 10.0, 0.5) == 0.0


@pytest.mark.parametrize('now, since', [(10.0, 10.2), (math.nan, 10.0), (10.0, math.nan), (10.0, math.inf)])
def test_elapsed_is_zero_for_a_stamp_ahead_or_not_a_number(now, since):
    assert elapsed(now, since, 0.5) == 0.0


def test_elapsed_of_an_infinitely_old_stamp_is_the_cap():
    assert elapsed(10.0, -math.inf, 0.5) == 0.5
