"""The plausibility limits on a measured hand as node parameters, declared the same way by
every node that takes the hand (the hand tracker, the imitation loop): a sample moving faster
than ``hand_max_speed_mps`` [m/s] plus ``hand_jump_tol_m`` [m] of noise since the last one, or
outside the box |x|, |y|, |z| <= ``hand_box_half_m`` [m], is refused."""
from __future__ import annotations

from assist_common.param_ranges import declare


def declare_hand_limits(node) -> tuple[float, float, float]:
    """(max speed [m/s], jump tolerance [m], box half-width [m]) declared on ``node``, each
    refused at start outside its range."""
    return (declare(node, 'hand_max_speed_mps', 2.0, 0.01, 100.0,
                    'plausible hand speed: faster inputs are refused, m/s'),
            declare(node, 'hand_jump_tol_m', 0.1, 0.0, 10.0, 'allowed jump on top of speed * dt (noise), m'),
            declare(node, 'hand_box_half_m', 2.0, 0.1, 1000.0,
                    'plausible hand positions: |x|, |y|, |z| at most this, m'))
