import numpy as np

from assist_estimator.sample_pairing import SamplePairer


def test_pose_and_twist_of_one_stamp_pair_either_order():
    s = SamplePairer()
    assert s.add_pose(1.0, [1, 2, 3]) == []
    (t, p, v), = s.add_twist(1.0, [0.1, 0, 0])
    assert t == 1.0 and np.allclose(p, [1, 2, 3]) and np.allclose(v, [0.1, 0, 0])
    assert s.add_twist(1.1, [0.2, 0, 0]) == []
    (t, p, v), = s.add_pose(1.1, [4, 5, 6])
    assert t == 1.1 and np.allclose(v, [0.2, 0, 0])


def test_a_pose_without_twist_is_released_position_only_and_position_only_mode():
    s = SamplePairer()
    s.add_pose(1.0, [1, 2, 3])
    out = s.add_pose(1.1, [4, 5, 6])
    assert len(out) == 1 and out[0][0] == 1.0 and out[0][2] is None
    s2 = SamplePairer(need_twist=False)
    assert s2.add_pose(1.0, [0, 0, 0])[0][2] is None and s2.add_twist(1.0, [1, 0, 0]) == []
