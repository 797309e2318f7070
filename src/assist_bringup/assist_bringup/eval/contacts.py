"""Contacts of a trial and who caused them: robot-caused or person-caused.

A **contact** is a maximal run of ticks over the whole trial in which

- a person part touches the arm: its capsule clearance to some arm segment (links 0-6, or
  the tool tool0 -> tcp; :mod:`assist_robot.clearance_trace`, as ik_node's whole-arm check
  computes it, with its tool exemptions) is below 0 — the segment reported is the one
  deepest at onset;
- dressing, the ring and the arm: the true axis distance d = |X - T| of the ring centre X
  (where the arm's tcp *is*) from its closest axis point T exceeds ring radius - arm radius
  (the criterion of :mod:`assist_planner.dressing_metrics`).

Each contact is judged at its onset tick j (the first tick of the run), from the motion
that brought it about, i.e. the backward difference over the tick before (forward at the
first tick), Δt = t_j - t_{j-1}:

    n = (Q_j - P_j) / |Q_j - P_j|              from the robot's touching point to the person's
    v_robot  = (P_j - P'_{j-1}) / Δt · n         [m/s] the robot's point toward the person
    v_person = -(Q_j - Q'_{j-1}) / Δt · n        [m/s] the person's point toward the robot

P and Q are the closest points of the two axes (never coincident at onset: the clearance
has just crossed 0, so |Q - P| is about the sum of the radii), P' and Q' the same material
points one tick earlier (same segment parameters). For the ring, P is the ring's centre and
n = (X - T)/d: the ring's rim on the far side of the axis is what touches, and it moves
toward the arm exactly when the centre moves away from the axis (v_robot = v_X · n, with
v_person = -v_T · n, T' the point at the same arc length on the previous axis).

**robot-caused** when v_robot > :data:`ROBOT_SPEED_MPS` (0.01 m/s): the robot's own motion,
not the person's, closed the gap — whatever the person did at the same time (the person's
speed is recorded beside it, for the failure causes); **person-caused** otherwise (the arm
at rest, moving away or sliding along the person while the person moved into it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from assist_planner.arm_axis import ArmAxis

#: [m/s] a touching point moving toward the person faster than this makes the contact robot-caused.
ROBOT_SPEED_MPS = 0.01
#: Names of the arm's segments in the clearance trace (chain order; the last is the tool).
SEGMENTS = tuple(f'link {i}' for i in range(7)) + ('tool',)


@dataclass(frozen=True)
class Contact:
    t: float                # onset [s]
    robot: str              # 'link 0'..'link 6', 'tool', 'ring'
    part: str               # the person part
    robot_speed: float      # [m/s] toward the person at onset
    person_speed: float     # [m/s] toward the robot at onset
    depth: float            # [m] deepest overlap over the contact (negative)
    duration: float         # [s]

    @property
    def kind(self) -> str:
        return 'robot' if self.robot_speed > ROBOT_SPEED_MPS else 'person'


def runs(inside: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) index pairs (end exclusive) of the true runs of a boolean array."""
    x = np.concatenate([[False], np.asarray(inside, bool), [False]])
    edges = np.flatnonzero(x[1:] != x[:-1])
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def _before(j: int, n: int) -> tuple[int, int]:
    """The index pair of the onset's difference: (j - 1, j), or (0, 1) at the first tick."""
    if j > 0:
        return j - 1, j
    return (0, 1) if n > 1 else (0, 0)


def _unit(v: np.ndarray) -> np.ndarray | None:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-9 else None


def capsule_contacts(t, points, part_a, part_b, trace, names) -> list[Contact]:
    """Contacts of the arm (chain points (n, 9, 3)) with the person capsules (n, m, 3)
    given their clearance trace (:class:`assist_robot.clearance_trace.ClearanceTrace`)."""
    t = np.asarray(t, float)
    n = len(t)
    out: list[Contact] = []
    if trace.distance.size == 0:
        return out
    per_part = trace.distance.min(axis=1)                 # (n, m): the part's clearance to the arm
    for k in np.flatnonzero((per_part < 0.0).any(axis=0)):
        for start, end in runs(per_part[:, k] < 0.0):
            i = int(np.argmin(trace.distance[start, :, k]))   # the segment touching first
            j0, j1 = _before(start, n)
            s, u = trace.s[start, i, k], trace.t[start, i, k]

            def robot_pt(j):
                return points[j, i] + s * (points[j, i + 1] - points[j, i])

            def person_pt(j):
                return part_a[j, k] + u * (part_b[j, k] - part_a[j, k])
            dt = t[j1] - t[j0]
            nrm = _unit(person_pt(start) - robot_pt(start))
            if nrm is None:
                nrm = _unit(person_pt(j0) - robot_pt(j0))
            v_r = (robot_pt(j1) - robot_pt(j0)) / dt if dt > 0 else np.zeros(3)
            v_p = (person_pt(j1) - person_pt(j0)) / dt if dt > 0 else np.zeros(3)
            if nrm is None:             # axes crossing: the speeds themselves
                vr, vp = float(np.linalg.norm(v_r)), float(np.linalg.norm(v_p))
            else:
                vr, vp = float(v_r @ nrm), float(-(v_p @ nrm))
            out.append(Contact(float(t[start]), SEGMENTS[i], names[k], vr, vp,
                               float(per_part[start:end, k].min()), float(t[end - 1] - t[start])))
    out.sort(key=lambda c: c.t)
    return out


