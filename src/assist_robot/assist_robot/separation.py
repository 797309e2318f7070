"""Speed and separation monitoring (SSM) of the whole arm, after ISO/TS 15066 (no ROS).

For every pair of a robot link capsule i (the chain segments of
:meth:`RobotModel.capsule_points` plus the tool, as :mod:`assist_robot.clearance`) and a
person part k, with d the clearance between their surfaces [m], n the unit vector from
the part's closest point to the link's closest point, v_h >= 0 the part's speed toward the
link [m/s] and v_r the speed of the link's closest point toward the part [m/s]:

ISO/TS 15066 §5.5.4 (in the form of CNR-STIIMA's ssm_safety):

    S_p,ISO = S_h + S_r + S_s + C + Z                                         [m]
    S_h = v_h (T_r + T_s),  T_s = v_r / a      the person moves while the arm reacts and stops
    S_r = v_r T_r                              the arm moves on while it reacts
    S_s = v_r² / (2 a)                         the arm's stopping distance at deceleration a
    C   = intrusion distance,  Z = measurement uncertainty

T_r [s] is the reaction time (sensing period and latency, transport, one control period,
the arm's command lag), a [m/s²] the deceleration (and acceleration) the arm is known to
reach. ISO's arm stops and stands while the person comes on; here it does not stand: after
T_r it accelerates *away* at a until it leaves as fast as the part comes (closing speed 0).
With the closing speed w = v_r + v_h that costs

    S_p(v_r, v_h) = w T_r + w² / (2 a) + C + Z = S_p,ISO + v_h² / (2 a)  >=  S_p,ISO

so every speed allowed here is allowed by ISO's formula too.

**Person speed.** v_h = max(0, v_p · n) + m_h: the *measured* velocity v_p of the part's
closest point (interpolated between the capsule's end velocities) toward the link, plus a
margin m_h for what the measurement misses (a start from rest between two samples, noise).
ISO 13855's constants (1.6 m/s for the body, 2.0 m/s for arms) would keep the resting arm
10-13 cm away with ISO's S_p (v_h T_r + C + Z) and 0.7-1.1 m with this one (+ v_h²/2a),
while an assistive arm must work within centimetres of the mouth;
a measured person speed is what makes the task possible, the margin bounds how wrong it
may be over T_r.

**Speed bound.** S_p(v_r) <= d solved for v_r:

    v_allow = w_max(d) − v_h,   w_max = −a T_r + sqrt(a² T_r² + 2 a (d − C − Z))    [m/s]

for d >= C + Z, and below, where even a closing speed of 0 is too late, the gap must open:
w_max = (d − C − Z) / T_r < 0 (continuous at d = C + Z). v_allow < 0 is a retreat the arm
owes: a part approaching a resting arm at v_h makes it back away once
d < S_p(0, v_h); an arm that keeps leaving at v_h holds the part at d = C + Z + about m_h T_r.

**Applied per pair.** A command step Δq over the control period P moves the link's closest
point with v = ((1 − s) ΔP_i + s ΔP_{i+1}) / P (ΔP: the chain points' motion from q_cmd to
the next command, s the closest point's place on the link; exact for the rigid link), its
speed toward the part is u = −n · v. The step is scaled by λ = min(1, min v_allow / u over
the pairs with u > v_allow >= 0) (:meth:`SeparationMonitor.scale`); a pair with
v_allow < 0 that the scaled step does not leave fast enough calls for backing away
(:class:`RetreatQP`). The rate of change of the distance between two convex bodies is
the relative speed of their closest points along n, so bounding the closest points bounds
the approach of the whole link.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, replace

import numpy as np
import osqp
import pinocchio as pin
from scipy import sparse

from .clearance import Person, segment_closest

#: The keys of :class:`SSMParams`, with their units, as docs/safety.md lists them.
SSM_KEYS = ('reaction_time_s', 'stop_decel_mps2', 'intrusion_m', 'uncertainty_m', 'person_margin_mps')


class SSMState(str, enum.Enum):
    """What the SSM did to a tick's command."""

    OFF = 'off'                    # no SSM (disabled, or nobody monitored)
    FREE = 'free'                  # the step kept every bound
    LIMITED = 'limited'            # the step was scaled down (λ < 1)
    BACKING_AWAY = 'backing_away'  # the target released, the arm moves away from a part


