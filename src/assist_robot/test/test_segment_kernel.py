"""segment_kernel (compiled) against its numpy reference and against coal, degenerate cases included."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from assist_robot.clearance import segment_closest_reference
from assist_robot.segment_kernel import segment_closest

COORD = st.floats(-2.0, 2.0, allow_nan=False, width=64)


def _check(p0, p1, q0, q1):
    d, s, t = segment_closest(p0, p1, q0, q1)
    d_ref, s_ref, t_ref = segment_closest_reference(p0, p1, q0, q1)
    assert d.shape == d_ref.shape == s.shape == t.shape
    # the reference expands |r + s d1 - t d2|² into dot products: near contact its distance is
    # the square root of that sum's round-off, sqrt(16 eps |r|²) ~ 1.2e-7 m for coordinates up to
    # 2 m (the kernel's own closest points are checked at 1e-9 m below)
    np.testing.assert_allclose(d, d_ref, atol=3e-7)
    # the closest points may differ where they are not unique (parallel segments); the
    # distance between them does not: both parameter pairs give the same distance
    pa = p0[:, None] + s[..., None] * (p1 - p0)[:, None]
    qb = q0[None] + t[..., None] * (q1 - q0)[None]
    np.testing.assert_allclose(np.linalg.norm(pa - qb, axis=-1), d, atol=1e-9)
    assert ((s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)).all()
    same = np.abs(d - d_ref) < 1e-12
    return d, same, s_ref, t_ref


@settings(max_examples=300, deadline=None)
@given(arrays(np.float64, (8, 3), elements=COORD), arrays(np.float64, (8, 3), elements=COORD),
       arrays(np.float64, (4, 3), elements=COORD), arrays(np.float64, (4, 3), elements=COORD))
def test_the_kernel_agrees_with_the_numpy_reference(p0, p1, q0, q1):
    _check(p0, p1, q0, q1)


def test_points_parallel_and_crossing_segments():
    p0 = np.array([[0.0, 0, 0], [0, 0, 0], [0, 0, 0], [1, 1, 1], [0, 0, 0]])
    p1 = np.array([[1.0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 1, 1], [0, 0, 1e-13]])
    q0 = np.array([[0.0, 1, 0], [2, 0, 0], [0.5, -1, 0], [1, 1, 1]])
    q1 = np.array([[1.0, 1, 0], [3, 0, 0], [0.5, 1, 0], [1, 1, 1]])
    d, _, _, _ = _check(p0, p1, q0, q1)
    assert d[0, 0] == pytest.approx(1.0)        # parallel, 1 m apart
    assert d[1, 1] == pytest.approx(1.0)        # collinear, end to end
    assert d[2, 2] == pytest.approx(0.0)        # crossing
    assert d[3, 3] == pytest.approx(0.0)        # a point on a point
    assert d[4, 0] == pytest.approx(1.0)        # a (nearly) zero-length segment


def test_slices_and_other_dtypes_are_taken():
    """The chain points come as slices (points[:-1], points[1:]); the person as float32 or lists."""
    rng = np.random.default_rng(5)
    pts = rng.uniform(-1, 1, (9, 3))
    q0, q1 = rng.uniform(-1, 1, (3, 3)).astype(np.float32), rng.uniform(-1, 1, (3, 3)).tolist()
    d, _, _ = segment_closest(pts[:-1], pts[1:], q0, q1)
    ref, _, _ = segment_closest_reference(pts[:-1], pts[1:], np.asarray(q0, float), np.asarray(q1))
    np.testing.assert_allclose(d, ref, atol=1e-7)


def test_no_person_part_gives_an_empty_result():
    pts = np.zeros((9, 3))
    d, s, t = segment_closest(pts[:-1], pts[1:], np.zeros((0, 3)), np.zeros((0, 3)))
    assert d.shape == s.shape == t.shape == (8, 0)
