"""What each task asks of the arm: its tcp targets, its start pose, and the person.

Targets are (position [m], rotation matrix) of ``tcp`` in ``world``, oriented as
the task nodes publish them on ``/assist/ee_target``:

- feeding: identity (spoon pose not specified; the IK is position-only);
  samples along A -> B and on a 0.1 m tube around it (the escape loop leaves the
  line; 0.1 m is our bound for that detour, the thesis gives none);
- dressing: the ring frame, x along the arm tangent (the rotation from world x to
  the tangent, :func:`rotation_x_to`), along the arm axis from X0 to D at task
  times 0 .. time_limit (the shoulder swings);
- transport: identity (gripper kept as it started), hand path + box.offset;
- glass: identity (upright), glass.start + [x, 0, 0] for x in
  [-0.05, x_final + 0.05] (the reference line plus a margin for overshoot).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from .clearance import Person

Target = tuple[np.ndarray, np.ndarray]


def rotation_x_to(tangent) -> np.ndarray:
    """The smallest rotation taking world x to the unit vector ``tangent``."""
    t = np.asarray(tangent, float)
    t = t / np.linalg.norm(t)
    x = np.array([1.0, 0.0, 0.0])
    axis = np.cross(x, t)
    s, c = float(np.linalg.norm(axis)), float(x @ t)
    if s < 1e-12:
        return np.eye(3) if c > 0 else Rotation.from_rotvec([0.0, 0.0, math.pi]).as_matrix()
    return Rotation.from_rotvec(axis / s * math.atan2(s, c)).as_matrix()


def _dressing_arm(params):
    from human_sim.dressing_arm import DressingArm
    return DressingArm.from_params(params)


def start_pose(task: str, params) -> Target:
    """The tcp pose the task begins at (where the mock arm is put at start)."""
    eye = np.eye(3)
    if task == 'feeding':
        return np.array(params.path.start, float), eye
    if task == 'dressing':
        curve = _dressing_arm(params).curve(0.0)
        return curve.A + np.array(params.ring.start_offset, float), rotation_x_to(curve.tangent_at(0.0))
    if task == 'transport':
        return np.array(params.hand.start, float) + np.array(params.box.offset, float), eye
    if task == 'glass':
        return np.array(params.glass.start, float), eye
    raise ValueError(f'unknown task {task!r}')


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
        arm = _dressing_arm(params)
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
        from human_sim.transport_path import TransportHand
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


def person_at_start(task: str, params) -> Person:
    """The person as capsules at task time 0, from the scenario parameters.

    feeding: head, torso (axis from base_center up by length), both hands;
    dressing: the arm axis A-B-C-D (not checked against the tool: the ring is
    meant to be around it); transport: the hand (not against the tool: the box
    is between); glass: nobody."""
    person = Person()
    if task == 'feeding':
        h = params.human
        person.set('head', h.head.center, radius=h.head.radius)
        base = np.array(h.torso.base_center, float)
        person.set('torso', base, base + [0.0, 0.0, h.torso.length], h.torso.radius)
        person.set('right_hand', h.right_hand.center, radius=h.right_hand.radius)
        person.set('left_hand', h.left_hand.center, radius=h.left_hand.radius)
    elif task == 'dressing':
        person.set_polyline('arm_axis', _dressing_arm(params).curve(0.0).key_points(),
                            params.arm.radius, tool=False)
    elif task == 'transport':
        person.set('right_hand', params.hand.start, radius=0.5 * params.hand.size, tool=False)
    return person


def person_at(task: str, params, t: float) -> Person:
    """The true person at task time t (for the reachability check and the report)."""
    person = person_at_start(task, params)
    if task == 'feeding':
        from human_sim.feeding_scene import FeedingScene
        snap = FeedingScene.from_params(params).snapshot(t)
        for name in ('right_hand', 'left_hand'):
            person.set(name, snap.position(name))
    elif task == 'dressing':
        person.set_polyline('arm_axis', _dressing_arm(params).curve(t).key_points(),
                            params.arm.radius, tool=False)
    elif task == 'transport':
        from human_sim.transport_path import TransportHand
        person.set('right_hand', TransportHand.from_params(params).path.position(t))
    return person


#: Which measured person streams ik_node needs per task (topic part, kind).
PERSON_STREAMS: dict[str, tuple[tuple[str, str], ...]] = {
    'feeding': (('right_hand', 'pose'), ('left_hand', 'pose')),
    'dressing': (('arm_axis', 'path'),),
    'transport': (('right_hand', 'pose'),),
    'glass': (),
}
