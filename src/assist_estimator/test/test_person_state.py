"""Person state: the filtered points with their velocities, and their prediction."""
import numpy as np
import pytest

from assist_estimator.person_state import PersonState, PointTrack, RawTrack, TrackConfig

RATE = 30.0


def _run(track, truth, n=300, sigma=0.005, seed=0):
    """Feed n samples of truth(t) (n_points, 3) with white noise; the errors after settling."""
    rng = np.random.default_rng(seed)
    errs, verrs = [], []
    for k in range(n):
        t = k / RATE
        p, v = truth(t)
        assert track.update(t, p + sigma * rng.standard_normal(p.shape))
        if k > 60:
            est = track.at(t)
            errs.append(est[0] - p)
            verrs.append(est[1] - v)
    return np.array(errs), np.array(verrs)


def test_a_still_point_is_seen_with_less_noise_than_a_sample_has():
    sigma = 0.005
    tr = PointTrack(1, TrackConfig(noise_std_m=sigma, accel_psd=0.1))
    e, ve = _run(tr, lambda t: (np.zeros((1, 3)), np.zeros((1, 3))), sigma=sigma)
    assert e.std() < 0.75 * sigma
    # the velocity of two raw samples differenced would scatter by sigma sqrt(2) * rate
    assert ve.std() < 0.5 * sigma * np.sqrt(2.0) * RATE


def test_a_point_at_constant_velocity_is_followed_and_predicted():
    v = np.array([[0.2, -0.1, 0.05]])
    tr = PointTrack(1, TrackConfig(noise_std_m=0.001, accel_psd=0.1))
    e, ve = _run(tr, lambda t: (v * t, v), sigma=0.001)
    assert np.abs(ve.mean(axis=0)).max() < 0.01
    t_last = tr.stamp
    ahead = tr.at(t_last + 0.1)[0]
    np.testing.assert_allclose(ahead, v * (t_last + 0.1), atol=0.008)


def test_prediction_stops_at_the_horizon():
    tr = PointTrack(1, TrackConfig(noise_std_m=0.0, max_horizon_s=0.2))
    tr.update(0.0, [[0.0, 0.0, 0.0]])
    tr.update(0.1, [[0.1, 0.0, 0.0]])
    assert tr.at(5.0)[0][0, 0] == pytest.approx(tr.at(0.3)[0][0, 0])
    assert tr.horizon(0.05) == 0.0                     # a time before the stamp predicts nothing


def test_a_hinged_part_keeps_its_root_still_while_the_tip_moves():
    """The arm swinging about the shoulder (index 3): with one q for every point the
    shoulder's velocity noise moves it by millimetres at a 0.1 s horizon; hinged, not."""
    omega, L = 1.5, np.array([0.6, 0.35, 0.3, 0.0])

    def arm(t):
        ang = 0.26 * np.sin(omega * t)
        dang = 0.26 * omega * np.cos(omega * t)
        pts = np.stack([L * np.cos(ang), np.zeros(4), L * np.sin(ang)], axis=1)
        vel = np.stack([-L * np.sin(ang) * dang, np.zeros(4), L * np.cos(ang) * dang], axis=1)
        return pts, vel

    def root_error(root):
        tr = PointTrack(4, TrackConfig(noise_std_m=0.004, accel_psd=1.0), root=root)
        rng = np.random.default_rng(3)
        errs = []
        for k in range(400):
            t = k / RATE
            p, _ = arm(t)
            tr.update(t, p + 0.004 * rng.standard_normal(p.shape))
            if k > 60:
                errs.append(np.linalg.norm(tr.at(t + 0.1)[0][3]))
        return np.sqrt(np.mean(np.square(errs)))

    assert root_error(3) < 0.5 * root_error(None)


