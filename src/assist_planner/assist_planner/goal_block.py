"""Whether the goal B is blocked by a measured hand, with hysteresis (no ROS).

B is blocked by hand j when it lies inside the hand's keep-out sphere:

    ‖B − C_j‖ < R_j + m            (m = the clearance margin, ``robot.min_clearance_m``)

(the criterion that counts a feeding scene as unsolvable while it lasts: the spoon cannot be
at B without being within m of the hand). With the tool body the controller passes each hand
as the body at B sees it (centre shifted by the body's nearest point, radius plus that
segment's, :meth:`assist_planner.tool_body.ToolBody.as_seen_by_x`), so the same test says
whether the spoon *and its holder* can be at B, and the hold point below keeps the body off.
Once blocked, B counts as free again only when ‖B − C_j‖ ≥ R_j + m + h for every hand
(h = ``release_m``), so measurement noise on a hand sitting at the border does not toggle
the state each tick.

While blocked the planner does not head for B: it waits at the hold point

    H = C_j + (R_j + m + s) (B − C_j)/‖B − C_j‖       (s = the standoff, m)

the point nearest B at m + s from the hand's surface, on the ray from the hand through B:
as the hand moves off B, H moves onto B, so the spoon is as close as the standoff allows
when B frees (B itself when C_j = B: then H = X, it holds where it is). The fields'
repulsion keeps acting while it waits, so it stays off a hand that comes toward it.
:attr:`blocked_s` sums the time spent blocked [s]; :attr:`free_s` is the time since B was last
blocked [s] (inf before the first block): a goal a hand blocked a moment ago is likely to be
blocked again (a hand swinging through it), which the controller's entry uses.
"""
from __future__ import annotations

import math
from typing import Sequence

from . import vec3
from .vec3 import Vec


class GoalBlock:
    __slots__ = ('margin', 'release', 'standoff', 'blocked', 'by', 'gap', 'blocked_s', 'episodes', 'free_s')

    def __init__(self, margin_m: float, release_m: float, standoff_m: float):
        self.margin, self.release, self.standoff = float(margin_m), float(release_m), float(standoff_m)
        self.reset()

    def reset(self) -> None:
        self.blocked = False
        self.by: int | None = None        # index of the blocking hand
        self.gap = 0.0                    # ‖B − C_j‖ − R_j of the blocking hand [m]
        self.blocked_s = 0.0
        self.episodes = 0
        self.free_s = math.inf            # time since B was last blocked [s] (inf: never)

    def update(self, goal: Vec, hands: Sequence[tuple[Vec, float]], dt: float) -> bool:
        """Update with the hands (centre, radius) of this step; returns whether B is blocked."""
        gaps = [vec3.norm(vec3.sub(goal, c)) - r for c, r in hands]
        if not gaps:
            self.blocked, self.by = False, None
            self.free_s += dt
            return False
        j = min(range(len(gaps)), key=gaps.__getitem__)
        limit = self.margin + (self.release if self.blocked else 0.0)
        was = self.blocked
        self.blocked = gaps[j] < limit
        self.by, self.gap = (j, gaps[j]) if self.blocked else (None, gaps[j])
        if self.blocked:
            self.blocked_s += dt
            self.free_s = 0.0
            if not was:
                self.episodes += 1
        else:
            self.free_s += dt
        return self.blocked

    def hold_point(self, x: Vec, goal: Vec, center: Vec, radius: float) -> Vec:
        """H of the module doc for the blocking hand (centre, radius) [m]."""
        dv = vec3.sub(goal, center)
        dist = vec3.norm(dv)
        if dist == 0.0:
            return x
        return vec3.add(center, vec3.scale(dv, (radius + self.margin + self.standoff) / dist))

    def reason(self, name: str) -> str:
        where = (f'{-self.gap * 100:.1f} cm inside the {name}' if self.gap < 0.0
                 else f'{self.gap * 100:.1f} cm from the {name}\'s surface')
        return f'goal B blocked: the tool at B lies {where}, within its keep-out of {self.margin * 100:.1f} cm'
