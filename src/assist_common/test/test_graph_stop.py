"""StopLatch and ReplanFrom: the graph stop and the re-plan request, without ROS."""
import math

import numpy as np

from assist_common.graph_stop import StopLatch
from assist_common.replan_from import ReplanFrom
from assist_common.task_status import WARN, TaskState


def test_a_stop_holds_until_resumed():
    s = StopLatch(started_s=100.0)
    assert not s.stopped and s.reason is None
    assert s.on_stop(100.5)
    assert s.stopped and 'resume' in s.reason
    assert s.on_stop(101.0) and s.stopped_at == 100.5        # a second stop changes nothing
    assert s.resume(102.0) and not s.stopped
    assert not s.resume(102.5)                              # nothing to resume


def test_a_latched_stop_of_an_earlier_run_is_ignored():
    s = StopLatch(started_s=100.0)
    assert not s.on_stop(99.9) and not s.stopped and s.ignored == 1


def test_a_stop_older_than_the_last_resume_is_ignored():
    s = StopLatch(started_s=100.0)
    s.on_stop(101.0)
    s.resume(105.0)
    assert not s.on_stop(104.0) and not s.stopped              # delivered late, before the resume
    assert s.on_stop(105.5) and s.stopped


def test_a_stop_with_a_stamp_that_is_not_finite_is_obeyed():
    s = StopLatch(started_s=100.0)
    assert s.on_stop(math.nan) and s.stopped


def test_stopped_is_a_warning_state_that_is_not_terminal():
    assert TaskState('stopped') is TaskState.STOPPED
    assert not TaskState.STOPPED.terminal and TaskState.STOPPED.level == WARN


def test_replan_request_taken_once_and_old_ones_refused():
    r = ReplanFrom(started_s=10.0)
    assert r.take() is None
    assert r.offer(9.0, [0, 0, 0]) is not None                 # an earlier run's, latched
    assert r.offer(11.0, [0.1, math.inf, 0]) is not None       # not finite
    assert r.offer(11.0, [0.1, 0.2, 0.3]) is None
    np.testing.assert_allclose(r.take(), [0.1, 0.2, 0.3])
    assert r.take() is None
    assert r.offer(11.0, [0.1, 0.2, 0.3]) is not None          # the same one again (latched)
    assert r.offer(12.0, [0.2, 0.2, 0.3]) is None and r.take() is not None and r.taken == 2
