"""The world around a node under test (no ROS): the good data it is fed, the closed loops
the harness plays for it, and where the person is, for the safety predicates.

One world per node session. :meth:`World.sample` gives the good sample of an input at a
time ``now`` [s, system clock = the nodes' ROS time]; :meth:`World.on_output` takes what
the node published (forces, joint commands, plant states), :meth:`World.advance`
integrates the harness's own models to ``now``; :meth:`World.person` is the person at a
time as point sets (a point, or the vertices of a polyline), :meth:`World.truth` what the
harness knows for certain (glass state, arm joints, the true hand).

- :class:`FeedingWorld` — human_sim's :class:`~human_sim.feeding_scene.FeedingScene`
  (head, hands, their twists; the right hand also as a tracker's estimate).
- :class:`DressingWorld` — human_sim's :class:`~human_sim.dressing_arm.DressingArm` axis.
- :class:`HandCircleWorld` — a hand on a circle (radius 0.1 m, 0.05 m/s) as measured
  pose + twist and as an estimate (box co-transport, the tracker).
- :class:`GlassMpcWorld` — the hand reference x(t) = A sin(2π t / T) and the glass itself,
  :class:`~assist_mpc.cart_pendulum.CartPendulum` integrated from the node's forces (a
  command older than the plant's timeout is F = 0, as ``glass_plant`` does), so a spill is
  judged on the physics, not on what the node believes.
- :class:`GlassForceWorld` — a PD law on the plant's own states, the MPC's stand-in.
- :class:`ArmWorld` — a tcp target on a slow circle near the task's start, its twist, the
  person's hands, and a driver integrating the node's joint commands within the arm's
  speed and acceleration limits (:class:`~assist_robot.joint_motion.JointTracker`)
  publishing ``/joint_states``.
- :class:`MockCommandWorld` — smooth joint commands around the start configuration.
- :class:`PersonSourceWorld` — nothing to feed (human_sim has no inputs): a foreign
  ``/assist/start`` and a foreign measured pose, for starts and storms.
"""
from __future__ import annotations

import math
import threading
from typing import Any

import numpy as np

from assist_common.clamp import elapsed as clamp_elapsed

from .kinds import Sample

IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
START_NAME = 'start'


def _pose(now: float, p, q=IDENTITY) -> Sample:
    return Sample(now, 'world', {'position': np.asarray(p, float), 'orientation': np.asarray(q, float)})


def _twist(now: float, v, w=(0.0, 0.0, 0.0)) -> Sample:
    return Sample(now, 'world', {'linear': np.asarray(v, float), 'angular': np.asarray(w, float)})


def _odom(now: float, p, v) -> Sample:
    return Sample(now, 'world', {'position': np.asarray(p, float), 'orientation': IDENTITY.copy(),
                                 'linear': np.asarray(v, float)})


class World:
    """Base: a clock for the good data from ``t0`` [s], the start of the session (a node
    restarted within the session gets a new /assist/start, the world keeps its clock)."""

    def __init__(self) -> None:
        self.t0: float | None = None
        self.lock = threading.Lock()

    def start(self, t0: float) -> None:
        self.t0 = t0

    def restart(self) -> None:
        """The node under test was started again."""

    def t(self, now: float) -> float:
        return 0.0 if self.t0 is None else max(now - self.t0, 0.0)

    def sample(self, name: str, now: float) -> Sample:
        raise KeyError(name)

    def on_output(self, name: str, now: float, value: Any) -> None:
        pass

    def advance(self, now: float) -> None:
        pass

    def person(self, now: float) -> dict[str, np.ndarray]:
        return {}

    def truth(self, now: float) -> dict[str, Any]:
        return {}


class FeedingWorld(World):
    def __init__(self, params) -> None:
        super().__init__()
        from human_sim.feeding_scene import FeedingScene
        self.scene = FeedingScene.from_params(params)
        h = params.human
        base = np.array(h.torso.base_center, float)
        self.torso = np.array([base, base + [0.0, 0.0, h.torso.length]])

    def sample(self, name: str, now: float) -> Sample:
        snap = self.scene.snapshot(self.t(now))
        if name.endswith('_twist'):
            return _twist(now, snap.twists.get(name[:-6], np.zeros(3)))
        if name == 'hand_estimate':
            return _odom(now, snap.position('right_hand'), snap.twists['right_hand'])
        p, q = snap.poses[name]
        return _pose(now, p, q)

    def person(self, now: float) -> dict[str, np.ndarray]:
        snap = self.scene.snapshot(self.t(now))
        return {'head': snap.position('head')[None], 'right_hand': snap.position('right_hand')[None],
                'left_hand': snap.position('left_hand')[None], 'torso': self.torso}


class DressingWorld(World):
    def __init__(self, params) -> None:
        super().__init__()
        from human_sim.dressing_arm import DressingArm
        self.arm = DressingArm.from_params(params)

    def sample(self, name: str, now: float) -> Sample:
        return Sample(now, 'world', {'points': np.array(self.arm.curve(self.t(now)).key_points(), float)})

    def person(self, now: float) -> dict[str, np.ndarray]:
        pts = np.array(self.arm.curve(self.t(now)).key_points(), float)
        return {'arm_axis': pts, 'shoulder': pts[-1:]}


