"""End of the transport from the controller's own input: the hand moved, came to rest, the
command settled (placement.py)."""
import numpy as np
import pytest

from assist_estimator.placement import PlacementDetector, RestDetector


def test_rest_detector_difference_is_speed_times_window():
    r = RestDetector(window_s=0.5, tolerance_m=0.02)
    for k in range(101):                       # 100 Hz, 0.1 m/s along x for 1 s
        t = 0.01 * k
        r.add(t, [0.1 * t, 0, 0])
        if t < 1.0 - 1e-9:
            assert r.difference(t) is None     # two full windows are needed
    assert r.difference(1.0) == pytest.approx(0.1 * 0.5, abs=2e-3)
    assert not r.still(1.0)
    r.reset()
    for k in range(101):
        r.add(2.0 + 0.01 * k, [0.05, 0, 0])
    assert r.still(3.0) and r.difference(3.0) == pytest.approx(0.0, abs=1e-12)


def test_placed_only_after_the_hand_has_stopped_and_stayed_still():
    """A hand that keeps moving 1 s past t = 2 s is not
    placed while moving; placed once still for the window (and the command still)."""
    s = PlacementDetector(window_s=0.5, tolerance_m=0.01, min_travel_m=0.1)
    done_at = None
    for k in range(80):
        t = 0.1 * k
        x = 0.1 * min(t, 3.0)                  # moves until t = 3 s, 0.3 m
        if s.add(t, [x, 0, 0], [x, 0.25, 0]) and done_at is None:
            done_at = t
    # window means differ by v(1 - u)^2 at u = t - 3 s in [0.5, 1): within 1 cm from
    # u = 1 - sqrt(tol / v) = 0.68 s, then still for 0.5 s -> about 4.18 s (0.1 s grid)
    assert done_at is not None and 4.1 < done_at < 4.35
    assert s.moved and s.travel > 0.1


def test_a_hand_that_never_carried_the_box_never_ends_the_task():
    s = PlacementDetector(window_s=0.5, tolerance_m=0.02, min_travel_m=0.1)
    rng = np.random.default_rng(0)
    for k in range(600):                       # 6 s of tremor around one point, 1 cm sigma
        t = 0.01 * k
        h = 0.01 * rng.standard_normal(3)
        assert not s.add(t, h, h + [0, 0.25, 0])
    assert not s.moved


def test_a_moving_command_or_a_hold_delays_the_end():
    s = PlacementDetector(window_s=0.5, tolerance_m=0.02, min_travel_m=0.1)
    t = 0.0
    for k in range(300):                       # the hand carries 0.3 m in 3 s, then stops
        t = 0.01 * k
        x = 0.1 * min(t, 2.0)
        # the command lags: still moving for 1 s after the hand stops
        c = 0.1 * min(max(t - 1.0, 0.0), 2.0)
        done = s.add(t, [x, 0, 0], [c, 0, 0])
        if t < 3.5:
            assert not done, t
    s.reset()                                  # a hold at t = 3 s: stillness must be seen again
    ends = [3.0 + 0.01 * k for k in range(1, 200) if s.add(3.0 + 0.01 * k, [0.2, 0, 0], [0.2, 0, 0])]
    assert ends and ends[0] >= 3.0 + 1.5 - 1e-6   # 2 windows to be covered, then 1 window still