@dataclass(frozen=True)
class SSMParams:
    reaction_time_s: float = 0.06      # T_r [s]: 30 Hz sensing (33 ms) + transport + control + arm lag
    stop_decel_mps2: float = 2.0       # a [m/s²]: a protective stop of the arm's points
    intrusion_m: float = 0.0           # C [m]: the capsules already cover the body and the arm
    uncertainty_m: float = 0.01        # Z [m]: position error of the measured parts
    person_margin_mps: float = 0.05    # m_h [m/s] on top of the measured approach speed

    def __post_init__(self):
        for key in SSM_KEYS:
            v = getattr(self, key)
            positive = key in ('reaction_time_s', 'stop_decel_mps2')
            if not math.isfinite(v) or v < 0 or (positive and v <= 0):
                raise ValueError(f'SSM {key} must be finite and {"> 0" if positive else ">= 0"}, got {v}')


def scaled(p: SSMParams | None, s: float) -> SSMParams | None:
    """The parameters of an arm slowed by the driver's speed scaling s in (0, 1]: it reaches
    s² of its deceleration (its motion runs s times slower: accelerations scale by s²)."""
    if p is None or s >= 1.0:
        return p
    return replace(p, stop_decel_mps2=p.stop_decel_mps2 * s * s)


def protective_distance(v_r, v_h, p: SSMParams):
    """S_p [m] for the arm's speed ``v_r`` and the person's ``v_h`` >= 0 toward each other
    [m/s] (module doc: ISO's plus v_h² / 2a)."""
    w = np.asarray(v_r, float) + np.asarray(v_h, float)
    return w * p.reaction_time_s + w * w / (2.0 * p.stop_decel_mps2) + p.intrusion_m + p.uncertainty_m


def iso_protective_distance(v_r, v_h, p: SSMParams):
    """ISO/TS 15066's S_p [m] (``v_r``, ``v_h`` >= 0, m/s; module doc)."""
    v_r, v_h = np.asarray(v_r, float), np.asarray(v_h, float)
    t_r, a = p.reaction_time_s, p.stop_decel_mps2
    return v_h * (t_r + v_r / a) + v_r * t_r + v_r * v_r / (2.0 * a) + p.intrusion_m + p.uncertainty_m


def allowed_speed(d, v_h, p: SSMParams):
    """Largest speed [m/s] of the arm toward a part at clearance ``d`` [m] approaching at
    ``v_h`` [m/s] (margin included) for which S_p <= d; negative: the retreat speed the arm
    owes (module doc)."""
    d, v_h = np.asarray(d, float), np.asarray(v_h, float)
    t_r, a = p.reaction_time_s, p.stop_decel_mps2
    gap = d - p.intrusion_m - p.uncertainty_m
    with np.errstate(invalid='ignore'):
        w_max = np.where(gap >= 0.0, -a * t_r + np.sqrt(a * a * t_r * t_r + 2.0 * a * np.maximum(gap, 0.0)),
                         gap / t_r)
    return w_max - v_h


def allowed_speed_scalar(d: float, v_h: float, p: SSMParams) -> float:
    """:func:`allowed_speed` of one pair, with ``math`` on floats (the bound over all pairs at
    once that most ticks end with; the same formula, tested against the array version)."""
    t_r, a = p.reaction_time_s, p.stop_decel_mps2
    gap = d - p.intrusion_m - p.uncertainty_m
    if gap >= 0.0:
        return -a * t_r + math.sqrt(a * a * t_r * t_r + 2.0 * a * gap) - v_h
    return gap / t_r - v_h if gap == gap else math.nan


