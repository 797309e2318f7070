"""The arm under a planned tcp trajectory, without ROS: ik_node's loop replayed on a mock
UR that follows every command exactly.

Given the planner's tcp setpoints X_k [m] (orientation R_k, or None), its feed-forward
velocities u_k [m/s] at task times t_k [s] (the planner rate, 100 Hz), and the person's
parts at the same times, each tick k does what ik_node does with what it would receive:

    set_joints(q_k, t_k)          the mock UR: the measured joints are the last command
    set_target(X_k, R_k, t_k)     /assist/ee_target
    set_twist(u_k, 0, t_k)        /assist/ee_twist (the planners publish no angular part)
    set_person(part, value_k, t_k)  (and the pose parts' twists with ``predict_person``)
    q_{k+1} = tick(t_k, t_{k+1} - t_k).q_cmd   (unchanged while waiting or holding)

through :class:`assist_robot.tracking.IKTracker`'s public API only, so its holds, guards,
output limits (and whatever it decides about the person) act in the replay as on the
robot. The person fed is the *true* one, stamped at the tick time (a perfect sensor: the
planner saw the noisy, late samples; the arm's own safety check here sees the truth — an
optimistic bound on ik_node's check, stated where the figures are reported).

Rate: the tracker ticks at the planner rate, with ``period_s`` = the tick period, so
:class:`~assist_robot.joint_motion.CommandLimiter`'s per-tick step v_max·period_s is the
same joint speed bound as at ik_node's 500 Hz. q_0 = the task's start configuration
(:func:`assist_robot.placement.initial_configuration`, as ur_mock starts); three joint
states at q_0 before t_0 seed the tracker, as ur_mock's first messages do.

Result (:class:`ArmReplay`): q_k (n, 6) [rad] — where the arm *is* at t_k (the command of
tick k − 1) — its chain points (n, 9, 3) [m] for the whole-arm clearance
(:mod:`assist_robot.clearance_trace`), the tcp (n, 3) [m], the tick states and the
hold reasons. Cost: one IK step and the tracker's clearance checks per tick
(~0.1 ms), one forward kinematics per tick for the points.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from assist_common.task_status import TaskState

from .diff_ik import IKSettings
from .kinematics import RobotModel
from .placement import initial_configuration
from .task_geometry import PersonPart, person_parts
from .tracking import IKTracker, task_config

#: Tracker ticks per second in the eval: every second 100 Hz setpoint, a 20 ms tick, the
#: longest integration step the tracker takes whole (``TrackerConfig.max_dt_s``).
DEFAULT_RATE_HZ = 50.0
#: ik_node's own defaults of the parameters it declares (ik_node.py).
IK_NODE_DEFAULTS = dict(target_timeout_s=0.5, person_timeout_s=0.4, joint_states_timeout_s=0.2,
                        gain=20.0, max_twist_linear=1.0, max_twist_angular=1.0)


@dataclass
class PersonTrack:
    """The person over the ticks: per part (n, 3) positions ('pose' parts) or (n, k, 3)
    polylines ('path' parts) [m], and optionally (n, 3) velocities of the pose parts [m/s]."""

    values: dict[str, np.ndarray]
    velocities: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class ArmReplay:
    t: np.ndarray            # (n,) s
    q: np.ndarray            # (n, 6) rad, the arm at t_k
    points: np.ndarray       # (n, 9, 3) m, chain points at q_k
    tcp: np.ndarray          # (n, 3) m
    state: np.ndarray        # (n,) the tick's TaskState at t_k: waiting / running / holding
    reasons: Counter         # hold reasons (text up to the first ':' or number) -> ticks
    start_ok: bool           # the start configuration's IK converged

    @property
    def held_ticks(self) -> int:
        return sum(1 for s in self.state if s is TaskState.HOLDING)


def _reason_key(reason: str) -> str:
    head = reason.split(':')[0]
    return ''.join(ch for ch in head if not (ch.isdigit() or ch in '.-')).strip()[:60]


def tracker_for_task(task: str, params, period_s: float, **overrides) -> IKTracker:
    """The IKTracker ik_node builds for ``task`` (its parameter defaults, person monitoring
    required, prediction as the planner's ``predict_obstacles``), ticked every ``period_s``."""
    r = params.robot
    o = {**IK_NODE_DEFAULTS, **overrides}
    robot = RobotModel.for_task(task, params)
    cfg = task_config(params, period_s=period_s, target_timeout_s=o['target_timeout_s'],
                      person_timeout_s=o['person_timeout_s'], joint_states_timeout_s=o['joint_states_timeout_s'],
                      max_twist_linear=o['max_twist_linear'], max_twist_angular=o['max_twist_angular'])
    return IKTracker(robot, IKSettings(gain=o['gain'], position_only=r.ik_mode == 'position'), cfg,
                     person_parts(task, params))


class ArmLoop:
    """ik_node's loop on a mock UR, one setpoint at a time: the stepping form of
    :func:`replay` (which feeds it a whole trajectory), for a loop that needs to know where
    the arm is as it goes (:attr:`tcp`). ``feed(t_k, x_k, R_k, u_k, person_k)`` hands over setpoint k (person_k:
    part -> value at t_k; ``velocities``: the pose parts' twists) and ticks the tracker every
    ``every``-th setpoint over ``period_s`` (its next tick's time); :attr:`tcp` is where the
    arm's tcp is at the next setpoint time (the arm moving linearly between its commands);
    :meth:`result` the :class:`ArmReplay` of every setpoint fed."""

    def __init__(self, tracker: IKTracker, q0, t0: float, period_s: float, every: int = 1,
                 start_ok: bool = True):
        self.tracker, self.every, self.period = tracker, max(1, int(every)), float(period_s)
        self.start_ok = bool(start_ok)
        self.q = np.asarray(q0, float).copy()
        for i in range(tracker.cfg.seed_after, 0, -1):          # ur_mock's first joint states
            stamp = t0 - i * self.period
            tracker.set_joints(self.q, stamp, stamp)
        self._refresh = 0.25 * tracker.cfg.person_timeout_s
        self._twist_parts = set(tracker.twist_parts)
        self._sent: dict[str, tuple[float, np.ndarray]] = {}
        self._zero = np.zeros(3)
        self._k = 0
        self._q_from = self._q_to = self.q
        self._t: list[float] = []
        self._qs: list[np.ndarray] = []
        self._states: list[TaskState] = []
        self.reasons: Counter = Counter()
        self._state = TaskState.WAITING

    @property
    def tcp(self) -> np.ndarray:
        """[m] the arm's tcp at the next setpoint time."""
        return self.tracker.robot.tcp_position(self._next_q())

    def _next_q(self) -> np.ndarray:
        j = self._k % self.every          # 0: a tick's setpoint, the previous command reached
        if j == 0:
            return self._q_to
        return self._q_from + (j / self.every) * (self._q_to - self._q_from)

    def feed(self, now: float, target, rotation, twist, person: Mapping[str, np.ndarray],
             velocities: Mapping[str, np.ndarray] | None = None) -> None:
        """Setpoint k at ``now`` [s] (see the class doc)."""
        tr = self.tracker
        q_now = self._next_q()
        if self._k % self.every == 0:
            tr.set_joints(q_now, now, now)
            tr.set_target(np.asarray(target, float), rotation, now, now)
            tr.set_twist(np.asarray(twist, float), self._zero, now, now)
            for name in tr.parts:
                value = np.asarray(person[name], float)
                last = self._sent.get(name)   # an unchanged part is re-sent only to stay fresh
                if last is None or now - last[0] >= self._refresh or not np.array_equal(last[1], value):
                    tr.set_person(name, value, now, now)
                    self._sent[name] = (now, value)
                if velocities and name in self._twist_parts and name in velocities:
                    tr.set_person_twist(name, velocities[name], now, now)
            res = tr.tick(now, self.period)
            self._q_from = q_now
            self._q_to = q_now if res.q_cmd is None else np.asarray(res.q_cmd, float)
            self._state = res.state
            if res.state is TaskState.HOLDING:
                self.reasons[_reason_key(res.reason)] += self.every
        self._t.append(float(now))
        self._qs.append(q_now)
        self._states.append(self._state)
        self._k += 1

    def result(self) -> ArmReplay:
        t = np.asarray(self._t, float)
        qs = np.asarray(self._qs, float).reshape(-1, 6)
        points = _chain_points(self.tracker.robot, qs, self.every)
        states = np.empty(len(t), dtype=object)
        states[:] = self._states
        return ArmReplay(t, qs, points, points[:, -1, :].copy(), states, self.reasons, self.start_ok)


def replay(tracker: IKTracker, q0, t, target, rotation, twist, person: PersonTrack,
           start_ok: bool = True, every: int = 1) -> ArmReplay:
    """Replay the setpoints ``target`` (n, 3), ``rotation`` (n, 3, 3) or None, ``twist``
    (n, 3) at times ``t`` (n,) through ``tracker`` from joints ``q0``, one tick per
    ``every`` setpoints (the arm moving linearly between its commands in between); see the
    module doc. The same loop as :class:`ArmLoop`, fed the whole trajectory."""
    t = np.asarray(t, float)
    n = len(t)
    every = max(1, int(every))
    x = np.asarray(target, float).reshape(n, 3)
    v = np.asarray(twist, float).reshape(n, 3)
    rot = None if rotation is None else np.asarray(rotation, float).reshape(n, 3, 3)
    period = float(np.median(np.diff(t))) * every if n > 1 else tracker.cfg.period_s
    loop = ArmLoop(tracker, q0, float(t[0]) if n else 0.0, period, every, start_ok)
    for k in range(n):
        loop.feed(t[k], x[k], None if rot is None else rot[k], v[k],
                  {name: vals[k] for name, vals in person.values.items()},
                  {name: vals[k] for name, vals in person.velocities.items()})
    return loop.result()


def _chain_points(robot: RobotModel, qs: np.ndarray, every: int) -> np.ndarray:
    """Chain points at every q: forward kinematics at the ticks' commands, linear in between
    (the joints move by at most v_max · period between ticks; the chord's error is
    ~|Δq|² · reach / 8, below 0.1 mm at 20 ms)."""
    n = len(qs)
    if n == 0:
        return np.zeros((0, 9, 3))
    idx = list(range(0, n, every))
    if idx[-1] != n - 1:
        idx.append(n - 1)
    knots = np.array([robot.capsule_points(qs[i]) for i in idx])
    if every == 1:
        return knots
    out = np.empty((n, *knots.shape[1:]))
    for a, (i0, i1) in enumerate(zip(idx[:-1], idx[1:])):
        w = (np.arange(i0, i1) - i0)[:, None, None] / (i1 - i0)
        out[i0:i1] = knots[a] + w * (knots[a + 1] - knots[a])
    out[-1] = knots[-1]
    return out


def replay_task(task: str, params, t, target, rotation, twist, person: PersonTrack,
                rate_hz: float = DEFAULT_RATE_HZ, **overrides) -> ArmReplay:
    """:func:`replay` with the task's tracker (:func:`tracker_for_task`) ticked at about
    ``rate_hz`` (a whole number of setpoint periods, at least one) from the task's start
    configuration."""
    t = np.asarray(t, float)
    step = float(np.median(np.diff(t))) if len(t) > 1 else float(params.dt)
    every = max(1, int(round(1.0 / (rate_hz * step))))
    tracker = tracker_for_task(task, params, step * every, **overrides)
    q0, ok = initial_configuration(task, params, tracker.robot)
    return replay(tracker, q0, t, target, rotation, twist, person, ok, every)
