"""HandTracker: plausibility bounds before the filter, what is published and when."""
import numpy as np
import pytest

from assist_common.input_guard import InputGuard, StreamSpec
from assist_common.task_status import TaskState
from assist_estimator.hand_kalman import HandKalman
from assist_estimator.hand_tracking import POSE, HandTracker, HandTrackerConfig, reason_code

RATE = 10.0          # measurement rate of the transport scenarios, Hz
V = np.array([0.1, 0.0, 0.0])


def truth(t):
    return np.array([0.0, 0.0, 0.3]) + V * t


def tracker(r=10.0, q=0.1, measure='position_velocity'):
    return HandTracker(HandKalman(q=q, r=r, measure=measure), HandTrackerConfig())


def feed(tr, k, p=None, v=None):
    t = k / RATE
    p = truth(t) if p is None else p
    tr.add_pose(t, p, now=t)
    tr.add_twist(t, V if v is None else v, now=t)
    return t


def test_sustained_10_m_jump_never_reaches_the_estimate():
    """With r = 10 a 10 m jump is ~3 sigma: it passes the 5-sigma gate of the bare filter and
    drags its estimate metres off. The tracker's box refuses it, for as long as it lasts."""
    bare = HandKalman(q=0.1, r=10.0)
    tr = tracker()
    jump = np.array([0.0, 0.0, 10.0])
    published = []
    for k in range(60):                                        # 6 s; the jump from 2 s to 4 s
        t = k / RATE
        z = truth(t) + (jump if 2.0 <= t < 4.0 else 0.0)
        bare.update(t, z, V, now=t)
        feed(tr, k, p=z)
        out = tr.output(t + 0.05)
        if 2.0 <= t < 4.0:
            assert out.state == TaskState.HOLDING and out.estimate is None
            assert 'estimate withheld' in out.reason or 'lost' in out.reason
        if out.estimate is not None:
            published.append(np.linalg.norm(out.estimate.position - truth(t + 0.05)))
        if t == pytest.approx(3.9):
            bare_err = np.linalg.norm(bare.predict_to(t).position - truth(t))
    assert bare_err > 1.0                                      # the bug the bound fixes
    assert max(published) < 0.1                                # nothing implausible was published
    assert tr.rejected['implausible'] == 20
    assert out.state == TaskState.RUNNING and out.estimate is not None   # back after the jump


def test_a_refused_sample_withholds_the_estimate_until_three_good_ones():
    tr = tracker()
    for k in range(10):
        feed(tr, k)
    assert tr.output(0.95).estimate is not None
    tr.refuse(POSE, 'frame', "frame_id is 'map', expected 'world'")
    assert tr.output(0.96).estimate is None and tr.output(0.96).state == TaskState.HOLDING
    for k in range(10, 12):
        t = feed(tr, k)
        assert tr.output(t).estimate is None
    t = feed(tr, 12)
    out = tr.output(t)
    assert out.estimate is not None and out.state == TaskState.RUNNING
    st = tr.task_status(out)
    assert st.values['rejected_frame'] == 1 and st.rejected_inputs == 1


def test_a_dropout_is_predicted_through_not_withheld_and_a_long_one_loses_the_track():
    """The estimate keeps coming through a dropout (predicted); once the input is older
    than stale_after_s the status says so (holding, the reason), as the policy asks."""
    tr = tracker(r=1e-4, q=1e-6)
    for k in range(20):
        feed(tr, k)
    out = tr.output(2.3)                                        # 0.4 s without samples
    assert out.state == TaskState.RUNNING and out.filter_status == 'predicting'
    out = tr.output(2.5)                                        # 0.6 s > stale_after_s (0.5 s)
    assert out.state == TaskState.HOLDING and 'input stale' in out.reason
    assert out.filter_status == 'predicting' and out.estimate is not None
    assert np.linalg.norm(out.estimate.position - truth(2.5)) < 0.01
    out = tr.output(1.9 + 2.1)                                  # > lost_after_s (2 s)
    assert out.state == TaskState.HOLDING and out.estimate is None and out.filter_status == 'lost'
    assert sum(tr.rejected.values()) == 0


