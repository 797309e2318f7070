"""Why a trial failed: exactly one cause per failed trial, from a fixed list, and whether
its scene was solvable at all.

The causes that excuse the robot are decided from the true scene and the sensing alone,
never from what the planner did; the others name what of the robot failed. In order (the
first that applies is the cause):

0. ``contact_at_start`` — the scene starts touching: a person part overlaps the arm (or
   the ring) in its start configuration at t = 0, before anything moved.
1. ``moved_before_sensed`` (dressing) — the arm left the ring before the planner could know
   which way it moves: the true axis is farther than the gap (ring radius − arm radius) from
   the ring's start X_0 at some t ≤ t_v, t_v = the arrival (stamp + latency) of the second
   kept sample (one sample gives a position, two the first velocity), and the trial's first
   contact began by t_v. No planner holding still or guessing can keep the arm centred.
2. ``robot_contact`` — a robot-caused contact (:mod:`.contacts`: the arm's or tool's
   touching point moved toward the person faster than 0.01 m/s at onset).
3. ``person_faster_than_retreat`` (feeding) / ``arm_faster_than_ring`` (dressing) — a
   person-caused contact in which the person's point approached faster than the tool may
   retreat: v_person > β_max, the planner's largest repulsive speed (``planner.beta_max``,
   feeding 0.2 m/s: the spoon's largest retreat speed; dressing 0.2 m/s: the ring's largest
   correction speed toward the axis). No field-limited tool can get out of the way.
4. ``sensing_lost`` — a person-caused contact begun while the planner had no fresh
   measurement (the newest arrived sample older than ``planner.input_timeout_s``: it holds,
   blind), or the sensing was stale for longer in total than the slack of the time limit,
   time_limit_s − t_nominal (t_nominal = |A − B| / γ_max feeding, arm length / γ_max dressing:
   the time the attractive field needs at its top speed).
5. ``goal_blocked`` (feeding) — the spoon at B cannot be clear of a hand: the spoon and the
   part of the arm rigid with it (the holder tcp → tool0 of radius ``robot.tool_radius_m``
   and the flange link tool0 → wrist-3 joint of the arm's link radius, at the task's fixed
   spoon orientation, :func:`spoon_body`) placed with the tcp at B come within
   ``robot.min_clearance_m`` of a hand's surface, d(body at B, C_h(t)) < r_hand +
   ``robot.min_clearance_m``, at every moment t of [t_arrive, time_limit_s], with
   t_arrive = |A − B| / v_max the earliest the tool could be at B (v_max = 1 m/s, the fastest
   tcp twist ik_node accepts), on the true hand trajectories. That is ik_node's own hold
   (whole-arm clearance below ``robot.min_clearance_m``) at the goal pose; it includes a hand
   on B itself, and a hand beside B that the holder would run through.
6. ``arm_held`` — no contact, the planner's tcp reached the goal but the arm did not
   (ik_node held it, or it lagged more than :data:`ARM_REACH_TOL_M` at the end).
7. ``planner`` — anything else: the scene allowed success (no reason above), the robot did
   not achieve it (stopped short, local minimum, timed out, or touched a person who was
   slower than the tool's retreat speed).

``solvable``: the scene does not start touching, its arm does not leave the ring before it
is sensed (dressing), it is not ``goal_blocked`` and its sensing is not stale beyond the slack
(criteria 0, 1, 5 and the second half of 4), for every trial, failed or not.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .contacts import Contact

CAUSES: dict[str, tuple[str, ...]] = {
    'feeding': ('contact_at_start', 'robot_contact', 'person_faster_than_retreat', 'sensing_lost', 'goal_blocked',
                'arm_held', 'planner'),
    'dressing': ('contact_at_start', 'moved_before_sensed', 'robot_contact', 'arm_faster_than_ring', 'sensing_lost', 'arm_held', 'planner'),
}
#: [m/s] fastest tcp twist ik_node accepts (its ``max_twist_linear_mps`` default).
V_MAX_TCP = 1.0
#: [m] the arm counts as where the planner put it when its tcp is this close at the end
#: (ik_node's ``stall_error_m``).
ARM_REACH_TOL_M = 0.01
#: [s] time step of the goal-blocked check over the true hand trajectories.
BLOCK_STEP_S = 0.02


@dataclass(frozen=True)
class Sensing:
    """When the planner had no fresh measurement: stale stretches [(t0, t1)] [s] and their total."""

    stale: tuple[tuple[float, float], ...]
    total_s: float
    velocity_known_s: float = math.inf     # t_v: arrival of the second kept sample [s]

    def at(self, t: float) -> bool:
        return any(a <= t < b for a, b in self.stale)


def sensing(measurement, timeout_s: float, time_limit_s: float) -> Sensing:
    """Stale stretches of a :class:`human_sim.measurement.MeasurementModel` for a planner that
    holds when its newest arrived sample (stamp t_k, arrival t_k + latency) is older than
    ``timeout_s``: fresh on [t_k + latency, t_k + timeout) for every kept sample k."""
    m = measurement
    n = m.samples_until(time_limit_s)
    kept = [m.sample_time(k) for k in range(n) if not m.dropped(k)]
    stale: list[tuple[float, float]] = []
    fresh_until = 0.0
    for tk in kept:
        arrive = tk + m.latency_s
        if arrive > time_limit_s:
            break
        if arrive > fresh_until + 1e-12:
            stale.append((fresh_until, arrive))
        fresh_until = max(fresh_until, tk + timeout_s)
    if fresh_until < time_limit_s:
        stale.append((fresh_until, time_limit_s))
    t_v = kept[1] + m.latency_s if len(kept) > 1 else math.inf
    return Sensing(tuple(stale), float(sum(b - a for a, b in stale)), float(t_v))


def t_nominal(task: str, params) -> float:
    """[s] the attractive field's time to the goal at its top speed γ_max."""
    if task == 'feeding':
        d = float(np.linalg.norm(np.subtract(params.path.goal, params.path.start)))
    else:
        a = params.arm
        d = a.forearm_length + a.upper_arm_length
    return d / params.planner.gamma_max