class HandCircleWorld(World):
    """p(t) = c + r [cos ωt, 0, sin ωt], ω = speed / r (the x-z plane, in front of the box)."""

    def __init__(self, center=(0.25, 0.0, 0.35), radius: float = 0.1, speed: float = 0.05) -> None:
        super().__init__()
        self.c, self.r, self.w = np.asarray(center, float), radius, speed / radius

    def position(self, now: float) -> np.ndarray:
        a = self.w * self.t(now)
        return self.c + self.r * np.array([math.cos(a), 0.0, math.sin(a)])

    def velocity(self, now: float) -> np.ndarray:
        a = self.w * self.t(now)
        return self.r * self.w * np.array([-math.sin(a), 0.0, math.cos(a)])

    def sample(self, name: str, now: float) -> Sample:
        if name == 'hand_estimate':
            return _odom(now, self.position(now), self.velocity(now))
        if name.endswith('_twist'):
            return _twist(now, self.velocity(now))
        return _pose(now, self.position(now))

    def person(self, now: float) -> dict[str, np.ndarray]:
        return {'right_hand': self.position(now)[None]}

    def truth(self, now: float) -> dict[str, Any]:
        return {'hand': self.position(now)}


class GlassMpcWorld(World):
    """Reference hand x_r(t) = A sin(2π t/T) along world x from ``glass.start``, and the glass."""

    def __init__(self, params, amplitude_m: float = 0.15, period_s: float = 6.0,
                 command_timeout_s: float = 0.2, substep_s: float = 0.002) -> None:
        super().__init__()
        from assist_mpc.cart_pendulum import CartPendulum
        self.model = CartPendulum.from_params(params)
        self.start_xyz = np.array(params.glass.start, float)
        self.A, self.T = amplitude_m, period_s
        self.timeout, self.substep = command_timeout_s, substep_s
        self.s = np.zeros(4)
        self.F = 0.0
        self.F_time: float | None = None
        self.last: float | None = None
        self.log: list[tuple[float, float, float, float, float, float]] = []   # t, x, v, θ, ω, F

    def restart(self) -> None:
        """A new run of the MPC: a new glass, at rest where the old one was put down."""
        with self.lock:
            self.s = np.zeros(4)
            self.F, self.F_time, self.last = 0.0, None, None

    def x_ref(self, now: float) -> float:
        return self.A * math.sin(2 * math.pi * self.t(now) / self.T)

    def v_ref(self, now: float) -> float:
        return self.A * 2 * math.pi / self.T * math.cos(2 * math.pi * self.t(now) / self.T)

    def sample(self, name: str, now: float) -> Sample:
        if name == 'reference':
            return _pose(now, self.start_xyz + [self.x_ref(now), 0.0, 0.0])
        if name == 'reference_twist':
            return _twist(now, [self.v_ref(now), 0.0, 0.0])
        with self.lock:
            s = self.s.copy()
            F = self.F
            t_state = self.last if self.last is not None else now
        return Sample(t_state, '', {'names': ['glass_x', 'slosh_theta'], 'position': [s[0], s[2]],
                                'velocity': [s[1], s[3]], 'effort': [F, 0.0]})

    def on_output(self, name: str, now: float, value: Any) -> None:
        if name == 'force':
            f = float(value[0])
            with self.lock:
                if math.isfinite(f):
                    self.F, self.F_time = f, now
                else:            # a non-finite force moves nothing: the glass is pushed by 0
                    self.F, self.F_time = 0.0, now

    def advance(self, now: float) -> None:
        with self.lock:
            if self.last is None:
                self.last = now
                return
            elapsed = clamp_elapsed(now, self.last, 0.1)
            self.last = now
            F = self.F if self.F_time is not None and now - self.F_time <= self.timeout else 0.0
            if elapsed > 0:
                n = max(1, math.ceil(elapsed / self.substep))
                self.s = self.model.rk4(self.s, F, elapsed, n)
            self.log.append((now, *map(float, self.s), F))

    def truth(self, now: float) -> dict[str, Any]:
        with self.lock:
            return {'glass': self.s.copy()}


