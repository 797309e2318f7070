"""Metric functions on hand-made arrays (the form `assist run` will pass)."""
import numpy as np
import pytest

from assist_common.params.registry import load_scenario
from assist_planner import dressing_metrics, feeding_metrics
from assist_planner.smoothness import path_length, peak_speed, rms_jerk

FP = load_scenario('feeding', 'no_obstacles').params
DP = load_scenario('dressing', 'static_0').params


def test_smoothness_figures():
    t = np.linspace(0, 1, 101)
    line = np.stack([t, 0 * t, 0 * t], axis=1)
    assert path_length(line) == pytest.approx(1.0)
    assert rms_jerk(t, line) == pytest.approx(0.0, abs=1e-9)
    assert peak_speed(t, line) == pytest.approx(1.0)
    cubic = np.stack([t ** 3, 0 * t, 0 * t], axis=1)
    assert rms_jerk(t, cubic) == pytest.approx(6.0, rel=0.1)


def test_feeding_straight_line_to_goal():
    a, b = np.array(FP.path.start), np.array(FP.path.goal)
    t = np.linspace(0, 10, 201)
    ee = a + (b - a) * (t / 10)[:, None]
    m = feeding_metrics.compute(t, ee, [0.35, 0, 0.2], [-0.35, 0, 0.2], FP)
    assert m['success'] and m['completion_time_s'] == pytest.approx(t[np.argmax(np.linalg.norm(ee - b, axis=1) <= 0.004)])
    assert m['path_length_m'] == pytest.approx(np.linalg.norm(b - a), abs=0.005)
    assert m['min_clearance_head_m'] == pytest.approx(0.08, abs=0.004)
    assert not m['collision']


def test_feeding_collision_with_hand_and_no_completion():
    t = np.linspace(0, 1, 11)
    ee = np.tile([0.0, 0.5, 0.4], (11, 1))
    m = feeding_metrics.compute(t, ee, [0.0, 0.5, 0.45], [-0.35, 0, 0.2], FP)
    assert m['collision'] and not m['success'] and m['completion_time_s'] is None
    assert m['min_clearance_hand_m'] == pytest.approx(0.05 - 0.075)


def test_dressing_metrics_on_axis_path():
    t = np.linspace(0, 6, 61)
    x = np.stack([t * 0.1, 0 * t + 0.01, 0 * t], axis=1)
    pts = np.array([[0, 0, 0], [0.3, 0, 0], [0.3, 0, 0], [0.6, 0, 0]], float)
    m = dressing_metrics.compute(t, x, pts, DP)
    assert m['success'] and m['completion_time_s'] == pytest.approx(6.0)
    assert m['max_axis_distance_m'] == pytest.approx(0.01)
    x[30, 1] = 0.031
    m = dressing_metrics.compute(t, x, np.broadcast_to(pts, (61, 4, 3)), DP)
    assert m['collision'] and not m['success']
