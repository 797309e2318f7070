"""Escape loop (eqs. 1.9–1.10): timing is the same at every Δt; direction rules."""

import pytest

from assist_planner import vec3
from assist_planner.escape_loop import EscapeLoop, escape_direction


@pytest.mark.parametrize('dt', [0.1, 0.01, 0.002])
def test_fires_after_the_same_time_at_any_dt(dt):
    loop = EscapeLoop(stall_speed=0.006, wait_s=1.0, release_speed=0.02, speed=0.05, max_s=2.0)
    t, fired_at = 0.0, None
    for _ in range(int(round(3.0 / dt))):
        esc = loop.update(0.001, 0.0, dt, lambda: (1.0, 0.0, 0.0))
        t += dt
        if esc != vec3.ZERO and fired_at is None:
            fired_at = t
    assert fired_at == pytest.approx(1.0, abs=dt + 1e-9)
    assert loop.activations >= 1


def test_thesis_rule_at_0_1_s_is_k_iterations():
    loop = EscapeLoop(0.006, 10 * 0.1, 0.02, 0.05, 2.0)
    outs = [loop.update(0.001, 0.0, 0.1, lambda: (0.0, 1.0, 0.0)) for _ in range(10)]
    assert all(o == vec3.ZERO for o in outs[:9]) and outs[9] == (0.0, 0.05, 0.0)


def test_moving_resets_the_stall_timer_and_release_stops_escape():
    loop = EscapeLoop(0.006, 1.0, 0.02, 0.05, 2.0)
    for i in range(30):
        assert loop.update(0.001 if i % 5 else 0.05, 0.0, 0.1, lambda: (1.0, 0, 0)) == vec3.ZERO
    for _ in range(10):
        loop.update(0.001, 0.0, 0.1, lambda: (1.0, 0, 0))
    assert loop.active
    assert loop.update(0.05, 0.03, 0.1, lambda: (1.0, 0, 0)) == vec3.ZERO   # fields move X again
    assert not loop.active and loop.activations == 1


def test_direction_perpendicular_to_plane_and_to_v():
    x, c, b = (0.0, 0.7, 0.3), (0.01, 0.44, 0.45), (0.0, 0.18, 0.6)
    p = escape_direction(x, c, b)
    assert vec3.norm(p) == pytest.approx(1.0)
    assert abs(vec3.dot(p, vec3.sub(c, x))) < 1e-12 and abs(vec3.dot(p, vec3.sub(b, x))) < 1e-12


def test_direction_aligned_case_is_defined_and_avoids_obstacle_motion():
    x, c, b = (0.0, 0.7, 0.3), (0.0, 0.44, 0.45), (0.0, 0.18, 0.6)
    p = escape_direction(x, c, b)
    assert vec3.norm(p) == pytest.approx(1.0)
    assert abs(vec3.dot(p, vec3.unit(vec3.sub(b, x)))) < 1e-9
    q = escape_direction(x, c, b, c_vel=p)
    assert vec3.dot(q, p) == pytest.approx(-1.0)