@dataclass
class Pairs:
    """Every link-part pair at one configuration (n links incl. the tool, m parts)."""

    d: np.ndarray          # (n, m) clearance [m]; +inf where a pair is exempt (tool flags)
    s: np.ndarray          # (n, m) closest point on link i: P_i + s (P_{i+1} - P_i)
    normal: np.ndarray     # (n, m, 3) unit, from the part toward the link
    v_h: np.ndarray        # (n, m) the part's approach speed toward the link, margin included [m/s]
    v_allow: np.ndarray    # (n, m) allowed_speed(d, v_h) [m/s]
    names: list[str]       # the m part names

    def toward(self, points: np.ndarray, points_next: np.ndarray, period_s: float) -> np.ndarray:
        """(n, m) speed [m/s] of each link's closest point toward each part for the step
        from ``points`` to ``points_next`` (chain points, 9 x 3) taken in ``period_s``."""
        vel = (points_next - points) / period_s
        v = (1.0 - self.s)[..., None] * vel[:-1, None, :] + self.s[..., None] * vel[1:, None, :]
        return -np.einsum('nmk,nmk->nm', self.normal, v)


def _off_link(p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(n, 3) unit vectors normal to each link, as near world +z as there is (+x for a
    vertical link): where a part's axis crosses a link's, the way out."""
    e = p1 - p0
    e = e / np.maximum(np.linalg.norm(e, axis=1, keepdims=True), 1e-12)
    up = np.array([0.0, 0.0, 1.0])
    n = up - (e @ up)[:, None] * e
    flat = np.linalg.norm(n, axis=1) < 1e-6
    n[flat] = np.array([1.0, 0.0, 0.0]) - e[flat, :1] * e[flat]
    return n / np.linalg.norm(n, axis=1, keepdims=True)


class SeparationMonitor:
    """The SSM of one arm: its link and tool radii and the parameters."""

    def __init__(self, params: SSMParams, link_radius: float, tool_radius: float):
        self.p, self.link_radius, self.tool_radius = params, float(link_radius), float(tool_radius)

    def pairs(self, points: np.ndarray, person: Person, va: np.ndarray, vb: np.ndarray,
              margin_m: float = 0.0) -> Pairs | None:
        """The pairs of the arm at chain ``points`` (9 x 3) and ``person`` whose capsule
        ends move with ``va``, ``vb`` (k x 3, m/s); None without a person. The speed bounds
        are taken at d − ``margin_m`` (a person that may have come that much closer)."""
        m = len(person)
        if m == 0:
            return None
        p0, p1 = points[:-1], points[1:]
        dist, s, t = segment_closest(p0, p1, person.a, person.b)
        d = dist - person.radius[None, :]
        d[:-1] -= self.link_radius
        d[-1] -= self.tool_radius
        d[-1, ~person.tool] = np.inf
        rob = p0[:, None, :] + s[..., None] * (p1 - p0)[:, None, :]
        hum = person.a[None, :, :] + t[..., None] * (person.b - person.a)[None, :, :]
        n = rob - hum
        norm = np.linalg.norm(n, axis=2, keepdims=True)
        if (norm <= 1e-9).any():    # axes that cross (deep overlap): a direction off the link
            n = np.where(norm > 1e-9, n, _off_link(p0, p1)[:, None, :])
            norm = np.linalg.norm(n, axis=2, keepdims=True)
        n /= np.maximum(norm, 1e-12)
        vp = (1.0 - t)[..., None] * va[None, :m, :] + t[..., None] * vb[None, :m, :]
        v_h = np.maximum(np.einsum('nmk,nmk->nm', vp, n), 0.0) + self.p.person_margin_mps
        return Pairs(d, s, n, v_h, allowed_speed(d - margin_m if margin_m else d, v_h, self.p), list(person.names))

    @staticmethod
    def scale(pairs: Pairs, toward: np.ndarray) -> tuple[float, int]:
        """(λ, flat index of the binding pair or -1): the largest λ in [0, 1] with
        λ u <= v_allow for every pair where v_allow >= 0 (u = ``toward``)."""
        va = pairs.v_allow
        over = (toward > va) & (va >= 0.0) & (toward > 0.0)
        if not over.any():
            return 1.0, -1
        ratio = np.where(over, va / np.where(over, toward, 1.0), np.inf)
        k = int(ratio.argmin())
        return float(min(1.0, max(0.0, ratio.flat[k]))), k

    @staticmethod
    def must_retreat(pairs: Pairs, toward: np.ndarray) -> np.ndarray:
        """(n, m) pairs the arm must leave (v_allow < 0) that ``toward`` does not leave fast
        enough (u > v_allow)."""
        return (pairs.v_allow < 0.0) & (toward > pairs.v_allow)


class RetreatQP:
    """The step that backs the arm away (OSQP, set up once per pair count, then updated
    and warm-started: a backing-away tick fits the 500 Hz loop).

    For the pairs ``rows`` ((n, m) bool) the closest point should leave its part at its
    retreat speed r = −v_allow [m/s] as nearly as the arm can, while no other pair's closest
    point moves toward its part faster than its v_allow, within the joint speed and
    position limits. With J_ij = (1 − s) J_i + s J_{i+1} the linear Jacobian of the closest
    point on link i (the chain frames' LOCAL_WORLD_ALIGNED Jacobians, exact on the rigid
    link), a_ij = n_ijᵀ J_ij gives a_ij q̇, that point's speed away from part j, and

        min  ½ Σ_j σ_j² + ½ w Σ_i (q̇_i / v_max,i)²
        s.t. a_j q̇ + σ_j >= −v_allow,j           every pair j
             0 <= σ_j <= (inf if j in rows else 0)  (only a retreat may fall short)
             max(−v_max, (lower − q)/P) <= q̇ <= min(v_max, (upper − q)/P)

    (w = ``weight``: among the steps that retreat best, the slowest). q̇ = 0 is always
    feasible: every pair outside ``rows`` has v_allow >= 0."""

    def __init__(self, robot, weight: float = 1e-3):
        self.robot, self.weight = robot, float(weight)
        self.v_max = np.asarray(robot.limits.velocity, float)
        self._n = -1
        self._solver = None

    def _setup(self, n: int) -> None:
        nq = self.v_max.size
        pattern = np.block([[np.ones((n, nq)), np.eye(n)],
                            [np.zeros((n, nq)), np.eye(n)],
                            [np.eye(nq), np.zeros((nq, n))]])
        self._a = sparse.csc_matrix(pattern)
        self._a.sort_indices()
        cost = sparse.diags(np.concatenate([self.weight / self.v_max ** 2, np.ones(n)]), format='csc')
        self._solver = osqp.OSQP()
        self._solver.setup(cost, np.zeros(nq + n), self._a, -np.ones(2 * n + nq), np.ones(2 * n + nq),
                           verbose=False, eps_abs=1e-6, eps_rel=1e-6, polish=False, max_iter=4000,
                           warm_starting=True)
        self._n = n

    def step(self, q: np.ndarray, pairs: Pairs, rows: np.ndarray, period_s: float,
             lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """The joint step [rad] over ``period_s`` (class doc)."""
        robot, nq = self.robot, self.v_max.size
        q = np.asarray(q, float)
        pin.computeJointJacobians(robot.model, robot.data, q)
        pin.updateFramePlacements(robot.model, robot.data)
        jac = np.array([pin.getFrameJacobian(robot.model, robot.data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
                        for f in robot.chain_ids])                       # (9, 3, 6)
        sp = pairs.s[..., None, None]
        jp = (1.0 - sp) * jac[:-1, None] + sp * jac[1:, None]           # (n, m, 3, 6)
        a_all = np.einsum('nmk,nmkj->nmj', pairs.normal, jp).reshape(-1, nq)
        n = a_all.shape[0]
        if n != self._n:
            self._setup(n)
        bound = np.where(np.isfinite(pairs.v_allow.ravel()), -pairs.v_allow.ravel(), -np.inf)
        lo = np.maximum(-self.v_max, (np.asarray(lower, float) - q) / period_s)
        hi = np.minimum(self.v_max, (np.asarray(upper, float) - q) / period_s)
        # CSC data, column by column: q̇_i over the n pair rows then its bound row; each σ_j twice.
        data = np.concatenate([np.column_stack([a_all.T, np.ones(nq)]).ravel(), np.ones(2 * n)])
        low = np.concatenate([bound, np.zeros(n), lo])
        high = np.concatenate([np.full(n, np.inf), np.where(rows.ravel(), np.inf, 0.0), hi])
        self._solver.update(Ax=data, l=low, u=high)
        res = self._solver.solve(raise_error=False)
        x = res.x
        if x is None or not np.all(np.isfinite(x[:nq])):
            return np.zeros(nq)
        return np.clip(x[:nq], lo, hi) * period_s
