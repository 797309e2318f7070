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
    state: np.ndarray        # (n,) the tick's state at t_k: waiting / running / holding
    reasons: Counter         # hold reasons (text up to the first ':' or number) -> ticks
    start_ok: bool           # the start configuration's IK converged

    @property
    def held_ticks(self) -> int:
        return int(np.sum(self.state == 'holding'))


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


def replay(tracker: IKTracker, q0, t, target, rotation, twist, person: PersonTrack,
           start_ok: bool = True, every: int = 1) -> ArmReplay:
    """Replay the setpoints ``target`` (n, 3), ``rotation`` (n, 3, 3) or None, ``twist``
    (n, 3) at times ``t`` (n,) through ``tracker`` from joints ``q0``, one tick per
    ``every`` setpoints (the arm moving linearly between its commands in between); see the
    module doc."""
    t = np.asarray(t, float)
    n = len(t)
    every = max(1, int(every))
    x = np.asarray(target, float).reshape(n, 3)
    v = np.asarray(twist, float).reshape(n, 3)
    rot = None if rotation is None else np.asarray(rotation, float).reshape(n, 3, 3)
    parts: Mapping[str, PersonPart] = tracker.parts
    period = float(np.median(np.diff(t))) * every if n > 1 else tracker.cfg.period_s
    refresh = 0.25 * tracker.cfg.person_timeout_s
    q = np.asarray(q0, float).copy()
    for i in range(tracker.cfg.seed_after, 0, -1):           # ur_mock's first joint states
        stamp = t[0] - i * period
        tracker.set_joints(q, stamp, stamp)
    qs = np.empty((n, 6))
    states = np.empty(n, dtype=object)
    reasons: Counter = Counter()
    zero = np.zeros(3)
    twist_parts = set(tracker.twist_parts)
    sent: dict[str, tuple[float, np.ndarray]] = {}
    for k in range(0, n, every):
        now = t[k]
        tracker.set_joints(q, now, now)
        tracker.set_target(x[k], None if rot is None else rot[k], now, now)
        tracker.set_twist(v[k], zero, now, now)
        for name in parts:
            value = person.values[name][k]
            last = sent.get(name)         # an unchanged part is re-sent only to stay fresh
            if last is None or now - last[0] >= refresh or not np.array_equal(last[1], value):
                tracker.set_person(name, value, now, now)
                sent[name] = (now, value)
            if name in twist_parts and name in person.velocities:
                tracker.set_person_twist(name, person.velocities[name][k], now, now)
        k_next = min(k + every, n)
        dt = (t[k_next] - now) if k_next < n else period
        res = tracker.tick(now, dt)
        q_next = q if res.q_cmd is None else np.asarray(res.q_cmd, float)
        span = k_next - k
        w = np.arange(span)[:, None] / span
        qs[k:k_next] = q + w * (q_next - q)              # at t_k: the previous command
        states[k:k_next] = res.state
        if res.state == 'holding':
            reasons[_reason_key(res.reason)] += span
        q = q_next
    points = _chain_points(tracker.robot, qs, every)
    return ArmReplay(t, qs, points, points[:, -1, :].copy(), states, reasons, bool(start_ok))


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
