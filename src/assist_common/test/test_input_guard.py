"""InputGuard: every refusal kind, the hold after a refusal, required vs optional, stale."""
import math

import numpy as np
import pytest

from assist_common.input_guard import InputGuard, StreamSpec

NOW = 100.0


def _guard(**spec) -> InputGuard:
    return InputGuard({'hand': StreamSpec(timeout_s=0.5, **spec)}, future_tolerance_s=0.05, resume_after=3)


def _feed_good(g: InputGuard, n: int, t0: float = NOW, dt: float = 0.01, value=(0.0, 0.4, 0.2)) -> float:
    t = t0
    for _ in range(n):
        assert g.accept('hand', t, value, t)
        t += dt
    return t


# --- refusal kinds ----------------------------------------------------------------------
@pytest.mark.parametrize('stamp, value, words', [
    (math.nan, [0.0, 0.0, 0.0], 'stamp is not finite'),
    (math.inf, [0.0, 0.0, 0.0], 'stamp is not finite'),
    (NOW, [0.0, math.nan, 0.0], 'value is not finite'),
    (NOW, [0.0, 0.0, -math.inf], 'value is not finite'),
    (NOW + 0.2, [0.0, 0.0, 0.0], 'in the future'),
    (NOW - 0.6, [0.0, 0.0, 0.0], 'old (timeout 0.5 s)'),
])
def test_single_sample_refusals(stamp, value, words):
    g = _guard()
    assert g.accept('hand', stamp, value, NOW) is False
    assert g.rejected == 1
    assert words in g.last_reject and g.last_reject.startswith('hand: ')
    assert g.value('hand') is None and g.stamp('hand') is None   # nothing stored
    assert words in g.hold_reason(NOW)


def test_future_within_tolerance_is_accepted():
    g = _guard()
    assert g.accept('hand', NOW + 0.04, [0.0, 0.0, 0.0], NOW)


def test_numbers_argument_is_checked_instead_of_value():
    g = _guard()
    assert g.accept('hand', NOW, object(), NOW, numbers=[1.0, math.nan]) is False
    assert 'not finite' in g.last_reject


def test_non_numeric_value_is_not_refused_for_its_type():
    g = _guard()
    assert g.accept('hand', NOW, 'a label', NOW)


def test_stamp_going_back_is_refused():
    g = _guard()
    assert g.accept('hand', NOW, [0.0, 0.0, 0.0], NOW)
    assert g.accept('hand', NOW - 0.01, [0.0, 0.0, 0.0], NOW) is False
    assert 'goes back' in g.last_reject
    assert g.stamp('hand') == NOW          # the newest accepted sample stays


def test_same_stamp_again_is_not_backwards():
    g = _guard()
    assert g.accept('hand', NOW, [0.0, 0.0, 0.0], NOW)
    assert g.accept('hand', NOW, [0.0, 0.0, 0.0], NOW)


def test_box():
    g = _guard(box=([-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]))
    assert g.accept('hand', NOW, [0.5, -0.5, 1.0], NOW)
    assert g.accept('hand', NOW + 0.01, [0.5, -0.5, -0.1], NOW + 0.01) is False
    assert 'outside the plausible box' in g.last_reject
    assert g.accept('hand', NOW + 0.02, [1.5, 0.0, 1.0], NOW + 0.02) is False
    np.testing.assert_allclose(g.value('hand'), [0.5, -0.5, 1.0])


def test_box_edges_are_inside():
    g = _guard(box=([-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]))
    assert g.accept('hand', NOW, [1.0, -1.0, 0.0], NOW)


def test_jump_beyond_speed_and_tolerance_is_refused():
    # max_speed 1 m/s, tol 0.01 m: in 0.1 s up to 0.11 m is plausible
    g = _guard(max_speed=1.0, jump_tol=0.01)
    assert g.accept('hand', NOW, [0.0, 0.0, 0.0], NOW)
    assert g.accept('hand', NOW + 0.1, [0.10, 0.0, 0.0], NOW + 0.1)
    assert g.accept('hand', NOW + 0.2, [0.30, 0.0, 0.0], NOW + 0.2) is False
    assert 'jumps by 0.200' in g.last_reject and 'allowed 0.110' in g.last_reject


def test_jump_is_measured_from_the_newest_accepted_value():
    g = _guard(max_speed=1.0, jump_tol=0.0)
    assert g.accept('hand', NOW, [0.0, 0.0, 0.0], NOW)
    assert not g.accept('hand', NOW + 0.1, [5.0, 0.0, 0.0], NOW + 0.1)       # outlier refused
    assert g.accept('hand', NOW + 0.2, [0.15, 0.0, 0.0], NOW + 0.2)          # 0.15 m in 0.2 s from the last good


def test_no_jump_check_without_max_speed():
    g = _guard()
    assert g.accept('hand', NOW, [0.0, 0.0, 0.0], NOW)
    assert g.accept('hand', NOW + 0.01, [50.0, 0.0, 0.0], NOW + 0.01)


def test_reject_counts_a_message_refused_before_the_guard():
    g = _guard()
    _feed_good(g, 3)
    g.reject('hand', "frame 'map' is not 'world'")
    assert g.rejected == 1
    assert "hand: frame 'map' is not 'world'" in g.hold_reason(NOW + 0.03)