def test_the_estimated_speed_is_bounded():
    tr = PointTrack(1, TrackConfig(noise_std_m=0.0, max_speed_mps=2.0))
    tr.update(0.0, [[0.0, 0.0, 0.0]])
    tr.update(0.01, [[1.0, 0.0, 0.0]])                 # 100 m/s apart
    assert np.linalg.norm(tr.v) == pytest.approx(2.0)


def test_bad_samples_change_nothing_and_a_long_gap_restarts():
    tr = PointTrack(1, TrackConfig(noise_std_m=0.001, lost_after_s=0.5))
    assert tr.update(1.0, [[0.0, 0.0, 0.0]])
    assert not tr.update(0.5, [[1.0, 0.0, 0.0]])        # older stamp
    assert not tr.update(1.1, [[np.nan, 0.0, 0.0]])
    assert not tr.update(1.1, [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])   # two points, one expected
    assert tr.samples == 1 and tr.stamp == 1.0
    tr.update(1.1, [[0.01, 0.0, 0.0]])
    assert tr.samples == 2
    tr.update(2.0, [[0.5, 0.0, 0.0]])                   # 0.9 s later: a new track
    assert tr.samples == 1 and np.all(tr.v == 0.0)


def test_a_measured_velocity_is_fused():
    tr = PointTrack(1, TrackConfig(noise_std_m=0.002, velocity_std_mps=0.01))
    tr.update(0.0, [[0.0, 0.0, 0.0]], [[0.3, 0.0, 0.0]])
    assert tr.v[0, 0] == pytest.approx(0.3)
    tr.update(0.1, [[0.03, 0.0, 0.0]], [[0.3, 0.0, 0.0]])
    assert tr.v[0, 0] == pytest.approx(0.3, abs=0.01)


def test_the_raw_view_is_the_newest_sample_as_is():
    st = PersonState({'hand': 1}, TrackConfig(), filtered=False, predict=True)
    assert isinstance(st.tracks['hand'], RawTrack)
    st.update('hand', 0.0, [[0.0, 0.0, 0.0]])
    st.update('hand', 0.1, [[0.1, 0.0, 0.0]])
    p, v = st.at('hand', 0.2)
    assert p[0, 0] == 0.1 and np.all(v == 0.0)          # no velocity of its own
    st.update('hand', 0.2, [[0.1, 0.0, 0.0]], [[1.0, 0.0, 0.0]])
    assert st.at('hand', 0.3)[0][0, 0] == pytest.approx(0.2)   # a measured velocity predicts


def test_without_prediction_parts_stay_at_their_stamp():
    st = PersonState({'hand': 1}, TrackConfig(noise_std_m=0.0), predict=False)
    st.update('hand', 0.0, [[0.0, 0.0, 0.0]])
    st.update('hand', 0.1, [[0.1, 0.0, 0.0]])
    p, v = st.at('hand', 0.3)
    assert p[0, 0] == pytest.approx(0.1) and v[0, 0] > 0.5
    assert st.at('unknown', 0.3) is None and not st.update('unknown', 0.0, [[0, 0, 0]])


def test_the_process_noise_is_filterpys_white_noise_model():
    from filterpy.common import Q_continuous_white_noise
    from assist_estimator.person_state import white_noise_q
    for dt in (0.0, 1 / 60, 0.1, 0.5):
        np.testing.assert_allclose(white_noise_q(dt), Q_continuous_white_noise(dim=2, dt=dt, spectral_density=1.0),
                                   rtol=1e-12, atol=0)


def test_a_speed_prior_shrinks_the_first_velocity_of_a_noisy_pair_towards_rest():
    rng = np.random.default_rng(3)
    sigma, dt = 0.0045, 1.0 / 44.0
    errs = {}
    for v0 in (None, 0.3):
        cfg = TrackConfig(noise_std_m=sigma, accel_psd=0.1, initial_speed_std_mps=v0)
        e = []
        for _ in range(400):                  # a point at rest, two noisy samples
            tr = PointTrack(1, cfg)
            tr.update(0.0, rng.normal(0.0, sigma, (1, 3)))
            tr.update(dt, rng.normal(0.0, sigma, (1, 3)))
            e.append(np.linalg.norm(tr.v))
        errs[v0] = float(np.mean(e))
    assert errs[0.3] < 0.6 * errs[None]         # 2 m/s prior: nearly the raw difference (~0.45 m/s)
    with pytest.raises(ValueError, match='initial_speed_std_mps'):
        TrackConfig(initial_speed_std_mps=0.0)


