"""Differential inverse kinematics: damped least squares with singularity-robust damping.

One step, from joint positions q [rad] towards a tcp target (p*, R*) with the
planner's feed-forward twist (v*, w*), over dt [s]:

    e   = [p* - p ; log3(R* R^T)]                       (m, rad; world axes)
    xd  = [v*; w*] + sat(K e)                           (m/s, rad/s; sat caps |K e|)
    qd  = J^T (J J^T + lambda^2 I)^-1 xd                (rad/s)
    lambda^2 = lambda_max^2 (1 - (sigma_min / eps)^2)   if sigma_min < eps, else 0

(Nakamura/Chiaverini: no damping - exact tracking - away from singularities,
damping that grows smoothly as the smallest singular value of J goes to 0.)
Position-only mode uses the three linear rows. Then qd is scaled uniformly so
every |qd_i| <= v_max_i (the direction in task space is kept), and a joint that
would cross a position limit is frozen and the step solved again without it.
q_next = q + qd dt.

Why DLS and not a QP (OSQP / pin-pink): the only inequality constraints here are
box bounds on q and qd, which the scaling and freezing above handle exactly for
one step; a 6x6 DLS solve costs a few microseconds, so the IK step fits the 500 Hz
loop with room for the clearance check, without a solver's warm-start and
iteration-count variance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

from .dls_kernel import INFO, Q_NEXT, QD, dls_step
from .kinematics import RobotModel


@dataclass
class IKSettings:
    gain: float = 20.0              # K, 1/s
    max_lin_speed: float = 0.5      # cap of |K e_p|, m/s
    max_ang_speed: float = 2.0      # cap of |K e_R|, rad/s
    eps: float = 0.04               # sigma_min below which damping starts
    lambda_max: float = 0.04        # damping at sigma_min = 0
    position_only: bool = False


@dataclass
class IKStep:
    q: np.ndarray            # next joint positions, rad
    qd: np.ndarray           # joint velocities used, rad/s
    pos_error: float         # |p* - p| before the step, m
    rot_error: float         # |log3(R* R^T)| before the step, rad
    manipulability: float    # sqrt(det(J J^T)) of the rows used
    sigma_min: float         # smallest singular value of the rows used
    damping: float           # lambda used
    limited: bool            # a velocity or position limit was active


def pose_error(p_target, r_target, p, r) -> tuple[np.ndarray, np.ndarray]:
    """(e_p, e_R): position error [m] and rotation error log3(R* R^T) [rad], world axes."""
    return np.asarray(p_target, float) - p, pin.log3(np.asarray(r_target, float) @ r.T)


def _norm(v: np.ndarray) -> float:
    return math.sqrt(float(v @ v))


def _singular_values(j: np.ndarray) -> np.ndarray:
    """Singular values of ``j``, largest first (LAPACK dgesdd without the vectors: the same
    routine as ``np.linalg.svd(j, compute_uv=False)``, a third of its call overhead)."""
    sv, info = _gesdd(j)
    return sv if info == 0 else np.linalg.svd(j, compute_uv=False)


def _solve_spd(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with a x = b for the symmetric positive definite ``a`` (Cholesky, LAPACK dposv);
    LU (``np.linalg.solve``) should round-off leave ``a`` not positive definite."""
    _, x, info = _posv(a, b)
    return x if info == 0 else np.linalg.solve(a, b)


def _gesdd(j: np.ndarray):
    _, sv, _, info = lapack.dgesdd(j, compute_uv=0)
    return sv, info


_posv = lapack.dposv


def _sat(v: np.ndarray, cap: float) -> np.ndarray:
    n = _norm(v)
    return v * (cap / n) if n > cap else v