# --- the hold policy ---------------------------------------------------------------------
def test_hold_after_refusal_until_resume_after_good_samples():
    g = _guard()
    t = _feed_good(g, 5)
    assert g.hold_reason(t) is None
    assert not g.accept('hand', t, [math.nan, 0.0, 0.0], t)
    assert 'resumes after 3 good samples' in g.hold_reason(t)
    assert not g.fresh('hand', t) and g.fresh_value('hand', t) is None
    for i in range(2):
        t += 0.01
        assert g.accept('hand', t, [0.0, 0.4, 0.2], t)
        assert g.hold_reason(t) is not None, f'released after {i + 1} good samples'
    t += 0.01
    assert g.accept('hand', t, [0.0, 0.4, 0.2], t)
    assert g.hold_reason(t) is None
    np.testing.assert_allclose(g.fresh_value('hand', t), [0.0, 0.4, 0.2])


def test_a_refusal_during_recovery_restarts_the_count():
    g = _guard()
    t = _feed_good(g, 3)
    g.reject('hand', 'bad quaternion')
    t = _feed_good(g, 2, t)
    g.reject('hand', 'bad quaternion')
    t = _feed_good(g, 2, t)
    assert g.hold_reason(t) is not None
    t = _feed_good(g, 1, t)
    assert g.hold_reason(t - 0.01) is None
    assert g.rejected == 2


def test_resume_after_is_at_least_one():
    g = InputGuard({'a': 0.5}, resume_after=0)
    g.reject('a', 'x')
    assert g.hold_reason(NOW) is not None
    assert g.accept('a', NOW, 1.0, NOW)
    assert g.hold_reason(NOW) is None


def test_required_stream_without_samples_holds():
    g = InputGuard({'head': StreamSpec(0.5), 'twist': StreamSpec(0.5, required=False)})
    assert g.hold_reason(NOW) == 'no valid head yet'
    assert g.accept('head', NOW, [0.0, 0.0, 0.0], NOW)
    assert g.hold_reason(NOW) is None            # optional twist never arrived: no hold


def test_optional_stream_going_stale_does_not_hold_but_is_not_fresh():
    g = InputGuard({'head': StreamSpec(0.5), 'twist': StreamSpec(0.5, required=False)})
    g.accept('head', NOW, [0.0, 0.0, 0.0], NOW)
    g.accept('twist', NOW, [0.0, 0.0, 0.0], NOW)
    g.accept('head', NOW + 1.0, [0.0, 0.0, 0.0], NOW + 1.0)
    assert g.hold_reason(NOW + 1.0) is None
    assert g.fresh_value('twist', NOW + 1.0) is None
    assert g.fresh('head', NOW + 1.0)


def test_a_refused_optional_sample_holds_too():
    g = InputGuard({'head': StreamSpec(0.5), 'twist': StreamSpec(0.5, required=False)}, resume_after=2)
    g.accept('head', NOW, [0.0, 0.0, 0.0], NOW)
    assert not g.accept('twist', NOW, [math.nan, 0.0, 0.0], NOW)
    assert g.hold_reason(NOW).startswith('twist: value is not finite')


def test_stale_required_stream_holds_with_its_age():
    g = _guard()
    _feed_good(g, 1)
    assert g.hold_reason(NOW + 0.5) is None
    reason = g.hold_reason(NOW + 0.8)
    assert reason is not None and 'hand is stale' in reason and '0.80 s old' in reason
    assert g.age('hand', NOW + 0.8) == pytest.approx(0.8)
    assert g.fresh_value('hand', NOW + 0.8) is None
    # a new valid sample ends the hold; no refusal was counted for staleness
    assert g.accept('hand', NOW + 0.8, [0.0, 0.4, 0.2], NOW + 0.8)
    assert g.hold_reason(NOW + 0.8) is None and g.rejected == 0


def test_age_without_samples_is_infinite():
    assert _guard().age('hand', NOW) == math.inf


def test_plain_float_spec_is_a_timeout():
    g = InputGuard({'a': 0.2})
    assert g.streams['a'].spec == StreamSpec(0.2)


@pytest.mark.parametrize('bad', [0.0, -1.0, math.nan, math.inf])
def test_spec_needs_a_positive_finite_timeout(bad):
    with pytest.raises(ValueError):
        StreamSpec(bad)


def test_a_value_of_the_wrong_length_is_refused_by_box_and_by_jump_checks():
    from assist_common.input_guard import InputGuard, StreamSpec
    box = InputGuard({'p': StreamSpec(1.0, box=([-1, -1, -1], [1, 1, 1]))})
    assert not box.accept('p', 0.0, [0.1, 0.2], now_s=0.0)
    assert 'expected 3' in box.hold_reason(0.0)
    jump = InputGuard({'p': StreamSpec(1.0, max_speed=1.0)})
    assert jump.accept('p', 0.0, [0.0, 0.0, 0.0], now_s=0.0)
    assert not jump.accept('p', 0.1, [0.0, 0.0], now_s=0.1)
