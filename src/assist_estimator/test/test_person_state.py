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


def _bent_arm(omega_vec, D=np.array([0.0, 0.2, 1.1])):
    """A, B, C, D of an arm bent 45° at the elbow, turning rigidly about the shoulder D with
    the angular velocity ``omega_vec`` [rad/s]: (positions (4, 3), velocities (4, 3)) at t."""
    C0 = D + np.array([0.30, 0.0, 0.0])
    A0 = C0 + 0.28 * np.array([np.cos(np.pi / 4), 0.0, -np.sin(np.pi / 4)])
    B0 = C0 + 0.4 * (A0 - C0)
    r0 = np.stack([A0, B0, C0, D]) - D
    w = np.asarray(omega_vec, float)

    def at(t):
        from scipy.spatial.transform import Rotation
        R = Rotation.from_rotvec(w * t).as_matrix()
        r = r0 @ R.T
        return D + r, np.cross(w, r)
    return at


def _young_tip_velocities(rigid, seeds=1500, sigma=0.004, rate=20.0, samples=3):
    arm = _bent_arm([0.0, 0.4, 0.5])
    cfg = TrackConfig(noise_std_m=sigma, accel_psd=0.1, rigid_limb=rigid)
    rng = np.random.default_rng(2)
    errs, stds = [], []
    for _ in range(seeds):
        tr = PointTrack(4, cfg, root=3)
        for k in range(samples):
            p, v = arm(k / rate)
            tr.update(k / rate, p + sigma * rng.standard_normal(p.shape))
        errs.append(tr.at(tr.stamp)[1][0] - v[0])
        stds.append(tr.velocity_std_mps[0])
    return np.array(errs), float(np.mean(stds))


def test_a_rigid_limb_sees_the_velocity_of_a_young_track_with_less_noise_and_says_so():
    """An arm turning about the shoulder, three noisy samples at 20 Hz: the tip's velocity as
    the rotation that fits all points scatters by less than the tip's own estimate (measured:
    0.75 of it; most along the arm's plane, least across it, where every point's motion says
    the same), the std the track reports for it shrinks too and stays above the measured
    scatter (conservative, as the filter's own is), and the fit adds no bias."""
    own, own_std = _young_tip_velocities(False)
    fit, fit_std = _young_tip_velocities(True)
    assert fit.std(axis=0).mean() < 0.8 * own.std(axis=0).mean()
    assert fit_std < 0.9 * own_std
    assert fit.std(axis=0).max() < fit_std
    assert np.abs(fit.mean(axis=0)).max() < 0.2 * fit_std


def test_a_bending_elbow_is_not_taken_for_a_rigid_limb():
    """The upper arm still and the forearm turning about the elbow at 1.5 rad/s: no rotation
    about the shoulder explains that, the fit fails its χ² test and every point keeps its own
    velocity; the same arm turning as one is fitted."""
    sigma, rate = 0.002, 30.0
    D, C = np.array([0.0, 0.2, 1.1]), np.array([0.3, 0.2, 1.1])
    rng = np.random.default_rng(4)
    tr = PointTrack(4, TrackConfig(noise_std_m=sigma, accel_psd=0.1), root=3)
    for k in range(60):
        t = k / rate
        a = 1.5 * t
        A = C + 0.28 * np.array([np.cos(a), 0.0, -np.sin(a)])
        pts = np.stack([A, C + 0.4 * (A - C), C, D])
        tr.update(t, pts + sigma * rng.standard_normal(pts.shape))
    assert not tr.rigid
    np.testing.assert_array_equal(tr.at(tr.stamp)[1], tr.v)
    arm = _bent_arm([0.0, 1.0, 0.5])
    tr = PointTrack(4, TrackConfig(noise_std_m=sigma, accel_psd=0.1), root=3)
    for k in range(60):
        p, v = arm(k / rate)
        tr.update(k / rate, p + sigma * rng.standard_normal(p.shape))
    assert tr.rigid
    assert np.abs(tr.at(tr.stamp)[1] - v).max() < 0.05


def test_a_straight_limb_is_fitted_without_its_own_axis():
    """A straight arm (the points on one line) leaves the spin about its own axis unknown; the
    fit still gives every point the velocity of the swing, finite and near the truth."""
    D = np.array([0.0, 0.2, 1.1])
    r = np.outer([0.6, 0.35, 0.3, 0.0], [1.0, 0.0, 0.0])
    w = np.array([0.0, 0.8, 0.0])
    tr = PointTrack(4, TrackConfig(noise_std_m=0.0005, accel_psd=0.1), root=3)
    for k in range(40):
        t = k / 30.0
        from scipy.spatial.transform import Rotation
        rk = r @ Rotation.from_rotvec(w * t).as_matrix().T
        tr.update(t, D + rk)
    v = np.cross(w, rk)
    got = tr.at(tr.stamp)[1]
    assert tr.rigid and np.all(np.isfinite(got)) and np.all(np.isfinite(tr.velocity_std_mps))
    assert np.abs(got - v).max() < 0.02
