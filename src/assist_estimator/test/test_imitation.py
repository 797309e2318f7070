"""Direct imitation (eqs. 2.1-2.4), hold on unusable input, settle detection."""
import numpy as np

from assist_estimator.imitation import DirectImitation, SettleDetector, TargetHold

O = np.array([0.0, 0.25, 0.0])


def test_direct_imitation_is_the_previous_sample_plus_offset():
    d = DirectImitation(O)
    assert d.target() is None
    d.add_sample(0.0, [0, 0, 0], [0, 0, 0.1])
    p, v = d.target()
    assert np.allclose(p, O) and np.allclose(v, [0, 0, 0.1])          # eq. 2.1, 2.2
    for k in range(1, 5):
        d.add_sample(0.1 * k, [0, 0, 0.01 * k], [0, 0, 0.1 * (k + 1)])
        p, v = d.target()
        assert np.allclose(p, [0, 0.25, 0.01 * (k - 1)])               # eq. 2.3
        assert np.allclose(v, [0, 0, 0.1 * k])                         # eq. 2.4, no offset
    assert d.last_sample_time == 0.4


def test_hold_on_stale_lost_or_nan_input_never_moves():
    h = TargetHold(O, input_timeout_s=0.5)
    assert h.command(None, None, np.inf) is None                         # nothing yet: nothing
    c = h.command([0.1, 0.0, 0.2], [0.1, 0, 0], 0.05)
    assert not c.holding and np.allclose(c.position, [0.1, 0.25, 0.2])
    for args, kw in [(([0.5, 0, 0], [1, 0, 0], 0.6), {}),                # stale
                     (([0.5, 0, 0], [1, 0, 0], 0.0), {'usable': False, 'reason': 'track lost'}),
                     (([np.nan, 0, 0], [1, 0, 0], 0.0), {}),
                     (([0.5, 0, 0], [np.inf, 0, 0], 0.0), {})]:
        held = h.command(*args, **kw)
        assert held.holding and held.reason
        assert np.allclose(held.position, [0.1, 0.25, 0.2]) and np.allclose(held.velocity, 0)
    assert 'lost' in h.command([0.5, 0, 0], None, 0.0, usable=False, reason='track lost').reason


def test_settle_detector_waits_for_path_end_and_stillness():
    s = SettleDetector(path_end_s=2.0, window_s=0.5, tolerance_m=0.01)
    done_at = None
    for k in range(60):
        t = 0.1 * k
        x = 0.1 * min(t, 3.0)                     # keeps moving 1 s after the path end
        if s.add(t, [x, 0, 0]) and done_at is None:
            done_at = t
    assert done_at is not None and 3.4 < done_at < 4.2
