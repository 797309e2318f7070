"""BoxPartner: the scripted partner walks the path whatever the box does; the coupled one
feels the box pull beyond feel_m, stops reaction_s later within its deceleration, and walks
on once the pull is gone."""
import numpy as np
import pytest

from human_sim.box_partner import WINDOW_S, BoxPartner
from human_sim.transport_path import PiecewiseLinearPath

DT = 0.01
PATH = PiecewiseLinearPath(np.zeros(3), np.array([[0.0, 0.0, 0.7], [0.5, 0.0, 0.0]]), 0.1)


def partner(coupled, **kw):
    return BoxPartner(PATH, coupled=coupled, **{**dict(feel_m=0.03, reaction_s=0.25, decel_mps2=0.5), **kw})


def walk(p, t_end, error):
    """Advance to t_end feeding ``error(t, p)`` each step; positions."""
    out = []
    for k in range(1, int(round(t_end / DT)) + 1):
        t = k * DT
        p.advance(t)
        p.feel(t, error(t, p))
        out.append(p.position())
    return np.array(out)


def test_scripted_partner_walks_the_path_whatever_the_box_does():
    p = partner(False)
    xs = walk(p, 9.0, lambda t, p: np.ones(3))    # the box far off all the time
    assert np.allclose(xs[-1], PATH.position(9.0))
    assert p.stops == 0


def test_coupled_partner_stops_within_reaction_and_deceleration_and_walks_on():
    p = partner(True)
    stop_at = 3.0
    box = PATH.position(stop_at)                  # the box stops at 3 s; the partner's hand walks on

    def error(t, q):
        return np.zeros(3) if t < stop_at else box - q.position()
    xs = walk(p, 6.0, error)
    travel = np.linalg.norm(xs[-1] - box)
    v, feel, tr, a = 0.1, 0.03, 0.25, 0.5
    assert travel <= feel + v * (tr + WINDOW_S) + v * v / (2 * a) + v * DT + 1e-9   # the stopping bound
    assert travel >= feel                                                 # it did feel the pull first
    assert np.allclose(xs[-1], xs[-50])                                   # at rest
    assert p.stops == 1
    xs2 = walk(p, 10.0, lambda t, q: np.zeros(3))                                 # the box comes along again
    assert np.linalg.norm(xs2[-1] - xs[-1]) > 0.2                         # it walks on


def test_a_jittering_box_is_not_felt_as_a_pull():
    p = partner(True)
    rng = np.random.default_rng(0)
    xs = walk(p, 5.0, lambda t, q: rng.normal(0.0, 0.015, 3))      # 1.5 cm of white jitter per axis
    assert np.linalg.norm(xs[-1] - PATH.position(5.0)) < 0.01
    assert p.stops == 0


def test_rejects_bad_parameters():
    with pytest.raises(ValueError):
        partner(True, feel_m=0.0)
