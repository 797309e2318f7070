"""Ring orientation (eqs. 1.35–1.37 via scipy Rotation): orthonormal, x axis = tangent."""
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st
from scipy.spatial.transform import Rotation

from assist_planner.ring_orientation import ring_quaternions, ring_rotation


@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
def test_x_axis_is_tangent_and_matrix_orthonormal(a, b, c):
    v = np.array([a, b, c])
    if np.linalg.norm(v) < 1e-3:
        return
    R = ring_rotation(tuple(v)).as_matrix()
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-9) and np.linalg.det(R) == pytest.approx(1.0)
    assert np.allclose(R[:, 0], v / np.linalg.norm(v), atol=1e-9)


def test_parallel_and_antiparallel():
    assert np.allclose(ring_rotation((1.0, 0, 0)).as_matrix(), np.eye(3))
    R = ring_rotation((-1.0, 0, 0)).as_matrix()
    assert np.allclose(R[:, 0], [-1, 0, 0]) and np.allclose(R @ R.T, np.eye(3))
    prev = Rotation.from_euler('x', 30, degrees=True)
    R = ring_rotation((-1.0, 0, 0), previous=prev).as_matrix()
    assert np.allclose(R[:, 0], [-1, 0, 0]) and np.linalg.det(R) == pytest.approx(1.0)
    near = ring_rotation((-1.0, 1e-12, 0)).as_matrix()
    assert np.allclose(near[:, 0], [-1, 0, 0], atol=1e-9)


def test_thesis_axis_sign_would_rotate_the_wrong_way():
    v = np.array([0.0, 0.0, 1.0])
    r_thesis = np.cross(v, [1, 0, 0])
    wrong = Rotation.from_rotvec(r_thesis * math.acos(v[0])).apply([1, 0, 0])
    assert not np.allclose(wrong, v)
    assert np.allclose(ring_rotation(tuple(v)).apply([1, 0, 0]), v)


def test_vectorised_matches_scalar():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(50, 3))
    v[0] = [-2, 0, 0]
    v[1] = [3, 0, 0]
    q = ring_quaternions(v)
    for vi, qi in zip(v, q):
        assert np.allclose(Rotation.from_quat(qi).apply([1, 0, 0]), vi / np.linalg.norm(vi), atol=1e-9)