class GlassForceWorld(World):
    """F = (M + m) (k_p (x_r − x) − k_d ẋ), clipped to ±F_max, from the plant's newest state;
    x_r(t) = A sin(2π t / T). Gentle gains: the water stays within a few degrees."""

    def __init__(self, params, amplitude_m: float = 0.1, period_s: float = 4.0, kp: float = 4.0,
                 kd: float = 4.0, f_max_n: float = 2.0) -> None:
        super().__init__()
        from assist_mpc.cart_pendulum import CartPendulum
        self.model = CartPendulum.from_params(params)
        self.A, self.T, self.kp, self.kd, self.f_max = amplitude_m, period_s, kp, kd, f_max_n
        self.state: tuple[float, float] | None = None    # newest (x, ẋ) the plant published

    def sample(self, name: str, now: float) -> Sample:
        with self.lock:
            st = self.state
        x_r = self.A * math.sin(2 * math.pi * self.t(now) / self.T)
        f = 0.0
        if st is not None:
            mass = self.model.M + self.model.m
            f = float(np.clip(mass * (self.kp * (x_r - st[0]) - self.kd * st[1]), -self.f_max, self.f_max))
        return Sample(now, 'world', {'force': np.array([f, 0.0, 0.0])})

    def on_output(self, name: str, now: float, value: Any) -> None:
        if name == 'plant' and np.all(np.isfinite(value[:2])):
            with self.lock:
                self.state = (float(value[0]), float(value[1]))


class ArmWorld(World):
    """The tcp target p(t) = p0 + r [0, cos ωt − 1, sin ωt] (ω = speed / r) with identity
    orientation, its twist, the person, and the driver of the arm."""

    def __init__(self, task: str, params, radius: float = 0.03, speed: float = 0.015) -> None:
        super().__init__()
        from assist_robot import task_geometry
        from assist_robot.joint_motion import JointTracker
        from assist_robot.kinematics import RobotModel
        from assist_robot.placement import initial_configuration
        from assist_robot.urdf import JOINT_NAMES
        self.task = task
        self.robot = RobotModel.for_task(task, params)
        self.q0, _ = initial_configuration(task, params, self.robot)
        lim = self.robot.limits
        self.driver = JointTracker(self.q0, lim.velocity, lim.acceleration, lim.lower, lim.upper)
        self.names = list(JOINT_NAMES)
        self.p0, self.r0 = task_geometry.start_pose(task, params)
        self.r, self.w = radius, speed / radius
        self.person_world = FeedingWorld(params) if task == 'feeding' else None
        self.last: float | None = None
        self.refused = 0

    def start(self, t0: float) -> None:
        super().start(t0)
        if self.person_world is not None:
            self.person_world.start(t0)

    def target(self, now: float) -> tuple[np.ndarray, np.ndarray]:
        a = self.w * self.t(now)
        p = self.p0 + self.r * np.array([0.0, math.cos(a) - 1.0, math.sin(a)])
        v = self.r * self.w * np.array([0.0, -math.sin(a), math.cos(a)])
        return p, v

    def sample(self, name: str, now: float) -> Sample:
        if name == 'target':
            from scipy.spatial.transform import Rotation
            return _pose(now, self.target(now)[0], Rotation.from_matrix(self.r0).as_quat())
        if name == 'target_twist':
            return _twist(now, self.target(now)[1])
        if name == 'speed_scaling':
            return Sample(None, None, {'data': 1.0})
        if name == 'program_running':
            return Sample(None, None, {'data': True})
        if name == 'joint_states':
            with self.lock:
                q, v = self.driver.q.copy(), self.driver.v.copy()
            return Sample(now, '', {'names': list(self.names), 'position': q.tolist(),
                                    'velocity': v.tolist()})
        return self.person_world.sample(name, now)

    def on_output(self, name: str, now: float, value: Any) -> None:
        if name != 'command':
            return
        from assist_robot.joint_motion import CommandError
        with self.lock:
            try:
                self.driver.command(value)
            except CommandError:
                self.refused += 1       # a driver refuses it too; the predicates judge it

    def advance(self, now: float) -> None:
        with self.lock:
            if self.last is not None:
                self.driver.step(clamp_elapsed(now, self.last, 0.05))
            self.last = now

    def person(self, now: float) -> dict[str, np.ndarray]:
        return self.person_world.person(now) if self.person_world is not None else {}

    def truth(self, now: float) -> dict[str, Any]:
        with self.lock:
            return {'q': self.driver.q.copy()}


class MockCommandWorld(World):
    """q(t) = q0 + a sin(2π t / T) on the shoulder pan and the last wrist joint."""

    def __init__(self, task: str, params, amplitude_rad: float = 0.15, period_s: float = 4.0) -> None:
        super().__init__()
        from assist_robot.kinematics import RobotModel
        from assist_robot.placement import initial_configuration
        self.robot = RobotModel.for_task(task, params)
        self.q0, _ = initial_configuration(task, params, self.robot)
        self.a, self.T = amplitude_rad, period_s

    def command(self, now: float) -> np.ndarray:
        d = self.a * math.sin(2 * math.pi * self.t(now) / self.T)
        return self.q0 + np.array([d, 0.0, 0.0, 0.0, 0.0, d])

    def sample(self, name: str, now: float) -> Sample:
        return Sample(None, None, {'data': self.command(now).tolist()})


class PersonSourceWorld(World):
    """human_sim reads nothing; a foreign node may still publish beside it."""

    def __init__(self, params) -> None:
        super().__init__()
        self.feeding = FeedingWorld(params)

    def start(self, t0: float) -> None:
        super().start(t0)
        self.feeding.start(t0)

    def sample(self, name: str, now: float) -> Sample:
        return self.feeding.sample('right_hand', now)
