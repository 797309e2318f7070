"""Feeding controller, thesis eqs. 1.4, 1.21–1.22 (§1.3.3), with the escape loop of §1.2.1.

    s   = (‖A − B‖ − ‖X − B‖) / ‖A − B‖, clamped to [0, 1]                    (1.4)
    u   = v γ(s) + Σ_hands w_j β(‖X − C_j‖ − R_hand) + q ε(‖X − C_head‖ − R_head)  (1.21)
          [+ u_esc, eqs. 1.9–1.10, see :mod:`escape_loop`]
    X⁺  = X + u Δt                                                          (1.22)

v = (B − X)/‖B − X‖, w_j = (X − C_j)/‖X − C_j‖, q = (X − C_head)/‖X − C_head‖; speeds in
m/s, positions in m, Δt in s. Obstacles are passed at every step (positions and, when
known, velocities), so the same code serves static and moving hands, the simulation
and the live node.

Discrete-time safety (not in the thesis, which relies on ε → ∞): ε is capped at
``eps_cap`` (the design rule requires eps_cap > γ_max + Σβ_max), and one Euler step never
moves X by more than ``head_step_fraction`` of its current clearance from the head
surface, so X cannot jump into the head however large Δt is.

Ours, beside the thesis's loop (``planner.detour``, ``planner.approach_limit``; both off is
the thesis's loop exactly):

- detour (:mod:`assist_planner.detour`): when the straight segment X–B meets a keep-out
  sphere (hand radius + ``keepout_margin_m`` + its speed × ``detour_replan_s``, the head
  radius + ``keepout_margin_m``) the field's attractor is the next waypoint W of a path
  around them, re-planned every ``detour_replan_s`` and whenever X comes within 1 cm of W:
  v = (W − X)/‖W − X‖ in eq. 1.21, γ(s) still of s toward B. A re-plan keeps the path being
  followed while every leg of it from X is clear and it is at most (1 + ``detour_hysteresis``)
  times as long as the new one (a hand swinging beside the path otherwise flips the shortest
  one from side to side, and the spoon, turning with it, stays where it is). The fields' β
  and ε stay as in eq. 1.21. A floor on progress: when the fields leave less than γ_min of u along v (the
  field's local minimum, where γ and β cancel), u gets the missing part along v, so the
  field cannot stall short of B; the approach limit and ε keep that safe;
- blocked goal (:mod:`assist_planner.goal_block`): while B lies inside a hand's keep-out
  (radius + ``robot.min_clearance_m``; free again ``block_release_m`` beyond it) the
  attractor is the hold point nearest B at
  ``hold_standoff_m`` beyond that keep-out, approached at
  min(γ, ‖H − X‖ / 0.5 s); :attr:`FeedingController.block` says by which hand;
- entry into a contested goal: while B is free but contested - a hand's surface within
  ``keepout_margin_m`` of its keep-out around B (a hand hovering near the mouth), or a hand
  blocked B less than ``entry_memory_s`` ago (a hand swinging through B's keep-out and out
  again, wherever it is now) - the progress floor is ``entry_speed_mps`` instead of γ_min,
  unless a hand closes on X faster than β_max / 2 from near enough to reach X's keep-out
  before X, at the entry speed, reaches B (then the field's retreat keeps its full weight).
  Near B the thesis's γ is γ_min and β of a hand 3–5 cm away exceeds it, so without this
  the spoon creeps in at γ_min and a window of 1–2 s between two passes of the hand is too
  short; the approach limit still caps the motion toward every hand. With ``hold_follow``
  the hold point of a blocked goal is followed the same way (floor min(``entry_speed_mps``,
  ‖H − X‖ / 0.5 s)), so the spoon is next to B when it frees;
- approach limit (:mod:`assist_planner.approach_limit`): the component of u toward each
  hand and the head is capped at max(d − ``robot.min_clearance_m``, 0) / ``approach_tau_s``
  (d its surface distance), after every other term;
- the tool body (:mod:`assist_planner.tool_body`, ``planner.tool_body``): the hands are
  seen by the body rigid with the spoon (holder and flange), not by X alone: β of eq. 1.21,
  the escape direction and the approach limit use each hand shifted to the body's nearest
  point (:meth:`~assist_planner.tool_body.ToolBody.as_seen_by_x`), the detour plans X
  around each hand's keep-out in X's space (the body's capsules, as spheres), and the goal
  counts as blocked when the body at B is within the keep-out margin of a hand (a hand
  beside B that the holder would run through, not only one on B), its hold point taken from
  the hand so shifted. The head (ε, the step fraction) stays of X: the holder points away
  from it.

Thesis values come from config/tasks/feeding.yaml through :meth:`FeedingConfig.from_params`:
``planner.beta_max`` max_β = 0.2 m/s (eq. 1.14), ``planner.theta_beta`` θ_β = 44 1/m
(eq. 1.15), ``planner.w_eps`` W_ε = 200000 (eq. 1.18).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from . import detour as detour_mod
from . import vec3
from .approach_limit import approach_speed, limit_approach
from .escape_loop import EscapeLoop, escape_direction
from .goal_block import GoalBlock
from .profiles import beta_bump, epsilon, gamma_trapezoid
from .tool_body import ToolBody
from .vec3 import Vec


@dataclass(frozen=True)
class Obstacle:
    """A sphere X must keep out of (a hand, the head): centre [m], radius [m], velocity
    [m/s] (None when unknown). (Not :class:`assist_common.params.base.Sphere`, the
    parameter model: this is the obstacle as measured at one step.)"""

    center: Vec
    radius: float
    velocity: Vec | None = None


@dataclass(frozen=True)
class FeedingConfig:
    start: Vec
    goal: Vec
    tolerance_m: float          # b [m]
    gamma_min: float
    gamma_max: float
    s_a: float
    s_c: float
    beta_max: float
    theta_beta: float
    w_eps: float
    eps_cap: float
    escape_r: float
    escape_wait_s: float        # escape_k · escape_ref_dt [s]
    escape_speed: float         # escape_gain · γ_max
    escape_max_s: float
    head_step_fraction: float
    detour: bool = False
    keepout_margin_m: float = 0.05      # [m] planning keep-out beyond the radii
    detour_replan_s: float = 0.1        # [s]
    clearance_m: float = 0.02           # [m] robot.min_clearance_m: blocked goal, approach stop
    approach_limit: bool = False
    approach_tau_s: float = 0.25        # [s]
    body: ToolBody | None = None        # None: the spoon is a point (the thesis)
    hold_standoff_m: float = 0.01       # [m] the hold point beyond the blocking hand's keep-out
    entry_speed: float = 0.05           # [m/s] the progress floor into a contested free goal (≤ γ_min: none)
    entry_memory_s: float = 0.0         # [s] a free goal stays contested this long after it was blocked
    hold_follow: bool = False           # the hold point followed at the entry speed (not γ)
    detour_hysteresis: float = 0.0      # the followed path is kept unless 1 + this times longer than a new one
    block_release_m: float = 0.01       # [m] a blocked goal is free again this far beyond the keep-out

    @classmethod
    def from_params(cls, p) -> 'FeedingConfig':
        """From :class:`assist_common.params.feeding.FeedingParams`."""
        pl = p.planner
        return cls(vec3.as_vec(p.path.start), vec3.as_vec(p.path.goal), p.path.tolerance_m,
                   pl.gamma_min, pl.gamma_max, pl.s_a, pl.s_c, pl.beta_max, pl.theta_beta,
                   pl.w_eps, pl.eps_cap, pl.escape_r, pl.escape_k * pl.escape_ref_dt,
                   pl.escape_gain * pl.gamma_max, pl.escape_max_s, pl.head_step_fraction,
                   pl.detour, pl.keepout_margin_m, pl.detour_replan_s, p.robot.min_clearance_m,
                   pl.approach_limit, pl.approach_tau_s, ToolBody.from_params(pl),
                   pl.hold_standoff_m, pl.entry_speed_mps, pl.entry_memory_s, pl.hold_follow,
                   pl.detour_hysteresis, pl.block_release_m)

    def speed_bound(self, n_hands: int) -> float:
        """Largest |u| the controller can command [m/s]: γ_max + n β_max + ε_cap + escape
        (n β_max is the worst case of eq. 1.17: n hands pushing the same way), + the floor with
        the detour's progress floor (it replaces u's part along v by at most max(γ_min, the
        entry speed), so |u| grows by at most that; the approach limit only removes)."""
        return (self.gamma_max + n_hands * self.beta_max + self.eps_cap + self.escape_speed
                + (max(self.gamma_min, self.entry_speed) if self.detour else 0.0))


@dataclass
class StepInfo:
    s: float
    gamma: float
    betas: tuple[float, ...]
    eps: float
    field_speed: float
    escaping: bool
    limited: bool
    waypoint: Vec | None = None      # the detour's attractor (None: B, the thesis's)
    blocked: bool = False
    approach_cut: bool = False


HOLD_SETTLE_S = 0.5        # [s] the hold point is approached at most at distance / this
WAYPOINT_REACHED_M = 0.01  # [m] within this of the waypoint X re-plans


class FeedingController:
    """Stateful through the escape loop, the last step's speed and (ours) the detour path
    and the blocked-goal state."""

    def __init__(self, cfg: FeedingConfig):
        self.cfg = cfg
        self.ab = vec3.norm(vec3.sub(cfg.start, cfg.goal))
        self.escape = EscapeLoop(cfg.escape_r * cfg.gamma_min, cfg.escape_wait_s, cfg.gamma_min,
                                 cfg.escape_speed, cfg.escape_max_s)
        self.block = GoalBlock(cfg.clearance_m, cfg.block_release_m, cfg.hold_standoff_m)
        self.reset()

    def reset(self) -> None:
        self.escape.reset()
        self.block.reset()
        self.last_speed = math.inf
        self.path: list[Vec] | None = None
        self.since_plan = math.inf
        self.plans = 0
        self.detour_s = 0.0          # [s] time spent following a waypoint other than B

    def progress(self, x: Vec) -> float:
        """s of eq. 1.4, clamped to [0, 1]."""
        s = (self.ab - vec3.norm(vec3.sub(x, self.cfg.goal))) / self.ab
        return 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)

    def distance_to_goal(self, x: Vec) -> float:
        return vec3.norm(vec3.sub(self.cfg.goal, x))

    def reached(self, x: Vec) -> bool:
        return self.distance_to_goal(x) <= self.cfg.tolerance_m

    def fields(self, x: Vec, hands: Sequence[Obstacle], head: Obstacle,
               attractor: Vec | None = None, speed_cap: float = math.inf) -> tuple[Vec, StepInfo]:
        """u of eq. 1.21 (eq. 1.7 with two hands and the head) without the escape term [m/s].
        ``attractor``: the point v points to (None: B, the thesis's); ``speed_cap``: γ is
        at most this [m/s] (the hold point's settling)."""
        c = self.cfg
        gx, gy, gz = c.goal
        bx, by, bz = gx - x[0], gy - x[1], gz - x[2]
        db = math.sqrt(bx * bx + by * by + bz * bz)
        s = (self.ab - db) / self.ab                        # eq. 1.4
        s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
        gam = gamma_trapezoid(s, c.gamma_min, c.gamma_max, c.s_a, c.s_c)
        if attractor is not None:
            gam = min(gam, speed_cap)
            bx, by, bz = attractor[0] - x[0], attractor[1] - x[1], attractor[2] - x[2]
            db = math.sqrt(bx * bx + by * by + bz * bz)
        if db > 0.0:
            k = gam / db
            ux, uy, uz = bx * k, by * k, bz * k             # v γ(s), v of eq. 1.12
        else:
            ux = uy = uz = 0.0
        betas = []
        for h in hands:
            hx, hy, hz = x[0] - h.center[0], x[1] - h.center[1], x[2] - h.center[2]
            d = math.sqrt(hx * hx + hy * hy + hz * hz)
            beta = beta_bump(max(d - h.radius, 0.0), c.beta_max, c.theta_beta)   # β(‖X − C‖ − R_hand), eq. 1.21
            betas.append(beta)
            if d > 0.0:
                k = beta / d                                # w β, w of eq. 1.13
                ux += hx * k
                uy += hy * k
                uz += hz * k
        qx, qy, qz = x[0] - head.center[0], x[1] - head.center[1], x[2] - head.center[2]
        dq = math.sqrt(qx * qx + qy * qy + qz * qz)
        eps = epsilon(dq - head.radius, c.w_eps, c.eps_cap)    # ε(‖X − C_head‖ − R_head), eq. 1.21
        if dq > 0.0:
            k = eps / dq                                    # q ε, q of eq. 1.16
            ux += qx * k
            uy += qy * k
            uz += qz * k
        speed = math.sqrt(ux * ux + uy * uy + uz * uz)
        return (ux, uy, uz), StepInfo(s, gam, tuple(betas), eps, speed, False, False)

    def velocity(self, x: Vec, hands: Sequence[Obstacle], head: Obstacle, dt: float) -> tuple[Vec, StepInfo]:
        """The commanded velocity u [m/s] for a step of ``dt`` [s] from X (advances the
        escape loop's timers, and with the detour the re-planning and blocked timers, by dt)."""
        c = self.cfg
        attractor, cap = None, math.inf
        if c.detour:
            attractor, cap = self._attractor(x, hands, head, dt)
        if c.body is not None:
            hands = [self._seen_by_body(x, h) for h in hands]
        u, info = self.fields(x, hands, head, attractor, cap)
        if c.detour:
            info.blocked = self.block.blocked
            info.waypoint = attractor
            if attractor != c.goal:
                self.detour_s += dt

        def direction() -> Vec:
            if not hands:
                return escape_direction(x, c.start, c.goal)
            j = max(range(len(hands)), key=lambda i: info.betas[i])
            return escape_direction(x, hands[j].center, c.goal, hands[j].velocity)

        esc = self.escape.update(self.last_speed, info.field_speed, dt, direction)
        if self.escape.active:
            u = vec3.add(u, esc)                            # + u_esc of eq. 1.10
            info.escaping = True
        if c.detour:
            floor = min(c.gamma_min, cap)
            if c.entry_speed > floor and self._entry_open(x, hands):
                floor = c.entry_speed
            elif c.hold_follow and self.block.blocked and self._not_closing(x, hands, attractor):
                floor = min(c.entry_speed, cap)
            u = self._progress_floor(x, u, attractor, floor)
        if c.approach_limit:
            near = [(h.center, h.radius) for h in hands] + [(head.center, head.radius)]
            u, info.approach_cut = limit_approach(x, u, near, c.clearance_m, c.approach_tau_s)
        # one step never covers more than a fraction of the clearance from the head
        step = vec3.norm(u) * dt
        clear = vec3.norm(vec3.sub(x, head.center)) - head.radius
        if clear > 0.0 and step > c.head_step_fraction * clear:
            u = vec3.scale(u, c.head_step_fraction * clear / step)
            info.limited = True
        self.last_speed = vec3.norm(u)
        return u, info

    # --- ours: detour, blocked goal, progress floor, tool body -------------------------------
    def _seen_by_body(self, x: Vec, h: Obstacle) -> Obstacle:
        center, radius = self.cfg.body.as_seen_by_x(x, h.center, h.radius)
        return Obstacle(center, radius, h.velocity)

    def keep_outs(self, hands: Sequence[Obstacle], head: Obstacle) -> list[detour_mod.KeepOut]:
        """The planning keep-out spheres in X's space: hands (radius + margin + speed ×
        re-plan period; with the tool body its capsules around each hand, as spheres) and the
        head (radius + margin) [m]."""
        c = self.cfg
        out = []
        for h in hands:
            rho = h.radius + c.keepout_margin_m + (vec3.norm(h.velocity) * c.detour_replan_s if h.velocity else 0.0)
            if c.body is None:
                out.append(detour_mod.KeepOut(h.center, rho))
            else:
                out.extend(detour_mod.KeepOut(p, r) for p, r in c.body.keep_out_spheres(h.center, rho))
        out.append(detour_mod.KeepOut(head.center, head.radius + c.keepout_margin_m))
        return out

    def _hands_at_goal(self, hands: Sequence[Obstacle]) -> list[tuple[Vec, float]]:
        """The hands (centre, radius) as the spoon at B sees them [m]: as measured, or with the
        tool body each shifted to the body's nearest point with the body at B
        (:meth:`~assist_planner.tool_body.ToolBody.as_seen_by_x`), so a hand beside B that the
        holder would run through blocks B as one on B does."""
        body, goal = self.cfg.body, self.cfg.goal
        if body is None:
            return [(h.center, h.radius) for h in hands]
        return [body.as_seen_by_x(goal, h.center, h.radius) for h in hands]

    def _attractor(self, x: Vec, hands: Sequence[Obstacle], head: Obstacle, dt: float) -> tuple[Vec, float]:
        """The point the field heads for and the cap on γ (module doc: detour, blocked goal)."""
        c = self.cfg
        at_goal = self._hands_at_goal(hands)
        self.block.update(c.goal, at_goal, dt)
        if self.block.blocked:
            center, radius = at_goal[self.block.by]
            target = self.block.hold_point(x, c.goal, center, radius)
            cap = vec3.norm(vec3.sub(target, x)) / HOLD_SETTLE_S
        else:
            target, cap = c.goal, math.inf
        self.since_plan += dt
        stale = (self.path is None or vec3.norm(vec3.sub(self.path[-1], target)) > WAYPOINT_REACHED_M or self.since_plan >= c.detour_replan_s
                 or vec3.norm(vec3.sub(self.path[1], x)) < WAYPOINT_REACHED_M)
        if stale:
            keep = self.keep_outs(hands, head)
            new = detour_mod.plan(x, target, keep) or [x, target]
            if not self._keeps_path(x, target, new, keep):
                self.path = new
            else:
                self.path = [x] + self.path[1:]
            self.since_plan = 0.0
            self.plans += 1
        return self.path[1], cap

    def _keeps_path(self, x: Vec, target: Vec, new: list[Vec], keep: Sequence[detour_mod.KeepOut]) -> bool:
        """Whether the path being followed stays instead of ``new`` (``detour_hysteresis`` h):
        it ends at the same target, X has not reached its next waypoint, every leg from X on
        is clear of the keep-outs, and it is at most (1 + h) times as long as ``new``. A hand
        moving beside a detour otherwise flips the shortest path from one side to the other at
        each re-plan, and the spoon, turning with it, makes no progress."""
        h, old = self.cfg.detour_hysteresis, self.path
        if h <= 0.0 or old is None or len(old) < 3:
            return False
        if vec3.norm(vec3.sub(old[-1], target)) > WAYPOINT_REACHED_M or vec3.norm(vec3.sub(old[1], x)) < WAYPOINT_REACHED_M:
            return False
        legs = [x] + old[1:]
        if not all(detour_mod.segment_clear(a, b, keep) for a, b in zip(legs, legs[1:])):
            return False
        return detour_mod.path_length(legs) <= (1.0 + h) * detour_mod.path_length(new)

    def detour_metrics(self, hand_names: Sequence[str]) -> dict:
        """``blocked_s`` [s], ``blocked_episodes``, ``blocked_at_end``, ``blocked_reason``
        (None unless blocked at the end), ``detour_s`` [s] (time following a waypoint other
        than B), ``detour_plans`` of the run so far."""
        b = self.block
        return {'blocked_s': b.blocked_s, 'blocked_episodes': b.episodes, 'blocked_at_end': b.blocked,
                'blocked_reason': b.reason(hand_names[b.by]) if b.blocked else None,
                'detour_s': self.detour_s, 'detour_plans': self.plans}

    def _entry_open(self, x: Vec, hands: Sequence[Obstacle]) -> bool:
        """Whether the goal is free but contested (module doc: entry): not blocked, the nearest
        hand's surface within ``keepout_margin_m`` of its keep-out around B (the gap
        :attr:`block` measured this step), and no hand (as the tool body sees it) closing on
        X faster than β_max / 2."""
        c = self.cfg
        if not hands or self.block.blocked:
            return False
        if self.block.gap >= c.clearance_m + c.keepout_margin_m and not self.block.free_s < c.entry_memory_s:
            return False
        return self._not_closing(x, hands, c.goal)

    def _not_closing(self, x: Vec, hands: Sequence[Obstacle], target: Vec) -> bool:
        """No hand (as the tool body sees it) closes on X faster than β_max / 2, unless it is so
        far that at its closing speed v it reaches X's keep-out (radius + ``clearance_m``) only
        after X, at the entry speed, has reached ``target``: gap > v · ‖target − X‖ / v_entry."""
        c = self.cfg
        t_goal = vec3.norm(vec3.sub(target, x)) / c.entry_speed if c.entry_speed > 0.0 else math.inf
        for h in hands:
            if h.velocity is None:
                continue
            v = approach_speed(h.center, h.velocity, x)
            if v > 0.5 * c.beta_max and vec3.norm(vec3.sub(x, h.center)) - h.radius - c.clearance_m <= v * t_goal:
                return False
        return True

    @staticmethod
    def _progress_floor(x: Vec, u: Vec, attractor: Vec, floor: float) -> Vec:
        """u with at least ``floor`` [m/s] along v = (W − X)/‖W − X‖ (module doc)."""
        v = vec3.unit(vec3.sub(attractor, x))
        along = vec3.dot(u, v)
        if along < floor:
            u = vec3.add(u, vec3.scale(v, floor - along))
        return u

    def step(self, x: Vec, hands: Sequence[Obstacle], head: Obstacle, dt: float) -> tuple[Vec, Vec, StepInfo]:
        """One Euler step (eq. 1.22; eq. 1.8 in general): returns (X⁺, u, info)."""
        u, info = self.velocity(x, hands, head, dt)
        return (x[0] + u[0] * dt, x[1] + u[1] * dt, x[2] + u[2] * dt), u, info