class DiffIK:
    def __init__(self, robot: RobotModel, settings: IKSettings | None = None):
        self.robot = robot
        self.s = settings or IKSettings()
        self.lower = np.asarray(robot.limits.lower, float)
        self.upper = np.asarray(robot.limits.upper, float)
        self.vmax = np.asarray(robot.limits.velocity, float)
        self._limits = np.array([self.vmax, self.lower, self.upper])   # dls_kernel's VMAX, LOWER, UPPER

    def step(self, q, p_target, r_target=None, dt: float = 0.002, v_ff=None, w_ff=None,
             gain: float | None = None, limit_velocity: bool = True) -> IKStep:
        """One step (module doc): Pinocchio's Jacobian, pose and log3, then the compiled
        :func:`assist_robot.dls_kernel.dls_step`; :meth:`step_reference` is the same in numpy."""
        s = self.s
        q = np.asarray(q, float)
        jac = self.robot.jacobian(q)
        m = self.robot.data.oMf[self.robot.tcp_id]
        position_only = s.position_only or r_target is None
        err, ff = np.zeros(6), np.zeros(6)
        err[:3] = p_target
        err[:3] -= m.translation
        if not position_only:
            err[3:] = pin.log3(np.asarray(r_target, float) @ m.rotation.T)
            if w_ff is not None:
                ff[3:] = w_ff
        if v_ff is not None:
            ff[:3] = v_ff
        params = np.array((dt, s.gain if gain is None else gain, s.max_lin_speed, s.max_ang_speed, s.eps,
                           s.lambda_max, position_only, limit_velocity), float)
        out = np.empty((3, 6))
        dls_step(q, jac, err, ff, params, self._limits, out)
        pos_error, rot_error, manip, sigma_min, damping, limited = out[INFO].tolist()
        return IKStep(out[Q_NEXT], out[QD], pos_error, rot_error, manip, sigma_min, damping, limited != 0.0)

    def step_reference(self, q, p_target, r_target=None, dt: float = 0.002, v_ff=None, w_ff=None,
                       gain: float | None = None, limit_velocity: bool = True) -> IKStep:
        """:meth:`step` in numpy and LAPACK calls (the reference the kernel is tested against)."""
        s = self.s
        q = np.asarray(q, float)
        jac = self.robot.jacobian(q)
        m = self.robot.data.oMf[self.robot.tcp_id]
        p, r = m.translation, m.rotation
        k = s.gain if gain is None else gain
        e_p = np.asarray(p_target, float) - p
        xd_p = _sat(k * e_p, s.max_lin_speed)
        if v_ff is not None:
            xd_p = xd_p + np.asarray(v_ff, float)
        position_only = s.position_only or r_target is None
        if position_only:
            e_r = np.zeros(3)
            j, xd = jac[:3], xd_p
        else:
            e_r = pin.log3(np.asarray(r_target, float) @ r.T)
            xd_r = _sat(k * e_r, s.max_ang_speed)
            if w_ff is not None:
                xd_r = xd_r + np.asarray(w_ff, float)
            j, xd = jac, np.concatenate([xd_p, xd_r])
        sv = _singular_values(j)
        sigma_min = float(sv[-1])
        lam2 = s.lambda_max ** 2 * (1.0 - (sigma_min / s.eps) ** 2) if sigma_min < s.eps else 0.0
        damp = max(lam2, 1e-10)          # floor: frozen joints can drop rank
        free = None                      # every joint free on the first pass
        limited = False
        for _ in range(3):
            jf = j if free is None else j[:, free]
            a = jf @ jf.T
            a.flat[::a.shape[0] + 1] += damp
            if free is None:
                qd = jf.T @ _solve_spd(a, xd)
            else:
                qd = np.zeros(6)
                qd[free] = jf.T @ _solve_spd(a, xd)
            if limit_velocity:
                ratio = float((np.abs(qd) / self.vmax).max())
                if ratio > 1.0:
                    qd /= ratio
                    limited = True
            q_next = q + qd * dt
            out = (q_next < self.lower) | (q_next > self.upper)
            if free is not None:
                out &= free
            if not out.any():
                break
            free = ~out if free is None else free & ~out
            limited = True
        q_next = np.minimum(np.maximum(q + qd * dt, self.lower), self.upper)
        return IKStep(q_next, qd, _norm(e_p), _norm(e_r),
                      float(sv.prod()), sigma_min, math.sqrt(lam2), limited)

    def solve(self, q0, p_target, r_target=None, tol_p: float = 1e-5, tol_r: float = 1e-4,
              max_iter: int = 500) -> tuple[np.ndarray, bool, IKStep]:
        """Iterate :meth:`step` (dt = 1 s, gain 1: Gauss-Newton with damping, no speed
        limit) until |e_p| < tol_p [m] and |e_R| < tol_r [rad]. Returns (q, converged, last)."""
        q = np.asarray(q0, float).copy()
        saved = self.s.max_lin_speed, self.s.max_ang_speed
        self.s.max_lin_speed, self.s.max_ang_speed = 0.2, 0.5   # trust region per iteration
        try:
            last = None
            for _ in range(max_iter):
                last = self.step(q, p_target, r_target, dt=1.0, gain=1.0, limit_velocity=False)
                if last.pos_error < tol_p and last.rot_error < tol_r:
                    return q, True, last
                q = last.q
            return q, False, last
        finally:
            self.s.max_lin_speed, self.s.max_ang_speed = saved
