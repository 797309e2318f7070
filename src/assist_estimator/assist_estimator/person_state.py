"""The measured person's state: every tracked point filtered with its velocity, and its
prediction to a tick time (no ROS). The one model of the person's motion that the
planners (feeding hands, the dressing arm axis) and ik_node (the whole-arm clearance)
use, in the nodes and in `assist sim` / `assist eval` alike.

Model, per coordinate of every point (a white-noise-acceleration, constant-velocity
Kalman filter; SI units, world frame): state x = [p, v] (m, m/s),

    x⁻ = F x,  F = [[1, Δt], [0, 1]],    P⁻ = F P Fᵀ + Q(Δt),
    Q(Δt) = q [[Δt³/3, Δt²/2], [Δt²/2, Δt]]          (q = ``accel_psd`` [m²/s³])

Δt [s] is the time between the stamps of successive samples. A sample z of the position
(R = σ², σ = ``noise_std_m``), optionally with a measured velocity (R_v = σ_v²):

    S = H P⁻ Hᵀ + R,  K = P⁻ Hᵀ S⁻¹,  x = x⁻ + K (z − H x⁻),  P = (I − K H) P⁻

The three coordinates of a point have the same F, Q, H and R and start from the same
P₀ = diag(σ², v₀²), so they share one 2 × 2 covariance and one gain: the filter runs as
(n, 3) arrays of positions and velocities with one P per point, (n, 2, 2), exact and cheap
(filterpy's ``KalmanFilter`` carries one state vector). Q is written out here rather than
taken from filterpy's ``Q_continuous_white_noise`` (a test checks they agree): importing
filterpy costs 1.4 s (its ``stats`` module pulls in scipy.stats), and every planner and
ik_node imports this module, so a node started 2 s before the task would miss its start.

A limb (the dressing arm axis A, B, C, D) moves as a chain hinged at a root point (the
shoulder D): a rotation with angular acceleration ω̇ accelerates a point at distance r
from the root by ω̇ r, so point i gets q_i = q · max((r_i / r_max)², w_root), r_i measured on
the first sample (a limb's lengths do not change), w_root = ``root_psd_fraction`` for the
root itself (it moves too, with the torso, but slowly). With one q for every point the
root would inherit the tip's process noise, and its velocity noise times the prediction
horizon would move the shoulder by millimetres with every sample. w_root = 0.001 (the
dressing's q_root = 10⁻⁴ m²/s³: a seated person's shoulder drifts by millimetres per second,
its velocity changing by about 1 cm/s over a second): at 0.01 the shoulder's estimate wandered
±3 mm per coordinate at 5 mm noise and ended the ring short of the true shoulder; 0.001 and
0.0001 gave the same `assist eval` success on 300 scenes, the larger is kept.
A limb that keeps its shape (``rigid_limb``, the default: the dressing arm while the person
holds the elbow) moves its points with one angular velocity ω about the root, v_i = v_root +
ω × r_i, r_i = p_i − p_root. After every sample the track fits that ω to the points' filtered
velocities by weighted least squares (weights 1/σ_v,i², the posterior variances):

    ω = A⁺ Σ_i w_i (r_i × (v_i − v_root)),   A = Σ_i w_i (|r_i|² I − r_i r_iᵀ),

and the consumers see v_i = v_root + ω × r_i, of per-coordinate variance
(|r_i|² tr A⁺ − r_iᵀ A⁺ r_i) / 3 + σ²_v,root (at most the point's own): the noise that no rotation
explains (along each radius, and each point's own) is gone. At the second sample of a young track,
the difference of two noisy samples, this is where most of the velocity noise is. The fit stands
only while it explains the velocities: when the residual Σ_i w_i |v_i − v_root − ω × r_i|² exceeds
the 99.9 % quantile of χ² with 3 (n − 1) − rank A degrees of freedom (an elbow that bends, a hand
that turns), each point keeps its own velocity. The filter itself runs on the points' own
estimates; the fit is a view of them.
The first sample (and the first after ``lost_after_s`` without one) starts the track at the
measurement with zero velocity and the prior std v₀ = ``initial_speed_std_mps`` (default
``max_speed_mps``) per coordinate; in a hinged part point i starts with
v₀ · max(r_i / r_max, √w_root), as a rotation's angular speed moves it. v₀ is the speed a
point is expected to have when the track starts: with the plausibility bound (2 m/s) the
second sample's velocity is nearly the difference of the two raw samples (√2 σ / Δt per
coordinate: 0.28 m/s for σ = 4.5 mm at 44 Hz), which the prediction and a feed-forward
then act on; a prior of the speeds the task's person has shrinks that first estimate
towards rest until more samples agree.

Prediction to a time t ≥ t_k (the newest sample's stamp): p(t) = p + v τ with
τ = min(max(t − t_k, 0), ``max_horizon_s``) — an older track holds the consumer anyway, so no
prediction reaches further. Every point's estimated speed is bounded by ``max_speed_mps``
(the plausibility bound of the inputs: a noisy pair never extrapolates faster than a person
moves).

Error bounds. At steady state the gain is set by the ratio λ = q Δt³ / σ² alone; at the
scenes' rates (10–60 Hz) and σ ≤ 5 mm, q = 1 m²/s³ leaves a position error of about
0.5–0.7 σ and a velocity error of ≈ 0.1 m/s at σ = 5 mm, 30 Hz (against σ√2 / Δt = 0.21 m/s
for the difference of two raw samples), and a lag behind a point accelerating at a [m/s²]
of order a Δt² / λ^½ (≈ 1 mm for the dressing arm's 0.6 m/s² at 30 Hz). Raising q follows
fast changes sooner and passes more noise; the value is chosen from `assist eval` curves.

Samples with the same stamp as the newest are fused at Δt = 0 (a second look at the same
instant); a stamp older than the newest is refused (``update`` returns False): the input
guard in front refuses those already.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from assist_common.clamp import elapsed


@dataclass(frozen=True)
class TrackConfig:
    """Parameters of a :class:`PointTrack` (see the module doc)."""

    noise_std_m: float = 0.005       # σ of a measured position coordinate [m]
    accel_psd: float = 1.0           # q, spectral density of the acceleration [m²/s³]
    max_speed_mps: float = 2.0       # plausible speed of a person's point [m/s]
    max_horizon_s: float = 0.5       # prediction never reaches further ahead [s]
    lost_after_s: float = 0.5        # no sample for this long: the next one restarts [s]
    velocity_std_mps: float = 0.005  # σ_v of a measured velocity [m/s] (0: exact, floored at 1e-5)
    root_psd_fraction: float = 0.001  # w_root: the root's share of q in a hinged part
    initial_speed_std_mps: float | None = None   # v₀ of a starting track [m/s]; None: max_speed_mps
    rigid_limb: bool = True          # a hinged part's velocities as the rotation about its root that fits them

    def __post_init__(self) -> None:
        for name in ('noise_std_m', 'accel_psd', 'velocity_std_mps', 'root_psd_fraction'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f'{name} must be finite and >= 0, got {v}')
        v0 = self.initial_speed_std_mps
        if v0 is not None and not (math.isfinite(v0) and v0 > 0.0):
            raise ValueError(f'initial_speed_std_mps must be finite and > 0, got {v0}')
        for name in ('max_speed_mps', 'max_horizon_s', 'lost_after_s'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f'{name} must be finite and > 0, got {v}')


def white_noise_q(dt: float) -> np.ndarray:
    """Q₁(Δt) = [[Δt³/3, Δt²/2], [Δt²/2, Δt]]: the process covariance of one coordinate over Δt
    [s] for a unit acceleration spectral density (multiply by q [m²/s³])."""
    return np.array([[dt ** 3 / 3.0, dt ** 2 / 2.0], [dt ** 2 / 2.0, dt]])


def horizon(stamp: float | None, now: float, max_horizon_s: float) -> float:
    """τ = min(max(now − stamp, 0), max_horizon_s) [s] (:func:`assist_common.clamp.elapsed`);
    0 without a stamp, and for a stamp ahead of ``now`` (clock skew within the input guard's
    tolerance predicts nothing)."""
    return 0.0 if stamp is None else elapsed(now, stamp, max_horizon_s)


#: Smallest variance used for R [m², (m/s)²]: σ = 0 means "exact", the R → 0 limit.
_MIN_VAR = 1e-10


def chi2_999(dof: int) -> float:
    """The 99.9 % quantile of χ² with ``dof`` degrees of freedom, by Wilson and Hilferty's
    cube approximation k (1 − 2/(9k) + z √(2/(9k)))³, z = 3.0902 (at most 3 % above the exact
    value, 1 % from 6 degrees of freedom up; scipy is not imported here, see the module doc)."""
    k = float(dof)
    c = 2.0 / (9.0 * k)
    return k * (1.0 - c + 3.0902 * math.sqrt(c)) ** 3


class PointTrack:
    """n points filtered together (one sample carries all of them: a hand, or the four
    arm-axis points A, B, C, D of one camera frame); ``root``: the index of the point the
    part is hinged at (None: every point gets q)."""

    __slots__ = ('cfg', 'n', 'root', 'p', 'v', 'P', 'q', 'stamp', '_r', '_rv', 'samples', '_vv', '_vvar', 'rigid')

    def __init__(self, n_points: int, config: TrackConfig, root: int | None = None):
        if int(n_points) < 1:
            raise ValueError(f'n_points must be >= 1, got {n_points}')
        if root is not None and not 0 <= int(root) < int(n_points):
            raise ValueError(f'root must index one of the {n_points} points, got {root}')
        self.cfg, self.n, self.root = config, int(n_points), root
        self._r = max(config.noise_std_m ** 2, _MIN_VAR)
        self._rv = max(config.velocity_std_mps ** 2, _MIN_VAR)
        self.p: np.ndarray | None = None      # (n, 3) [m] posterior at ``stamp``
        self.v: np.ndarray | None = None      # (n, 3) [m/s]
        self.P = np.zeros((self.n, 2, 2))     # per point, shared by its coordinates: (p, v)
        self.q = np.full(self.n, config.accel_psd)   # [m²/s³] per point
        self.stamp: float | None = None       # [s] of the newest fused sample
        self.samples = 0                      # fused since the (re)start
        self._vv: np.ndarray | None = None    # (n, 3) [m/s] the velocities the consumers see
        self._vvar = np.zeros(self.n)         # (n,) [(m/s)²] their per-coordinate variance
        self.rigid = False                    # the newest fit of a rigid limb stands

    @property
    def started(self) -> bool:
        return self.stamp is not None

    def reset(self) -> None:
        self.p = self.v = self.stamp = self._vv = None
        self.samples = 0
        self.rigid = False

    def _view(self) -> None:
        """The velocities the consumers see and their variances (module doc: rigid limb)."""
        var = np.maximum(self.P[:, 1, 1], 0.0)
        self._vv, self._vvar, self.rigid = self.v, var, False
        k = self.root
        if k is None or not self.cfg.rigid_limb or self.n < 2:
            return
        r = self.p - self.p[k]
        dv = self.v - self.v[k]
        w = 1.0 / np.maximum(var, _MIN_VAR)
        w[k] = 0.0
        rr = np.einsum('ij,ij->i', r, r)
        A = float(w @ rr) * np.eye(3) - (r * w[:, None]).T @ r
        lam, U = np.linalg.eigh(A)               # A⁺ and rank A from one decomposition
        keep = lam > 1e-9 * max(float(lam[-1]), 1e-300)
        Ai = (U[:, keep] / lam[keep]) @ U[:, keep].T
        rank = int(keep.sum())
        omega = Ai @ (w @ np.cross(r, dv))
        fit = np.cross(omega, r)
        e = dv - fit
        dof = 3 * (self.n - 1) - rank
        if dof > 0 and float(w @ np.einsum('ij,ij->i', e, e)) > chi2_999(dof):
            return
        vvar = (rr * np.trace(Ai) - np.einsum('ij,jk,ik->i', r, Ai, r)) / 3.0 + var[k]
        self._vv = self.v[k] + fit
        self._vvar = np.minimum(np.maximum(vvar, 0.0), var)
        self.rigid = True

    def _start(self, stamp: float, z: np.ndarray, zv: np.ndarray | None) -> None:
        self.p = z.copy()
        self.v = np.zeros_like(z) if zv is None else self._bounded(zv.copy())
        c = self.cfg
        v0 = (c.max_speed_mps if c.initial_speed_std_mps is None else c.initial_speed_std_mps) ** 2
        self.P = np.broadcast_to(np.diag([self._r, v0 if zv is None else self._rv]), (self.n, 2, 2)).copy()
        if self.root is not None:
            r = np.linalg.norm(z - z[self.root], axis=1)
            w = np.maximum((r / r.max()) ** 2 if r.max() > 0.0 else np.zeros(self.n), c.root_psd_fraction)
            self.q = c.accel_psd * w
            if zv is None:
                self.P[:, 1, 1] = v0 * w
        self.stamp, self.samples = float(stamp), 1
        self._view()

    def _bounded(self, v: np.ndarray) -> np.ndarray:
        speed = np.sqrt(np.einsum('ij,ij->i', v, v))[:, None]
        return v * np.minimum(1.0, self.cfg.max_speed_mps / np.maximum(speed, 1e-12))

    def update(self, stamp: float, points, velocity=None) -> bool:
        """Fuse the sample taken at ``stamp`` [s]: positions (n, 3) [m], optionally their
        measured velocities (n, 3) [m/s]. False (nothing changed) for a stamp before the
        newest, a wrong shape or non-finite numbers."""
        z = np.asarray(points, float).reshape(-1, 3)
        zv = None if velocity is None else np.asarray(velocity, float).reshape(-1, 3)
        if z.shape[0] != self.n or (zv is not None and zv.shape != z.shape):
            return False
        if not (math.isfinite(stamp) and np.all(np.isfinite(z)) and (zv is None or np.all(np.isfinite(zv)))):
            return False
        if self.stamp is None or stamp - self.stamp > self.cfg.lost_after_s:
            self._start(stamp, z, zv)
            return True
        dt = stamp - self.stamp
        if dt < 0.0:
            return False
        Pm, pm, vm = self._predicted(dt)
        if zv is None:                                    # H = [1 0]: K = P⁻[:, 0] / S
            k = Pm[:, :, 0] / (Pm[:, 0, 0] + self._r)[:, None]          # (n, 2)
            y = z - pm
            self.p = pm + k[:, :1] * y
            self.v = vm + k[:, 1:] * y
            KH = np.zeros((self.n, 2, 2))
            KH[:, :, 0] = k
        else:                                             # H = I
            K = Pm @ np.linalg.inv(Pm + np.diag([self._r, self._rv]))   # (n, 2, 2)
            y, yv = z - pm, zv - vm
            self.p = pm + K[:, 0, :1] * y + K[:, 0, 1:] * yv
            self.v = vm + K[:, 1, :1] * y + K[:, 1, 1:] * yv
            KH = K
        self._posterior(KH, Pm, stamp)
        return True

    def update_velocity(self, stamp: float, velocity) -> bool:
        """Fuse a measured velocity (n, 3) [m/s] taken at ``stamp`` (a twist that came apart
        from its position, H = [0 1], R = σ_v²). False before the first position sample, for a
        stamp before the newest, a wrong shape or non-finite numbers."""
        zv = np.asarray(velocity, float).reshape(-1, 3)
        if self.stamp is None or zv.shape[0] != self.n or not (math.isfinite(stamp) and np.all(np.isfinite(zv))):
            return False
        dt = stamp - self.stamp
        if dt < 0.0 or dt > self.cfg.lost_after_s:
            return False
        Pm, pm, vm = self._predicted(dt)
        k = Pm[:, :, 1] / (Pm[:, 1, 1] + self._rv)[:, None]               # K = P⁻[:, 1] / S
        y = zv - vm
        self.p = pm + k[:, :1] * y
        self.v = vm + k[:, 1:] * y
        KH = np.zeros((self.n, 2, 2))
        KH[:, :, 1] = k
        self._posterior(KH, Pm, stamp)
        return True

    def _predicted(self, dt: float):
        """(P⁻, p⁻, v⁻) after dt [s]: P⁻ = F P Fᵀ + q_i Q₁(Δt) for every point i at once."""
        F = np.array([[1.0, dt], [0.0, 1.0]])
        Q1 = white_noise_q(dt)
        return F @ self.P @ F.T + self.q[:, None, None] * Q1, self.p + self.v * dt, self.v

    def _posterior(self, KH: np.ndarray, Pm: np.ndarray, stamp: float) -> None:
        P = (np.eye(2) - KH) @ Pm
        self.P = 0.5 * (P + np.swapaxes(P, 1, 2))
        self.v = self._bounded(self.v)
        self.stamp = float(stamp)
        self.samples += 1
        self._view()

    def horizon(self, now: float) -> float:
        """τ = min(max(now − stamp, 0), max_horizon_s) [s] (0 before any sample)."""
        return horizon(self.stamp, now, self.cfg.max_horizon_s)

    def at(self, now: float) -> tuple[np.ndarray, np.ndarray] | None:
        """(positions (n, 3) [m], velocities (n, 3) [m/s]) predicted to ``now`` [s]; None
        before the first sample."""
        if self.stamp is None:
            return None
        tau = self.horizon(now)
        return (self.p + self._vv * tau if tau else self.p), self._vv

    @property
    def velocity(self) -> np.ndarray | None:
        """(n, 3) [m/s] the velocities as :meth:`at` gives them (None before a sample)."""
        return self._vv

    @property
    def position_std_m(self) -> np.ndarray:
        """Posterior standard deviation of one coordinate of each point (n,) [m]."""
        return np.sqrt(np.maximum(self.P[:, 0, 0], 0.0))

    @property
    def velocity_std_mps(self) -> np.ndarray:
        """Standard deviation of one velocity coordinate of each point (n,) [m/s], as the
        consumers see the velocities (:meth:`at`; a rigid limb's fit, module doc)."""
        return np.sqrt(self._vvar)

    def position_std_at(self, now: float) -> np.ndarray:
        """Standard deviation (n,) [m] of one coordinate of each point predicted to ``now``:
        √(P_pp + 2τ P_pv + τ² P_vv) (the process noise over τ left out: the bound of the
        estimate's own error, not of the motion to come)."""
        tau = self.horizon(now)
        P = self.P
        vvar = self._vvar                  # the velocity's as seen; P_pv scaled with its std
        pv = P[:, 0, 1] * np.sqrt(vvar / np.maximum(P[:, 1, 1], _MIN_VAR))
        return np.sqrt(np.maximum(P[:, 0, 0] + 2.0 * tau * pv + tau * tau * vvar, 0.0))


class RawTrack:
    """The thesis's view, for comparison: the newest sample as is, with its measured
    velocity when one came (else none); the same interface as :class:`PointTrack`."""

    __slots__ = ('n', 'p', 'v', 'stamp', 'max_horizon_s', 'position_std_m')

    def __init__(self, n_points: int, max_horizon_s: float, noise_std_m: float = 0.0):
        self.n, self.max_horizon_s = int(n_points), float(max_horizon_s)
        self.position_std_m = np.full(self.n, float(noise_std_m))   # [m] a raw sample's own noise
        self.p = self.v = self.stamp = None

    def position_std_at(self, now: float) -> np.ndarray:
        return self.position_std_m

    @property
    def velocity(self) -> np.ndarray | None:
        """(n, 3) [m/s] the newest sample's measured velocity (None: none)."""
        return self.v

    @property
    def velocity_std_mps(self) -> np.ndarray:
        return np.zeros(self.n)      # a measured velocity, or none: taken as it is

    @property
    def started(self) -> bool:
        return self.stamp is not None

    def reset(self) -> None:
        self.p = self.v = self.stamp = None

    def update(self, stamp: float, points, velocity=None) -> bool:
        z = np.asarray(points, float).reshape(-1, 3)
        if z.shape[0] != self.n or not (math.isfinite(stamp) and np.all(np.isfinite(z))):
            return False
        if self.stamp is not None and stamp < self.stamp:
            return False
        self.p, self.stamp = z.copy(), float(stamp)
        self.v = None if velocity is None else np.asarray(velocity, float).reshape(-1, 3).copy()
        return True

    def set_velocity(self, velocity) -> None:
        """The velocity (n, 3) [m/s] the newest sample moves with (None: none), e.g. a fresh
        twist that came after its position."""
        self.v = None if velocity is None else np.asarray(velocity, float).reshape(-1, 3).copy()

    def horizon(self, now: float) -> float:
        return horizon(self.stamp, now, self.max_horizon_s)

    def at(self, now: float):
        if self.stamp is None:
            return None
        v = np.zeros_like(self.p) if self.v is None else self.v
        tau = self.horizon(now)
        return (self.p + v * tau if tau else self.p), v


class PersonState:
    """Named parts of the person, each a :class:`PointTrack` of its points: ``parts`` maps
    a name to its point count (a hand: 1), or to (count, root index) for a hinged part (the
    arm axis: (4, 3), hinged at the shoulder D). ``filtered=False`` keeps each part's newest sample as is (the thesis's
    view: :class:`RawTrack`, with the measured velocity when the part has one);
    ``predict=False`` gives every part where it was measured (τ = 0), with its velocity."""

    def __init__(self, parts: dict[str, int], config: TrackConfig, filtered: bool = True,
                 predict: bool = True):
        self.cfg, self.filtered, self.predict = config, bool(filtered), bool(predict)
        self.tracks = {}
        for name, spec in parts.items():
            n, root = spec if isinstance(spec, tuple) else (spec, None)
            self.tracks[name] = (PointTrack(n, config, root) if filtered
                                 else RawTrack(n, config.max_horizon_s, config.noise_std_m))

    def update(self, name: str, stamp: float, points, velocity=None) -> bool:
        """Fuse a sample of part ``name`` (unknown parts: False)."""
        tr = self.tracks.get(name)
        return tr is not None and tr.update(stamp, points, velocity)

    def stamp(self, name: str) -> float | None:
        tr = self.tracks.get(name)
        return None if tr is None else tr.stamp

    def at(self, name: str, now: float):
        """(positions (n, 3), velocities (n, 3)) of part ``name`` predicted to ``now``; None
        before its first sample."""
        tr = self.tracks.get(name)
        if tr is None:
            return None
        return tr.at(now if self.predict or tr.stamp is None else tr.stamp)

    def position_std_m(self, name: str, now: float | None = None) -> np.ndarray:
        """Standard deviation (n,) [m] of one coordinate of each point of part ``name`` as
        estimated (predicted to ``now`` when given and prediction is on)."""
        tr = self.tracks[name]
        return tr.position_std_at(now) if now is not None and self.predict else tr.position_std_m

    def velocity_std_mps(self, name: str) -> np.ndarray:
        """Standard deviation (n,) [m/s] of one velocity coordinate of each point of ``name``."""
        return self.tracks[name].velocity_std_mps

    def reset(self) -> None:
        for tr in self.tracks.values():
            tr.reset()