def test_a_hinged_part_starts_with_a_speed_prior_in_proportion_to_the_distance_from_its_root():
    pts = np.array([[0.6, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.0, 0.0]])     # tip, middle, root
    tr = PointTrack(3, TrackConfig(accel_psd=0.1, initial_speed_std_mps=0.5, root_psd_fraction=0.01), root=2)
    tr.update(0.0, pts)
    assert np.sqrt(tr.P[:, 1, 1]) == pytest.approx([0.5, 0.25, 0.05])


def test_the_velocity_spread_is_the_raw_pairs_at_the_second_sample_and_shrinks_with_more():
    """With the 2 m/s prior the second sample's velocity std is that of the difference of two
    noisy samples, √2 σ / Δt per coordinate; later samples shrink it; the measured spread of
    the estimates agrees with it; the raw view has none."""
    sigma, dt = 0.004, 1.0 / 30.0
    cfg = TrackConfig(noise_std_m=sigma, accel_psd=0.1)
    tr = PointTrack(1, cfg)
    tr.update(0.0, np.zeros((1, 3)))
    tr.update(dt, np.zeros((1, 3)))
    assert tr.velocity_std_mps[0] == pytest.approx(np.sqrt(2.0) * sigma / dt, rel=0.02)
    for k in range(2, 10):
        tr.update(k * dt, np.zeros((1, 3)))
    assert tr.velocity_std_mps[0] < 0.5 * np.sqrt(2.0) * sigma / dt
    rng = np.random.default_rng(5)
    v2 = []
    for _ in range(2000):
        t2 = PointTrack(1, cfg)
        t2.update(0.0, rng.normal(0.0, sigma, (1, 3)))
        t2.update(dt, rng.normal(0.0, sigma, (1, 3)))
        v2.append(t2.v[0])
    assert np.std(v2) == pytest.approx(t2.velocity_std_mps[0], rel=0.1)
    state = PersonState({'hand': 1}, cfg, filtered=False)
    state.update('hand', 0.0, np.zeros(3))
    assert state.velocity_std_mps('hand') == pytest.approx([0.0])


def test_a_still_shoulder_is_estimated_within_half_the_noise():
    """The dressing arm axis hinged at a shoulder that does not move, seen at 30 Hz with 5 mm
    of noise while the forearm swings: over 7 s the shoulder's estimate (predicted 80 ms ahead,
    as the planner uses it) stays within half the noise per coordinate (RMS; 0.6 of it with
    the root at a hundredth of the tip's process noise)."""
    rng = np.random.default_rng(11)
    sigma, dt = 0.005, 1.0 / 30.0
    tr = PointTrack(4, TrackConfig(noise_std_m=sigma, accel_psd=0.1), root=3)
    D = np.array([0.0, 0.2, 1.1])
    errs = []
    for k in range(210):
        t = k * dt
        a = 0.26 * np.sin(1.5 * t)
        tip = D + 0.55 * np.array([np.cos(a), 0.0, -np.sin(a)])
        pts = np.stack([tip, 0.6 * tip + 0.4 * D, 0.3 * tip + 0.7 * D, D])
        assert tr.update(t, pts + sigma * rng.standard_normal(pts.shape))
        if t > 2.0:
            errs.append(tr.at(t + 0.08)[0][3] - D)
    assert np.sqrt(np.mean(np.square(errs))) < sigma / 2.0
