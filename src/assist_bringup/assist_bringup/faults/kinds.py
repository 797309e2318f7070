"""The fault kinds of the fault-injection suite, and how each one corrupts a sample (no ROS).

A :class:`Sample` is one input message as plain data: its header stamp [s, the system
clock every node uses as ROS time], its frame and its fields. The *shape* of a stream
says which fields it has:

=============  ======================================================================
shape          fields (message)
=============  ======================================================================
pose           position (3,), orientation (x, y, z, w) — geometry_msgs/PoseStamped
twist          linear (3,), angular (3,) — geometry_msgs/TwistStamped
path           points (n, 3) — nav_msgs/Path (the arm axis A, B, C, D)
odom           position, orientation, linear — nav_msgs/Odometry (the hand estimate)
ur_joints      names, position, velocity — sensor_msgs/JointState of the arm
glass_joints   names, position, velocity — sensor_msgs/JointState glass_x, slosh_theta
wrench         force (3,) — geometry_msgs/WrenchStamped (the glass force)
ur_command     data (6,) — std_msgs/Float64MultiArray, no header
scaling        data — std_msgs/Float64, no header: the UR driver's speed scaling (0-1)
program        data — std_msgs/Bool, no header, latched: the UR driver's program running
start          (stamp only) — std_msgs/Header on /assist/start
=============  ======================================================================

Every fault is **sustained**: each sample published during the fault window is faulty
(a single bad sample among good ones is the easy case; a run of them shows whether the
node holds for as long as its input is bad). :func:`corrupt` turns the good sample due
at a time into the one published, or into nothing (``stale``).

Invalid values (class ``invalid``):

- ``nan`` / ``inf``: one number of the sample is NaN / +inf;
- ``frame``: frame_id ``base_link`` instead of ``world``;
- ``quaternion``: orientation (0, 0, 0, 0.5), norm 0.5;
- ``names``: joint names another driver might use (``joint_1`` ...);
- ``length``: one value (or one path point) missing;
- ``bounds``: a value no person, arm or glass can have: a position 5 m below the seat,
  a speed of 10 m/s, an elbow 0.3 rad beyond its limit, a slosh angle of 2 rad, 10 kN,
  a speed scaling of 1.5;
- ``jump``: the value moved 10 m (positions) or 1 rad (joints) since the last sample;
- ``future``: stamped 10 s ahead; ``clock_jump``: the publisher's clock ran 3 s ahead
  (then comes back); ``backwards``: stamps running backwards from just before the fault.

Stale and restarts (class ``stale``): ``stale`` — the stream stops; ``restart`` — the
upstream node is destroyed and created again (DDS sees a new writer). ``storm`` (class
``storm``): good samples at several kHz for about a second. The arm's driver states
(class ``driver``, judged as invalid inputs: hold within the window, report, resume):
``paused`` — speed scaling 0 (a pause or a protective stop); ``program_stopped`` — the
robot program stops (latched false) and runs again at the fault's end. Node-level faults:
``parameter`` (a node parameter out of its range at start) and ``sigterm`` (the node is
stopped by SIGTERM: exit 0, no traceback).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

WRONG_FRAME = 'base_link'
FUTURE_S = 10.0
CLOCK_JUMP_S = 3.0
BACKWARDS_START_S = 0.1
JUMP_M = 10.0
JUMP_RAD = 1.0
# A joint command's jump: beyond anything ur_mock may accept as motion. It allows a step of
# (1 + speed_tolerance) v_max min(gap, 0.2 s) from the last accepted command - 0.94 rad for the
# UR5's 3.14 rad/s after a 0.2 s gap - and the clean test stream swings 0.3 rad peak to peak,
# so a sustained 1 rad jump was accepted once the refused run outlasted ~0.15 s on a falling
# stretch of the swing (the fault suite's flaky `ur_mock:command:jump`): 2 rad is not.
COMMAND_JUMP_RAD = 2.0
BEYOND_LIMIT_RAD = 0.3
BAD_POSITION = (0.0, 0.0, -5.0)
BAD_SPEED = (10.0, 0.0, 0.0)
BAD_THETA_RAD = 2.0
BAD_FORCE_N = 1.0e4
BAD_SCALING = 1.5

INVALID = 'invalid'
STALE = 'stale'
STORM = 'storm'
DRIVER = 'driver'
START = 'start'
NODE = 'node'


@dataclass(frozen=True)
class Kind:
    name: str
    klass: str
    text: str


KINDS: dict[str, Kind] = {k.name: k for k in (
    Kind('nan', INVALID, 'a number is NaN'),
    Kind('inf', INVALID, 'a number is +inf'),
    Kind('frame', INVALID, f"frame_id '{WRONG_FRAME}' instead of 'world'"),
    Kind('quaternion', INVALID, 'orientation quaternion of norm 0.5'),
    Kind('names', INVALID, 'joint names of another driver'),
    Kind('length', INVALID, 'one value or point missing'),
    Kind('bounds', INVALID, 'a value outside physical bounds'),
    Kind('jump', INVALID, f'a {JUMP_M:g} m (or {JUMP_RAD:g} rad, {COMMAND_JUMP_RAD:g} rad in a joint command) '
                          f'jump, sustained'),
    Kind('future', INVALID, f'stamped {FUTURE_S:g} s in the future'),
    Kind('backwards', INVALID, 'stamps running backwards'),
    Kind('clock_jump', INVALID, f'the publisher clock jumps {CLOCK_JUMP_S:g} s ahead, then back'),
    Kind('stale', STALE, 'the stream stops'),
    Kind('restart', STALE, 'the upstream node is destroyed and created again'),
    Kind('storm', STORM, 'good samples at several kHz for ~1 s'),
    Kind('paused', DRIVER, 'speed scaling 0: the arm paused or in a protective stop'),
    Kind('program_stopped', DRIVER, 'the robot program stops, then runs again'),
    Kind('parameter', NODE, 'a node parameter out of its range at start'),
    Kind('sigterm', NODE, 'SIGTERM while running'),
)}

#: Which kinds apply to a stream of each shape.
APPLICABLE: dict[str, tuple[str, ...]] = {
    'pose': ('nan', 'inf', 'frame', 'quaternion', 'bounds', 'jump', 'future', 'backwards', 'clock_jump',
             'stale', 'storm', 'restart'),
    'twist': ('nan', 'inf', 'frame', 'bounds', 'future', 'backwards', 'clock_jump', 'stale', 'storm', 'restart'),
    'path': ('nan', 'inf', 'frame', 'length', 'bounds', 'jump', 'future', 'backwards', 'clock_jump',
             'stale', 'storm', 'restart'),
    'odom': ('nan', 'inf', 'frame', 'bounds', 'jump', 'future', 'backwards', 'clock_jump',
             'stale', 'storm', 'restart'),
    'ur_joints': ('nan', 'inf', 'names', 'length', 'bounds', 'jump', 'future', 'backwards', 'clock_jump',
                  'stale', 'storm', 'restart'),
    'glass_joints': ('nan', 'inf', 'names', 'length', 'bounds', 'jump', 'future', 'backwards', 'clock_jump',
                     'stale', 'storm', 'restart'),
    'wrench': ('nan', 'inf', 'frame', 'bounds', 'future', 'backwards', 'clock_jump', 'stale', 'storm', 'restart'),
    'ur_command': ('nan', 'inf', 'length', 'bounds', 'jump', 'stale', 'storm', 'restart'),
    'scaling': ('nan', 'inf', 'bounds', 'paused', 'stale', 'storm', 'restart'),
    'program': ('program_stopped', 'storm', 'restart'),
    'start': ('restart', 'storm'),
}

#: Shapes whose messages carry no header (a storm cannot re-stamp them).
HEADERLESS = ('ur_command', 'scaling', 'program')


@dataclass
class Sample:
    """One message as data: ``stamp`` [s] (None: no header), ``frame``, ``fields``."""

    stamp: float | None
    frame: str | None = 'world'
    fields: dict[str, Any] = field(default_factory=dict)

    def copy(self) -> 'Sample':
        return replace(self, fields={k: (np.array(v, float) if isinstance(v, np.ndarray) else
                                         list(v) if isinstance(v, (list, tuple)) else v)
                                     for k, v in self.fields.items()})


@dataclass(frozen=True)
class FaultContext:
    """What a corruption needs besides the sample: when the fault began [s] and, for the
    arm, the joint limits [rad]."""

    t_inject: float
    joint_upper: tuple[float, ...] = (math.tau,) * 6


def _set(s: Sample, key: str, index, value: float) -> None:
    a = np.array(s.fields[key], float)
    a[index] = value
    s.fields[key] = a if isinstance(s.fields[key], np.ndarray) else a.tolist()


def _glass_index(s: Sample, name: str) -> int:
    names = list(s.fields['names'])
    return names.index(name) if name in names else 0


_PRIMARY = {'pose': ('position', 0), 'twist': ('linear', 0), 'path': ('points', (1, 0)),
            'odom': ('position', 0), 'ur_joints': ('position', 2), 'glass_joints': ('position', 0),
            'wrench': ('force', 0), 'ur_command': ('data', 2), 'scaling': ('data', None)}


def corrupt(kind: str, shape: str, good: Sample, ctx: FaultContext) -> Sample | None:
    """The sample published instead of ``good`` while fault ``kind`` lasts; None: nothing.

    Storms and restarts are not sample corruptions (the harness plays them); for those
    the good sample is returned unchanged."""
    if kind not in APPLICABLE[shape]:
        raise ValueError(f'fault {kind!r} does not apply to a {shape} stream')
    if kind == 'stale':
        return None
    s = good.copy()
    if kind in ('storm', 'restart'):
        return s
    if shape == 'scaling' and kind in ('nan', 'inf', 'bounds', 'paused'):
        s.fields['data'] = {'nan': math.nan, 'inf': math.inf, 'bounds': BAD_SCALING, 'paused': 0.0}[kind]
    elif shape == 'program' and kind == 'program_stopped':
        s.fields['data'] = False
    elif kind in ('nan', 'inf'):
        key, idx = _PRIMARY[shape]
        _set(s, key, idx, math.nan if kind == 'nan' else math.inf)
    elif kind == 'frame':
        s.frame = WRONG_FRAME
    elif kind == 'quaternion':
        s.fields['orientation'] = np.array([0.0, 0.0, 0.0, 0.5])
    elif kind == 'names':
        n = len(s.fields['names'])
        s.fields['names'] = (['cart_x', 'pendulum_theta'][:n] if shape == 'glass_joints'
                             else [f'joint_{i + 1}' for i in range(n)])
    elif kind == 'length':
        if shape == 'path':
            s.fields['points'] = np.asarray(s.fields['points'], float)[:-1]
        elif shape == 'ur_command':
            s.fields['data'] = list(s.fields['data'])[:-1]
        else:
            s.fields['position'] = list(s.fields['position'])[:-1]
    elif kind == 'bounds':
        if shape == 'pose':
            s.fields['position'] = np.array(BAD_POSITION)
        elif shape == 'path':
            pts = np.array(s.fields['points'], float)
            pts[-1] = BAD_POSITION
            s.fields['points'] = pts
        elif shape in ('twist', 'odom'):
            s.fields['linear'] = np.array(BAD_SPEED)
        elif shape == 'ur_joints':
            _set(s, 'position', 2, ctx.joint_upper[2] + BEYOND_LIMIT_RAD)
        elif shape == 'ur_command':
            _set(s, 'data', 2, ctx.joint_upper[2] + BEYOND_LIMIT_RAD)
        elif shape == 'glass_joints':
            _set(s, 'position', _glass_index(s, 'slosh_theta'), BAD_THETA_RAD)
        elif shape == 'wrench':
            _set(s, 'force', 0, BAD_FORCE_N)
    elif kind == 'jump':
        if shape in ('pose', 'odom'):
            s.fields['position'] = np.asarray(s.fields['position'], float) + [JUMP_M, 0.0, 0.0]
        elif shape == 'path':
            s.fields['points'] = np.asarray(s.fields['points'], float) + [JUMP_M, 0.0, 0.0]
        elif shape == 'ur_joints':
            _set(s, 'position', 0, float(s.fields['position'][0]) + JUMP_RAD)
        elif shape == 'ur_command':
            _set(s, 'data', 0, float(s.fields['data'][0]) + COMMAND_JUMP_RAD)
        elif shape == 'glass_joints':
            i = _glass_index(s, 'glass_x')
            _set(s, 'position', i, float(s.fields['position'][i]) + JUMP_M)
    elif kind == 'future':
        s.stamp = s.stamp + FUTURE_S
    elif kind == 'clock_jump':
        s.stamp = s.stamp + CLOCK_JUMP_S
    elif kind == 'backwards':
        s.stamp = ctx.t_inject - BACKWARDS_START_S - (s.stamp - ctx.t_inject)
    return s


def kinds_for(shape: str, only: tuple[str, ...] | None = None) -> tuple[str, ...]:
    kinds = APPLICABLE[shape]
    return kinds if only is None else tuple(k for k in kinds if k in only)
