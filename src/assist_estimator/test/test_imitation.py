"""Direct imitation (eqs. 2.1-2.4). Holding and the end of the task: test_imitation_loop.py,
test_placement.py."""
import numpy as np

from assist_estimator.imitation import DirectImitation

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