def test_waiting_before_the_first_sample_and_position_only():
    tr = tracker(measure='position')
    out = tr.output(0.0)
    assert out.state == TaskState.WAITING and out.estimate is None and out.filter_status == 'init'
    assert tr.add_twist(0.0, [0, 0, 0], now=0.0) == []                  # ignored: H = [I 0]
    assert [o.accepted for o in tr.add_pose(0.0, truth(0.0), now=0.0)] == [True]


def test_implausible_twist_and_a_jump_inside_the_box_are_refused():
    tr = tracker()
    for k in range(5):
        feed(tr, k)
    feed(tr, 5, v=np.array([0.0, 5.0, 0.0]))                   # 5 m/s: implausible
    assert tr.rejected['implausible'] == 1
    tr2 = tracker()
    for k in range(5):
        feed(tr2, k)
    feed(tr2, 5, p=truth(0.5) + [0.0, 1.0, 0.0])                # 1 m in 0.1 s: > 2 m/s
    assert tr2.rejected['implausible'] == 1


def test_reason_codes_follow_the_guard_texts():
    g = InputGuard({'s': StreamSpec(0.5, max_speed=1.0, box=([-1] * 3, [1] * 3))})
    g.accept('s', 1.0, [0, 0, 0], now_s=1.0)
    cases = {'nonfinite': (1.1, [np.nan, 0, 0], 1.1), 'future': (2.0, [0, 0, 0], 1.1),
             'stale': (0.2, [0, 0, 0], 1.1), 'out_of_order': (0.9, [0, 0, 0], 1.0),
             'implausible': (1.1, [0, 0, 5], 1.1)}
    for code, (stamp, value, now) in cases.items():
        assert not g.accept('s', stamp, value, now)
        assert reason_code(g.last_reject) == code, (code, g.last_reject)
    assert not g.accept('s', 1.2, [0.9, 0, 0], 1.2)            # 0.9 m in 0.2 s at 1 m/s
    assert reason_code(g.last_reject) == 'implausible'
    assert reason_code("frame_id is 'map'") == 'frame'


def test_late_or_early_samples_are_dropped_without_withholding_the_estimate():
    """A sample delivered late (refused as stale) just before a dropout: the estimate keeps
    coming through the dropout, predicted; only its content could have withheld it."""
    tr = tracker()
    for k in range(20):
        feed(tr, k)
    assert not tr.add_pose(1.95, truth(1.95), now=1.95 + 0.6)          # 0.6 s late: stale
    assert tr.add_pose(5.0, truth(5.0), now=2.0) == []                  # 3 s in the future
    tr.add_pose(1.85, truth(1.85), now=1.9)                             # before the last accepted
    assert tr.rejected['stale'] == 1 and tr.rejected['future'] == 1 and tr.rejected['out_of_order'] == 1
    for t in (2.0, 2.5, 2.9):                                           # the dropout: no samples
        out = tr.output(t)
        assert out.estimate is not None, out.reason                     # never withheld for timing
        if t - 1.9 <= 0.5:
            assert out.state == TaskState.RUNNING, out.reason
        else:                                                           # the input is stale: said so
            assert out.state == TaskState.HOLDING and 'input stale' in out.reason
        assert np.linalg.norm(out.estimate.position - truth(t)) < 0.05


def test_a_stale_input_is_reported_and_clears_with_the_next_sample():
    tr = tracker()
    for k in range(10):
        feed(tr, k)
    out = tr.output(0.9 + 0.51)
    assert out.state == TaskState.HOLDING and out.estimate is not None
    st = tr.task_status(out)
    assert st.state == TaskState.HOLDING and 'input stale' in st.reason and st.rejected_inputs == 0
    t = feed(tr, 15)                                                    # the stream is back at 1.5 s
    out = tr.output(t)
    assert out.state == TaskState.RUNNING and out.estimate is not None


def test_a_pose_with_a_bad_quaternion_withholds_the_estimate():
    tr = tracker()
    for k in range(10):
        feed(tr, k)
    tr.refuse(POSE, 'orientation', 'orientation quaternion has norm 0.5000, expected 1')
    out = tr.output(0.95)
    assert out.estimate is None and out.state == TaskState.HOLDING and 'quaternion' in out.reason
    assert tr.task_status(out).values['rejected_orientation'] == 1
