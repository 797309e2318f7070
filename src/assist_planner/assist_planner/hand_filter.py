"""A measured hand through a constant-velocity Kalman filter (no ROS), on filterpy: the
feeding planner's ``planner.hand_filter: kalman``.

State x = [p; v] (m, m/s). Between samples Δt [s] apart (their stamps):

    F = [[I, Δt I], [0, I]],   Q = q [[Δt³/3 I, Δt²/2 I], [Δt²/2 I, Δt I]]

(the discretised white-noise acceleration model; q [m²/s³] is the acceleration's spectral
density: a hand whose acceleration changes by ~a over T has q ≈ a² T).

Measurement: position and the measured twist, z = x + n, or the position alone when no
fresh twist came with it (H = [I 0]); R = r I. The filter gives the posterior at the newest
sample's stamp (:meth:`estimate`); prediction from there to the tick time stays with the
planner's obstacle prediction (C + v τ), so a filtered and an unfiltered hand are predicted
alike. A sample not after the newest one is ignored; a gap over ``max_gap_s`` (the planner's
input timeout: the guard held meanwhile) restarts the filter at the sample, as does the
first one (P0 = diag(r, r, r, 1, 1, 1) without a twist: the velocity unknown).

Error bound: for white noise of std σ on positions and twists (r = σ²) the steady-state
position error is below σ; against the hand's motion the constant-velocity model lags by
about its acceleration times a time constant that shrinks as q grows, which is why q is a
parameter.
"""
from __future__ import annotations

import math

import numpy as np
from filterpy.kalman import KalmanFilter

from .vec3 import Vec

_H_POS = np.hstack([np.eye(3), np.zeros((3, 3))])


class HandFilter:
    __slots__ = ('q', 'r', 'max_gap_s', 'kf', 'stamp')

    def __init__(self, q: float, r: float, max_gap_s: float):
        for name, v in (('q', q), ('r', r)):
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f'{name} must be finite and >= 0, got {v}')
        if not (math.isfinite(max_gap_s) and max_gap_s > 0.0):
            raise ValueError(f'max_gap_s must be finite and > 0, got {max_gap_s}')
        self.q, self.r, self.max_gap_s = float(q), max(float(r), 1e-12), float(max_gap_s)
        self.kf = KalmanFilter(dim_x=6, dim_z=6)
        self.kf.H = np.eye(6)
        self.kf.R = self.r * np.eye(6)
        self.stamp: float | None = None

    def _start(self, stamp: float, p: Vec, v: Vec | None) -> None:
        self.kf.x = np.array([*p, *(v if v is not None else (0.0, 0.0, 0.0))], float).reshape(6, 1)
        self.kf.P = np.diag([self.r] * 3 + ([self.r] * 3 if v is not None else [1.0] * 3))
        self.stamp = stamp

    def update(self, stamp: float, p: Vec, v: Vec | None) -> None:
        """Fuse the sample taken at ``stamp`` [s]: position ``p`` [m], twist ``v`` [m/s] or None."""
        if self.stamp is not None and stamp <= self.stamp:
            return
        if self.stamp is None or stamp - self.stamp > self.max_gap_s:
            self._start(stamp, p, v)
            return
        dt = stamp - self.stamp
        F = np.eye(6)
        F[0, 3] = F[1, 4] = F[2, 5] = dt
        self.kf.predict(F=F, Q=self.q * np.kron([[dt ** 3 / 3.0, dt ** 2 / 2.0], [dt ** 2 / 2.0, dt]], np.eye(3)))
        if v is None:
            self.kf.update(np.array(p, float).reshape(3, 1), R=self.r * np.eye(3), H=_H_POS)
        else:
            self.kf.update(np.array([*p, *v], float))
        self.stamp = stamp

    def estimate(self) -> tuple[float, Vec, Vec]:
        """(stamp [s], position [m], velocity [m/s]) at the newest sample. RuntimeError before one."""
        if self.stamp is None:
            raise RuntimeError('hand_filter: no sample yet')
        x = self.kf.x.ravel()
        return self.stamp, (float(x[0]), float(x[1]), float(x[2])), (float(x[3]), float(x[4]), float(x[5]))
