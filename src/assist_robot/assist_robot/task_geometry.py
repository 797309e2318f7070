"""What each task asks of the arm, from the task's parameters alone: the tcp pose it
starts at, and which parts of the person the arm must keep clear of.

Nothing here knows where the person *is*: ik_node learns that only from the measured
streams ``/human/measured/<part>/pose|path`` (:class:`PersonPart` turns one sample into
a capsule). The scripted person and the targets it leads to (for the offline placement
check and the report) are in :mod:`assist_robot.scene_sim`.

Start poses (position [m], rotation matrix) of ``tcp`` in ``world``, oriented as the
task nodes publish targets on ``/assist/ee_target``:

- feeding: ``path.start``, identity (spoon pose not specified);
- dressing: ``arm.tip + ring.start_offset``, the ring frame with x along the arm's
  tangent at the tip; at t = 0 the arm is at rest (xi(0) = 0) with the forearm along
  +x (thesis §1.4.1, eq. 1.38), so the frame is the identity;
- transport: ``hand.start + box.offset``, identity (gripper kept as it started);
- glass: ``glass.start``, identity (upright).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

Target = tuple[np.ndarray, np.ndarray]

#: Direction of the dressing forearm from the tip A at t = 0 (world +x, thesis §1.4.1).
FOREARM_AT_REST = np.array([1.0, 0.0, 0.0])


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


def start_pose(task: str, params) -> Target:
    """The tcp pose the task begins at (where the mock arm is put at start)."""
    eye = np.eye(3)
    if task == 'feeding':
        return np.array(params.path.start, float), eye
    if task == 'dressing':
        return (np.array(params.arm.tip, float) + np.array(params.ring.start_offset, float),
                rotation_x_to(FOREARM_AT_REST))
    if task == 'transport':
        return np.array(params.hand.start, float) + np.array(params.box.offset, float), eye
    if task == 'glass':
        return np.array(params.glass.start, float), eye
    raise ValueError(f'unknown task {task!r}')


@dataclass(frozen=True)
class PersonPart:
    """One measured part of the person, as the whole-arm clearance sees it.

    ``kind`` 'pose': a capsule of ``radius`` [m] centred on the measured position, of
    ``length`` [m] along the measured orientation's z axis (0: a sphere);
    ``kind`` 'path': the measured polyline (the arm axis A, B, C, D), ``radius`` around it.
    ``tool``: also checked against the tool capsule (False where the tool is meant to
    touch it: the dressing ring around the arm, the box held by the hand).
    """

    name: str
    kind: str
    radius: float
    tool: bool = True
    length: float = 0.0

    def capsule(self, position, rotation=None) -> tuple[np.ndarray, np.ndarray]:
        """End points (a, b) [m] of a 'pose' part measured at ``position`` (rotation: 3x3)."""
        p = np.asarray(position, float)
        if self.length <= 0.0:
            return p, p
        z = np.array([0.0, 0.0, 1.0]) if rotation is None else np.asarray(rotation, float)[:, 2]
        half = 0.5 * self.length * z
        return p - half, p + half


def person_parts(task: str, params) -> tuple[PersonPart, ...]:
    """The parts of the person the task's arm must keep clear of, with their sizes from
    the task's parameters (the person model; where they are comes only from measurements).

    feeding: head, torso (upright capsule of torso.length around its measured centre) and
    both hands; dressing: the arm axis (not against the tool: the ring goes around it);
    transport: the hand (not against the tool: the box is between); glass: nobody."""
    if task == 'feeding':
        h = params.human
        return (PersonPart('head', 'pose', h.head.radius),
                PersonPart('torso', 'pose', h.torso.radius, length=h.torso.length),
                PersonPart('right_hand', 'pose', h.right_hand.radius),
                PersonPart('left_hand', 'pose', h.left_hand.radius))
    if task == 'dressing':
        return (PersonPart('arm_axis', 'path', params.arm.radius, tool=False),)
    if task == 'transport':
        return (PersonPart('right_hand', 'pose', 0.5 * params.hand.size, tool=False),)
    if task == 'glass':
        return ()
    raise ValueError(f'unknown task {task!r}')