def axis_closest(arm: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(distance (n,), T (n, 3), arc length (n,)) of points x (n, 3) to the arm axes
    (n, 4, 3) A, B, C, D with the elbow arc: :meth:`ArmAxis.closest`, vectorised."""
    arm = np.asarray(arm, float)
    x = np.asarray(x, float)
    A, B, C, D = arm[:, 0], arm[:, 1], arm[:, 2], arm[:, 3]
    l1 = np.linalg.norm(B - A, axis=1)
    l3 = np.linalg.norm(D - C, axis=1)
    u1, u2 = (B - A) / l1[:, None], (D - C) / l3[:, None]
    alpha = np.arccos(np.clip(np.einsum('ij,ij->i', u1, u2), -1.0, 1.0))
    chord = np.linalg.norm(C - B, axis=1)
    bent = (alpha > 1e-9) & (chord > 0.0)
    rho = np.where(bent, chord / (2.0 * np.sin(0.5 * np.where(bent, alpha, 1.0))), 0.0)
    l2 = np.where(bent, rho * alpha, chord)
    s = np.clip(np.einsum('ij,ij->i', x - A, u1), 0.0, l1)
    best_p = A + s[:, None] * u1
    best_d = np.linalg.norm(x - best_p, axis=1)
    best_s = s
    s = np.clip(np.einsum('ij,ij->i', x - C, u2), 0.0, l3)
    p = C + s[:, None] * u2
    d = np.linalg.norm(x - p, axis=1)
    better = d < best_d
    best_p, best_d, best_s = (np.where(better[:, None], p, best_p), np.where(better, d, best_d),
                              np.where(better, l1 + l2 + s, best_s))
    if bent.any():
        nrm = np.cross(u1, u2)
        nn = np.linalg.norm(nrm, axis=1)
        nrm = nrm / np.where(nn > 0, nn, 1.0)[:, None]
        side = np.cross(nrm, u1)
        side = side / np.maximum(np.linalg.norm(side, axis=1), 1e-300)[:, None]
        centre = B + rho[:, None] * side
        r0 = (B - centre) / np.where(rho > 0, rho, 1.0)[:, None]
        rel = x - centre
        phi = np.clip(np.arctan2(np.einsum('ij,ij->i', rel, u1), np.einsum('ij,ij->i', rel, r0)), 0.0, alpha)
        p = centre + rho[:, None] * (np.cos(phi)[:, None] * r0 + np.sin(phi)[:, None] * u1)
        d = np.linalg.norm(x - p, axis=1)
        better = bent & (d < best_d)
        best_p, best_d, best_s = (np.where(better[:, None], p, best_p), np.where(better, d, best_d),
                                  np.where(better, l1 + rho * phi, best_s))
    return best_d, best_p, best_s


def ring_contacts(t, ring, arm, gap: float) -> tuple[list[Contact], np.ndarray]:
    """Dressing: contacts of the ring (centres (n, 3), where the arm's tcp is) with the true
    arm axes (n, 4, 3), touching when the axis distance exceeds ``gap`` = ring radius - arm
    radius [m]; and the axis distances (n,)."""
    t = np.asarray(t, float)
    ring = np.asarray(ring, float)
    arm = np.asarray(arm, float)
    n = len(t)
    dist, foot, arc = axis_closest(arm, ring)
    out: list[Contact] = []
    for start, end in runs(dist > gap):
        j0, j1 = _before(start, n)
        dt = t[j1] - t[j0]
        e = _unit(ring[start] - foot[start])
        if dt <= 0 or e is None:
            vr = vp = 0.0
        else:
            before = np.asarray(ArmAxis.from_points(arm[j0]).point_at(float(arc[j1])))
            after = np.asarray(ArmAxis.from_points(arm[j1]).point_at(float(arc[j1])))
            vr = float((ring[j1] - ring[j0]) @ e / dt)
            vp = float(-((after - before) @ e) / dt)
        out.append(Contact(float(t[start]), 'ring', 'arm_axis', vr, vp,
                           float(gap - dist[start:end].max()), float(t[end - 1] - t[start])))
    return out, dist


def kind_of(contacts: list[Contact]) -> str:
    """'' (no contact), 'robot' (any robot-caused) or 'person'."""
    if not contacts:
        return ''
    return 'robot' if any(c.kind == 'robot' for c in contacts) else 'person'


def decisive(contacts: list[Contact]) -> Contact | None:
    """The contact a trial is reported by: its first robot-caused one, else its first."""
    for c in contacts:
        if c.kind == 'robot':
            return c
    return contacts[0] if contacts else None
