"""ContinuousTarget (the published glass target never jumps) and ResumeReference (after a
hold the MPC tracks a reference that starts at the glass)."""
import numpy as np
import pytest

from assist_mpc.continuous_target import ContinuousTarget
from assist_mpc.resume_reference import ResumeReference


def test_the_target_follows_a_smooth_estimate_exactly():
    tgt = ContinuousTarget(1.0)
    for k in range(100):
        t = 0.01 * k
        x, v = tgt.update(t, 0.4 * t, 0.4)
        assert x == pytest.approx(0.4 * t) and v == 0.4
    assert tgt.limited == 0


def test_a_snap_of_the_estimate_is_caught_up_at_the_bound_not_jumped():
    tgt = ContinuousTarget(1.0)
    tgt.update(0.0, 0.0, 0.0)
    xs = [tgt.update(0.01 * k, 0.09, 0.0)[0] for k in range(1, 12)]      # estimate snapped 90 mm
    assert np.max(np.abs(np.diff([0.0] + xs))) <= 0.01 + 1e-12           # 1 m/s * 10 ms per tick
    assert xs[8] == pytest.approx(0.09) and xs[-1] == pytest.approx(0.09)
    assert tgt.limited == 8
    x, _ = tgt.update(0.2, 0.5, 0.0)                                     # a late tick: 90 ms
    assert x == pytest.approx(0.09 + 0.09)


def test_the_published_velocity_is_bounded_and_time_never_goes_back():
    tgt = ContinuousTarget(1.0)
    tgt.update(1.0, 0.0, 0.0)
    assert tgt.update(0.5, 1.0, 5.0) == (0.0, 1.0)                       # earlier now: no motion
    with pytest.raises(ValueError):
        ContinuousTarget(0.0)


def test_the_resume_reference_starts_at_the_glass_and_reaches_the_live_one():
    r = ResumeReference(0.25, 0.01)
    live = np.full(5, 1.0)
    assert np.array_equal(r.horizon(live), live) and not r.active
    r.engage(0.2)
    firsts = []
    while r.active:
        h = r.horizon(live)
        firsts.append(h[0])
        assert np.all(np.diff(np.concatenate([[firsts[-1] - 0.0025], h])) <= 0.0025 + 1e-12)
    assert np.all(np.diff(firsts) <= 0.0025 + 1e-12) and firsts[0] == pytest.approx(0.2025)
    assert len(firsts) == pytest.approx((1.0 - 0.2) / 0.0025, abs=2)
    assert np.array_equal(r.horizon(live), live)


def test_the_resume_reference_goes_either_way_and_ignores_a_nan_glass():
    r = ResumeReference(0.25, 0.01)
    r.engage(0.5)
    assert r.horizon(np.zeros(3))[0] == pytest.approx(0.4975)
    r.engage(float('nan'))
    assert not r.active