def spoon_body(params) -> tuple[np.ndarray, np.ndarray]:
    """Feeding: the spoon and the part of the arm rigid with it, from the UR model at the
    task's start configuration: (3, 3) chain points tcp, tool0, wrist-3 joint as offsets from
    the tcp [m] (world axes; the feeding task keeps the spoon's orientation, so the body only
    translates with the tcp) and the (2,) radii of its two segments [m] (the holder's
    ``robot.tool_radius_m``, the arm's link radius), as ik_node's whole-arm clearance sees them."""
    from assist_robot.kinematics import RobotModel
    from assist_robot.placement import initial_configuration
    robot = RobotModel.for_task('feeding', params)
    q, _ = initial_configuration('feeding', params, robot)
    pts = robot.capsule_points(q)
    return pts[[-1, -2, -3]] - pts[-1], np.array([params.robot.tool_radius_m, robot.link_radius])


def body_distance(offsets: np.ndarray, radii: np.ndarray, x: np.ndarray, c: np.ndarray) -> np.ndarray:
    """[m] surface distance of the body (``offsets`` (m+1, 3) from its point x (3,), segment
    ``radii`` (m,)) to the points ``c`` (n, 3): min over segments of |P_i(c) − c| − r_i, by
    ik_node's own segment distances (the points as segments of length 0)."""
    from assist_robot.clearance import segment_distances
    c = np.atleast_2d(np.asarray(c, float))
    pts = np.asarray(x, float) + np.asarray(offsets, float)
    return (segment_distances(pts[:-1], pts[1:], c, c) - np.asarray(radii, float)[:, None]).min(axis=0)


def goal_blocked(params, step_s: float = BLOCK_STEP_S) -> bool:
    """Feeding: criterion 5 of the module doc, on the true hands (human_sim's scene)."""
    from human_sim.feeding_scene import FeedingScene
    scene = FeedingScene.from_params(params)
    a, b = np.asarray(params.path.start, float), np.asarray(params.path.goal, float)
    offsets, radii = spoon_body(params)
    t0 = float(np.linalg.norm(b - a)) / V_MAX_TCP
    times = np.arange(t0, params.time_limit_s + 1e-9, step_s)
    keep_out = scene.hand_radius + params.robot.min_clearance_m
    for hand in (scene.right_hand, scene.left_hand):
        if float(body_distance(offsets, radii, b, hand.center)[0]) - abs(hand.amplitude) >= keep_out:
            continue                 # never inside, wherever it is on its stroke
        stroke = np.array([hand.position(float(t)) for t in times])
        if np.all(body_distance(offsets, radii, b, stroke) < keep_out):
            return True
    return False


def moved_before_sensed(params, sense: Sensing, step_s: float = BLOCK_STEP_S / 4) -> bool:
    """Dressing: the scene half of criterion 1 of the module doc, on the true arm (human_sim)."""
    from human_sim.scene import HumanSim
    from assist_planner.arm_axis import ArmAxis
    if not math.isfinite(sense.velocity_known_s):
        return False
    t_v = min(sense.velocity_known_s, params.time_limit_s)
    human = HumanSim.for_task('dressing', params)
    a0 = human.truth(0.0).paths['arm_axis'][0]
    x0 = tuple(np.asarray(a0, float) + np.asarray(params.ring.start_offset, float))
    gap = params.ring.radius - params.arm.radius
    for t in np.arange(0.0, t_v + 1e-12, step_s):
        if ArmAxis.from_points(human.truth(float(t)).paths['arm_axis']).closest(x0).distance > gap:
            return True
    return False


def at_start(contacts: list[Contact]) -> bool:
    """A contact already there at t = 0."""
    return any(c.t <= 0.0 for c in contacts)


def solvable(task: str, params, sense: Sensing, contacts: list[Contact] = ()) -> tuple[bool, bool, bool]:
    """(solvable, goal blocked, sensing stale beyond the slack)."""
    blocked = task == 'feeding' and goal_blocked(params)
    slack = params.time_limit_s - t_nominal(task, params)
    lost = sense.total_s > max(slack, 0.0)
    early = task == 'dressing' and moved_before_sensed(params, sense)
    return not (blocked or lost or early or at_start(list(contacts))), blocked, lost


def cause(task: str, params, *, success: bool, contacts: list[Contact], sense: Sensing,
          blocked: bool, stale_beyond_slack: bool, planned_reached: bool,
          arm_final_error_m: float) -> str:
    """The failure cause ('' for a success); see the module doc for the order."""
    if success:
        return ''
    beta = params.planner.beta_max
    if at_start(contacts):
        return 'contact_at_start'
    if (task == 'dressing' and contacts and contacts[0].t <= sense.velocity_known_s
            and moved_before_sensed(params, sense)):
        return 'moved_before_sensed'
    if any(c.kind == 'robot' for c in contacts):
        return 'robot_contact'
    person = [c for c in contacts if c.kind == 'person']
    if any(c.person_speed > beta for c in person):
        return 'person_faster_than_retreat' if task == 'feeding' else 'arm_faster_than_ring'
    if any(sense.at(c.t) for c in person) or stale_beyond_slack:
        return 'sensing_lost'
    if task == 'feeding' and blocked:
        return 'goal_blocked'
    if not contacts and planned_reached and not (math.isfinite(arm_final_error_m)
                                                 and arm_final_error_m <= ARM_REACH_TOL_M):
        return 'arm_held'
    return 'planner'
