"""The scripted scene of a scenario, as the offline robot checks see it (uses human_sim).

For the placement check (:func:`reachability`), the report and the benchmarks only:
no node imports this module: ik_node knows the person from ``/human/measured/...``.

Targets are (position [m], rotation matrix) of ``tcp`` in ``world``, oriented as
the task nodes publish them on ``/assist/ee_target``:

- feeding: identity (spoon pose not specified; the IK is position-only);
  samples along A -> B and on a 0.1 m tube around it (the escape loop leaves the
  line; 0.1 m is our bound for that detour, the thesis gives none);
- dressing: the ring frame, x along the arm tangent (the rotation from world x to
  the tangent, :func:`~assist_robot.task_geometry.rotation_x_to`), along the arm axis
  from X0 to D at task times 0 .. time_limit (the shoulder swings);
- transport: identity (gripper kept as it started), hand path + box.offset;
- glass: identity (upright), glass.start + [x, 0, 0] for x in
  [-0.05, x_final + 0.05] (the reference line plus a margin for overshoot).

The person is the scripted one as capsules (sizes: :func:`task_geometry.person_parts`).
"""
from __future__ import annotations

import math

import numpy as np

from human_sim.dressing_arm import DressingArm
from human_sim.feeding_scene import FeedingScene
from human_sim.transport_path import TransportHand

from .clearance import Person
from .placement import Reachability, check
from .task_geometry import Target, person_parts, rotation_x_to


def targets(task: str, params, step_s: float = 0.25) -> list[Target]:
    """Samples of every tcp target the task can ask for, in task order (see module doc)."""
    eye = np.eye(3)
    out: list[Target] = []
    if task == 'feeding':
        a, b = np.array(params.path.start, float), np.array(params.path.goal, float)
        u = (b - a) / np.linalg.norm(b - a)
        n1 = np.cross(u, [1.0, 0.0, 0.0])
        n1 /= np.linalg.norm(n1)
        n2 = np.cross(u, n1)
        for s in np.linspace(0.0, 1.0, 21):
            p = a + s * (b - a)
            out.append((p, eye))
            if 0.0 < s < 1.0:
                for ang in np.linspace(0.0, 2 * math.pi, 6, endpoint=False):
                    out.append((p + 0.1 * (math.cos(ang) * n1 + math.sin(ang) * n2), eye))
        return out
    if task == 'dressing':
        arm = DressingArm.from_params(params)
        off = np.array(params.ring.start_offset, float)
        dynamic = params.arm.shoulder_rate != 0.0
        times = np.arange(0.0, params.time_limit_s + 1e-9, step_s * 4) if dynamic else [0.0]
        for t in times:
            c = arm.curve(float(t))
            for sl in np.linspace(0.0, c.length, 16):
                w = 1.0 - sl / c.length
                out.append((c.point_at(sl) + w * off, rotation_x_to(c.tangent_at(sl))))
        return out
    if task == 'transport':
        hand = TransportHand.from_params(params)
        off = np.array(params.box.offset, float)
        for t in np.arange(0.0, hand.path.duration + 1e-9, step_s):
            out.append((hand.path.position(float(t)) + off, eye))
        return out
    if task == 'glass':
        g = np.array(params.glass.start, float)
        for x in np.linspace(-0.05, params.reference.x_final_m + 0.05, 22):
            out.append((g + np.array([x, 0.0, 0.0]), eye))
        return out
    raise ValueError(f'unknown task {task!r}')


def person_at(task: str, params, t: float) -> Person:
    """The scripted (true) person at task time t as capsules."""
    person = Person()
    parts = {p.name: p for p in person_parts(task, params)}
    if task == 'feeding':
        snap = FeedingScene.from_params(params).snapshot(t)
        for name, (pos, _) in snap.poses.items():
            if name in parts:
                part = parts[name]
                person.set(name, *part.capsule(pos), radius=part.radius, tool=part.tool)
    elif task == 'dressing':
        part = parts['arm_axis']
        person.set_polyline('arm_axis', DressingArm.from_params(params).curve(t).key_points(),
                            part.radius, tool=part.tool)
    elif task == 'transport':
        part = parts['right_hand']
        person.set('right_hand', TransportHand.from_params(params).path.position(t),
                   radius=part.radius, tool=part.tool)
    return person


def person_at_start(task: str, params) -> Person:
    """The scripted person at task time 0 (see :func:`task_geometry.person_parts`)."""
    return person_at(task, params, 0.0)


def reachability(task: str, params, robot=None) -> Reachability:
    """:func:`assist_robot.placement.check` on the scenario's targets and person at t = 0."""
    return check(task, params, targets(task, params), person_at_start(task, params), robot)
