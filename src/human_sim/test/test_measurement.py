"""The measurement model: random sample losses, latency, and the feed a subscriber sees."""
import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from human_sim.measurement import MeasurementModel
from human_sim.scene import HumanSim, MeasuredFeed


def test_dropout_prob_loses_samples_independently_and_deterministically():
    m = MeasurementModel(30.0, dropout_prob=0.3, seed=4)
    lost = np.array([m.dropped(k) for k in range(3000)])
    assert 0.27 < lost.mean() < 0.33
    assert np.array_equal(lost, [MeasurementModel(30.0, dropout_prob=0.3, seed=4).dropped(k) for k in range(3000)])
    other = np.array([MeasurementModel(30.0, dropout_prob=0.3, seed=5).dropped(k) for k in range(3000)])
    assert not np.array_equal(lost, other)                       # seeded by the scenario seed
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, lost.astype(int), 0])))[::2]
    assert runs.max() < 12                                        # no long windows: independent draws
    assert not any(MeasurementModel(30.0).dropped(k) for k in range(100))
    assert all(MeasurementModel(30.0, dropout_prob=1.0).dropped(k) for k in range(100))


def test_windows_and_probability_combine():
    m = MeasurementModel(10.0, dropouts=((1.0, 0.5),), dropout_prob=0.2, seed=1)
    assert all(m.dropped(k) for k in range(10, 15))               # the window loses all of its samples


@pytest.mark.parametrize('bad', [dict(latency_s=-0.01), dict(latency_s=float('inf')), dict(dropout_prob=1.5),
                                 dict(dropout_prob=-0.1)])
def test_nonsense_measurement_settings_are_refused(bad):
    with pytest.raises(ValueError):
        MeasurementModel(30.0, **bad)


def test_the_feed_delivers_each_sample_latency_after_its_stamp_in_order_lost_ones_never():
    p = load_scenario('feeding', 'moving_hand_f2', {'human.measurement.latency_s': 0.05,
                                                     'human.measurement.dropout_prob': 0.2, 'seed': 3}).params
    sim = HumanSim.for_task('feeding', p)
    assert sim.measurement.latency_s == 0.05 and sim.measurement.dropout_prob == 0.2
    feed = MeasuredFeed(sim)
    seen = []
    for t in np.arange(0.0, 3.0, 0.01):
        for s in feed.arrived(t):
            assert s.t + 0.05 <= t + 1e-9 < s.t + 0.05 + 0.01 + 1e-9   # arrives on the first step after t_k + L
            seen.append(s)
    stamps = [s.t for s in seen]
    expected = [k / 30 for k in range(sim.measurement.samples_until(2.99 - 0.05)) if not sim.measurement.dropped(k)]
    assert stamps == pytest.approx(expected)
    assert len(expected) < 0.9 * sim.measurement.samples_until(2.94)        # some were lost
    s = seen[10]                                                             # stamped at sample time, its values then
    np.testing.assert_allclose(s.position('right_hand'), sim.truth(s.t).position('right_hand'))


def test_the_feed_without_latency_delivers_a_sample_at_its_own_time():
    sim = HumanSim.for_task('dressing', load_scenario('dressing', 'dynamic_a1').params)
    feed = MeasuredFeed(sim)
    assert [s.t for s in feed.arrived(0.0)] == [0.0]
    assert [s.t for s in feed.arrived(0.1)] == pytest.approx([1 / 30, 2 / 30, 3 / 30])
    assert feed.arrived(0.1) == []


def test_sample_k_has_the_same_noise_and_loss_whatever_order_the_samples_are_asked_in():
    ks = [0, 1, 255, 256, 257, 1000, 3]
    fwd = MeasurementModel(30.0, noise_std=0.01, dropout_prob=0.3, seed=9)
    rev = MeasurementModel(30.0, noise_std=0.01, dropout_prob=0.3, seed=9)
    a = {k: (fwd.noise('right_hand/pose', k), fwd.dropped(k)) for k in ks}
    b = {k: (rev.noise('right_hand/pose', k), rev.dropped(k)) for k in reversed(ks)}
    for k in ks:
        np.testing.assert_array_equal(a[k][0], b[k][0])
        assert a[k][1] == b[k][1]
    assert not np.allclose(a[255][0], a[256][0])                            # across a block boundary too
    assert not np.allclose(fwd.noise('left_hand/pose', 5), fwd.noise('right_hand/pose', 5))   # per stream
    z = np.array([fwd.noise('head/pose', k) for k in range(3000)]) / 0.01
    assert abs(z.mean()) < 0.05 and abs(z.std() - 1.0) < 0.05            # unit normals, sigma applied
    big = fwd.noise('arm_axis/path', 7, 12)
    assert big.shape == (12,) and not np.allclose(big[:3], fwd.noise('arm_axis/path', 7))  # size has its own draws
