"""Constant-velocity Kalman filter on the hand (thesis §2.1.4, eqs. 2.6-2.14), on filterpy.

State x = [p; v] (p in m, v in m/s, world frame). Between two times separated by
dt [s] (the *measured* time between samples, not a constant):

    A(dt) = [[I, dt I], [0, I]]                          (eq. 2.7)
    x⁻ = A x,   P⁻ = A P Aᵀ + Q(dt),  Q(dt) = q I · dt / q_ref_dt   (eqs. 2.10-2.11)

Q = q·I is the thesis's per-step process covariance for the step q_ref_dt (0.1 s);
it grows linearly with dt, so a 30 Hz camera and a 10 Hz one see the same process.
Measurement z = H x + n with H = I (position and velocity, eq. 2.17) or H = [I 0]
(position only, what a camera gives), R = r·I:

    S = H P⁻ Hᵀ + R,  K = P⁻ Hᵀ S⁻¹,  x = x⁻ + K (z − H x⁻)  (eqs. 2.12-2.13)
    P = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ                  (Joseph form of eq. 2.14)

``predict_to(t)`` gives x̂(t | samples so far) without touching the state, so a
controller can query at its own rate (eq. 2.16 during a dropout).

Robustness (bad input never reaches the state):
- non-finite values or stamps, stamps not after the last accepted one, stamps in
  the future of ``now``: rejected and counted (``rejected[reason]``);
- gating: d = sqrt(yᵀ S⁻¹ y) > ``gate_sigma`` → rejected as an outlier ('gated'),
  except when r = 0 (measurements declared exact, there is nothing to gate on);
  ``max_consecutive_rejections`` gated samples in a row restart the track there;
- P is symmetrised after every step and must pass a Cholesky test; if it does not
  or has a Cholesky pivot below ``min_var`` (e.g. Q = R = 0 drives P to 0, so S
  would be singular) its eigenvalues are floored at ``min_var`` ('repaired'); a non-finite P resets the track ('reset').
  With Q = R = 0 the floor makes K → I: the measurement is trusted exactly, the
  R → 0 limit, and prediction carries the last velocity through a dropout.
- status at a time t: 'init' (no sample yet), 'tracking', 'predicting' (no sample
  for more than 1.5 typical sample intervals), 'lost' (none for ``lost_after_s``;
  the next accepted sample restarts the track from P0).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from filterpy.kalman import KalmanFilter

log = logging.getLogger(__name__)

STATUSES = ('init', 'tracking', 'predicting', 'lost')
REJECT_REASONS = ('nonfinite', 'out_of_order', 'future', 'gated')


@dataclass(frozen=True)
class Estimate:
    """The hand at time ``t`` [s]: position [m], velocity [m/s], 6x6 covariance of [p; v]."""

    t: float
    position: np.ndarray
    velocity: np.ndarray
    covariance: np.ndarray
    status: str
    age_s: float          # time since the last accepted sample, s (inf before the first)


@dataclass(frozen=True)
class Outcome:
    accepted: bool
    reason: str = ''      # one of REJECT_REASONS when rejected; 'init'/'reinit' on a (re)start
    mahalanobis: float = float('nan')


@dataclass
class Counters:
    accepted: int = 0
    rejected: dict[str, int] = field(default_factory=lambda: {r: 0 for r in REJECT_REASONS})
    repaired: int = 0
    resets: int = 0
    restarts: int = 0

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())


class HandKalman:
    """Constant-velocity Kalman tracker of one point (see module doc)."""

    def __init__(self, q: float, r: float, p0: float = 1.0, measure: str = 'position_velocity',
                 gate_sigma: float = 5.0, lost_after_s: float = 2.0, q_ref_dt_s: float = 0.1,
                 max_consecutive_rejections: int = 5, min_var: float = 1e-12):
        for name, v in (('q', q), ('r', r), ('p0', p0), ('min_var', min_var)):
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f'{name} must be finite and >= 0, got {v}')
        for name, v in (('gate_sigma', gate_sigma), ('lost_after_s', lost_after_s), ('q_ref_dt_s', q_ref_dt_s)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f'{name} must be finite and > 0, got {v}')
        if measure not in ('position_velocity', 'position'):
            raise ValueError(f"measure must be 'position_velocity' or 'position', got {measure!r}")
        if int(max_consecutive_rejections) < 1:
            raise ValueError('max_consecutive_rejections must be >= 1')
        self.q, self.r, self.p0 = float(q), float(r), float(p0)
        self.measure = measure
        self.gate_sigma, self.lost_after_s, self.q_ref_dt = float(gate_sigma), float(lost_after_s), float(q_ref_dt_s)
        self.max_consecutive = int(max_consecutive_rejections)
        self.min_var = float(min_var)
        dim_z = 6 if measure == 'position_velocity' else 3
        self.kf = KalmanFilter(dim_x=6, dim_z=dim_z)          # state [p; v], eq. 2.6
        self.kf.H = np.eye(dim_z, 6)                          # H = I (eq. 2.17) or [I 0]
        self.kf.R = self.r * np.eye(dim_z)                    # R = r·I; r = 0 is eq. 2.19
        self.kf.F = np.eye(6)
        self._Q1 = np.eye(6) * (self.q / self.q_ref_dt)     # Q per second; q = 0 is eq. 2.18
        self.t_state: float | None = None                    # time of the posterior
        self.t_accept: float | None = None                   # last accepted sample
        self.interval: float | None = None                   # running mean sample interval
        self.consecutive_rejections = 0
        self.counters = Counters()
        self._warned: set[str] = set()

    @classmethod
    def from_params(cls, kf) -> 'HandKalman':
        """From :class:`assist_common.params.transport.KalmanParams`."""
        return cls(kf.q, kf.r, kf.p0, kf.measure, kf.gate_sigma, kf.lost_after_s, kf.q_ref_dt_s,
                   kf.max_consecutive_rejections)

    # -- model -------------------------------------------------------------------
    def _set_step(self, dt: float) -> None:
        F = self.kf.F
        F[0, 3] = F[1, 4] = F[2, 5] = dt                    # A of eq. 2.7
        self.kf.Q = self._Q1 * dt                           # Q_k of eq. 2.11

    @property
    def initialised(self) -> bool:
        return self.t_state is not None

    def _start(self, t: float, z: np.ndarray) -> None:
        x = np.zeros(6)
        x[:len(z)] = z                                      # x̂_0|0 = z_0, eq. 2.8
        self.kf.x = x.reshape(6, 1)
        self.kf.P = self.p0 * np.eye(6)                     # P_0|0, eq. 2.9 (p0 = 1: eq. 2.20)
        self._repair()
        self.t_state = self.t_accept = t
        self.consecutive_rejections = 0

    def _warn(self, kind: str, msg: str) -> None:
        if kind not in self._warned:
            self._warned.add(kind)
            log.warning(msg)

    def _repair(self) -> None:
        """Keep P symmetric positive definite: symmetrise, floor eigenvalues, or reset."""
        P = self.kf.P
        P = 0.5 * (P + P.T)
        if not np.all(np.isfinite(P)):
            self.counters.resets += 1
            self._warn('reset', 'hand_kalman: covariance not finite; reset to P0')
            P = max(self.p0, self.min_var) * np.eye(6)
        else:
            try:
                # a Cholesky pivot L_ii² bounds the smallest eigenvalue from above:
                # small pivots mean P is (nearly) singular and S would be too
                healthy = float(np.min(np.diag(np.linalg.cholesky(P)))) ** 2 >= self.min_var
            except np.linalg.LinAlgError:
                healthy = False
            if not healthy:
                w, V = np.linalg.eigh(P)
                P = (V * np.maximum(w, self.min_var)) @ V.T
                P = 0.5 * (P + P.T)
                self.counters.repaired += 1
                self._warn('repair', 'hand_kalman: covariance not positive definite '
                           f'(min eigenvalue {w.min():.3g}); eigenvalues floored at {self.min_var:g}')
        self.kf.P = P

    # -- measurements --------------------------------------------------------------
    def update(self, t: float, position, velocity=None, now: float | None = None,
               future_tolerance_s: float = 0.05) -> Outcome:
        """Fuse the sample taken at ``t`` [s]. ``velocity`` is required when H = I and
        ignored otherwise. ``now`` (same clock), if given, rejects future stamps."""
        try:
            p = np.asarray(position, float).reshape(3)
            z = p if self.measure == 'position' else np.concatenate([p, np.asarray(velocity, float).reshape(3)])
        except (TypeError, ValueError):
            return self._reject('nonfinite')
        if not (math.isfinite(t) and np.all(np.isfinite(z))):
            return self._reject('nonfinite')
        if now is not None and t > now + future_tolerance_s:
            return self._reject('future')
        if self.t_state is not None and t <= self.t_accept:
            return self._reject('out_of_order')
        if self.t_state is None or self.status(t) == 'lost':
            restart = self.t_state is not None
            self._start(t, z)
            self.counters.accepted += 1
            if restart:
                self.counters.restarts += 1
            return Outcome(True, 'reinit' if restart else 'init')
        dt = t - self.t_state
        # gate against the prediction, before anything is changed
        x_pred, P_pred = self._prediction(dt)
        H = self.kf.H
        y = z - (H @ x_pred).ravel()
        S = H @ P_pred @ H.T + self.kf.R
        try:
            d = float(math.sqrt(max(y @ np.linalg.solve(S, y), 0.0)))
        except np.linalg.LinAlgError:
            d = float('inf')
        if self.r > 0 and d > self.gate_sigma:
            self.consecutive_rejections += 1
            if self.consecutive_rejections >= self.max_consecutive:
                self._warn('restart', f'hand_kalman: {self.consecutive_rejections} samples in a row '
                           'failed the gate; track restarted at the measurement')
                self._start(t, z)
                self.counters.restarts += 1
                self.counters.accepted += 1
                self._note_interval(dt)
                return Outcome(True, 'reinit', d)
            return self._reject('gated', d)
        self._set_step(dt)
        self.kf.predict()                   # eq. 2.10, eq. 2.11
        self._repair()
        self.kf.update(z)                   # eq. 2.12, eq. 2.13, eq. 2.14 (Joseph form)
        self._repair()
        self.consecutive_rejections = 0
        self._note_interval(t - self.t_accept)
        self.t_state = self.t_accept = t
        self.counters.accepted += 1
        return Outcome(True, '', d)

    def _note_interval(self, dt: float) -> None:
        self.interval = dt if self.interval is None else 0.9 * self.interval + 0.1 * dt

    def _reject(self, reason: str, d: float = float('nan')) -> Outcome:
        self.counters.rejected[reason] += 1
        return Outcome(False, reason, d)

    # -- queries -----------------------------------------------------------------
    def _prediction(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        self._set_step(max(dt, 0.0))
        x, P = self.kf.get_prediction()
        return x, P

    def status(self, t: float) -> str:
        if self.t_accept is None:
            return 'init'
        age = t - self.t_accept
        if age > self.lost_after_s:
            return 'lost'
        if self.interval is not None and age > 1.5 * self.interval:
            return 'predicting'
        return 'tracking'

    def predict_to(self, t: float) -> Estimate:
        """x̂(t) from the samples so far (queries before the last sample return the posterior):
        x̂_k|k of eq. 2.15 at a sample, the prediction x̂_k|k-1 of eq. 2.16 between/without samples.
        Raises RuntimeError before the first sample."""
        if self.t_state is None:
            raise RuntimeError('hand_kalman: no sample yet')
        x, P = self._prediction(t - self.t_state)
        x = x.ravel()
        P = 0.5 * (P + P.T)
        return Estimate(t, x[:3].copy(), x[3:].copy(), P, self.status(t), t - self.t_accept)

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Posterior (x, P) at ``t_state`` (copies)."""
        return self.kf.x.ravel().copy(), self.kf.P.copy()
