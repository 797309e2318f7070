"""Wilson intervals, quantiles and bins."""
import numpy as np
import pytest

from assist_bringup.eval.stats import Rate, bin_edges, bin_index, quantiles, rate, wilson


def test_wilson_known_values():
    assert wilson(0, 10) == pytest.approx((0.0, 0.27753), abs=1e-5)
    assert wilson(5, 10) == pytest.approx((0.23659, 0.76341), abs=1e-5)
    assert wilson(10, 10) == pytest.approx((0.72247, 1.0), abs=1e-5)
    assert wilson(81, 100) == pytest.approx((0.72221, 0.87485), abs=1e-4)   # by hand, z = 1.96
    assert wilson(0, 0) == (0.0, 1.0)


def test_wilson_contains_the_estimate_and_narrows_with_n():
    for k, n in ((1, 3), (7, 9), (300, 1000)):
        lo, hi = wilson(k, n)
        assert lo <= k / n <= hi
    assert np.diff(wilson(500, 1000)) < np.diff(wilson(50, 100))
    with pytest.raises(ValueError):
        wilson(11, 10)


def test_rate_ignores_none():
    r = rate([True, False, None, True])
    assert (r.k, r.n, r.rate) == (2, 3, pytest.approx(2 / 3))
    assert Rate(0, 0).rate is None


def test_quantiles():
    q = quantiles([None, 1.0, 2.0, 3.0, float('nan'), 4.0, 5.0])
    assert q['n'] == 5 and q['p50'] == 3.0 and q['min'] == 1.0 and q['max'] == 5.0
    assert quantiles([])['p50'] is None


def test_bins():
    e = bin_edges(0.0, 1.0, 4)
    assert list(e) == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert [bin_index(v, e) for v in (0.0, 0.2499, 0.25, 0.99, 1.0, 1.5, -1.0)] == [0, 0, 1, 3, 3, 3, 0]
    assert bin_index(3.0, bin_edges(3.0, 3.0, 5)) == 0
