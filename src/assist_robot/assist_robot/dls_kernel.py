"""The damped-least-squares step of :class:`assist_robot.diff_ik.DiffIK`, compiled (numba).

Given the tcp Jacobian J (6 x 6, [v; w] rows, world axes) and the pose error (e_p [m],
e_R = log3(R* R^T) [rad]) at q, one step as :meth:`DiffIK.step_reference` takes it:

    xd  = [v*; w*] + sat(K e)                         (m/s, rad/s; sat caps |K e_p|, |K e_R|)
    qd  = J^T (J J^T + lambda^2 I)^-1 xd             (rad/s; the three linear rows when
                                                       position only)
    lambda^2 = lambda_max^2 (1 - (sigma_min / eps)^2) if sigma_min < eps, else 0
    qd scaled uniformly to |qd_i| <= v_max_i; a joint that would cross a position limit
    frozen (its column dropped, the step solved again; at most three passes);
    q_next = clip(q + qd dt, lower, upper)

Pinocchio computes J, the tcp pose and log3 before the call; everything after it is here,
one compiled call instead of some thirty numpy and LAPACK calls on 3- and 6-vectors (about
70 us on this machine, twice that in a 500 Hz tick that starts with cold caches). The
singular values come from numpy's SVD (LAPACK gesdd, as the reference), the solve from LU
(the reference: Cholesky), so the two agree to round-off (``test/test_dls_kernel.py``).
Compiled when the module is imported (from numba's cache in a later process: about 0.1 s).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

#: the kernel's ``params``: dt [s], gain K [1/s], the caps of |K e_p| [m/s] and |K e_R| [rad/s],
#: eps, lambda_max, position only (0/1), limit the joint speeds (0/1)
DT, GAIN, MAX_LIN, MAX_ANG, EPS, LAMBDA_MAX, POSITION_ONLY, LIMIT_VELOCITY = range(8)
#: the rows of ``limits``: v_max [rad/s], lower, upper [rad]; of ``out``: q_next [rad], qd [rad/s],
#: and the scalars below
VMAX, LOWER, UPPER = range(3)
Q_NEXT, QD, INFO = range(3)
#: order of the scalars in ``out[INFO]``
POS_ERROR, ROT_ERROR, MANIPULABILITY, SIGMA_MIN, DAMPING, LIMITED = range(6)

_SIGNATURE = 'void(f8[:], f8[:, :], f8[:], f8[:], f8[:], f8[:, :], f8[:, :])'


@njit(cache=True, nogil=True)
def _sat(e, i0, gain, cap):  # pragma: no cover - compiled
    """gain, reduced so that |gain e[i0:i0+3]| <= cap."""
    n = gain * math.sqrt(e[i0] * e[i0] + e[i0 + 1] * e[i0 + 1] + e[i0 + 2] * e[i0 + 2])
    return gain * cap / n if n > cap else gain


@njit(_SIGNATURE, cache=True, nogil=True)
def dls_step(q, jac, err, ff, params, limits, out):  # pragma: no cover - compiled
    """One step: ``err`` = [e_p, e_R] (6), ``ff`` = [v*, w*] (6, zeros for none), ``params``
    and ``limits`` as above; the result into ``out`` (3, 6)."""
    position_only = params[POSITION_ONLY] != 0.0
    dt = params[DT]
    rows = 3 if position_only else 6
    xd = np.empty(rows)
    kp = _sat(err, 0, params[GAIN], params[MAX_LIN])
    for i in range(3):
        xd[i] = kp * err[i] + ff[i]
    if not position_only:
        kr = _sat(err, 3, params[GAIN], params[MAX_ANG])
        for i in range(3, 6):
            xd[i] = kr * err[i] + ff[i]
    j = np.ascontiguousarray(jac[:rows, :])
    sv = np.linalg.svd(j)[1]
    sigma_min = sv[-1]
    eps, lam = params[EPS], params[LAMBDA_MAX]
    lam2 = lam * lam * (1.0 - (sigma_min / eps) ** 2) if sigma_min < eps else 0.0
    damp = max(lam2, 1e-10)          # floor: frozen joints can drop rank
    free = np.ones(6, np.bool_)
    limited = False
    qd = out[QD]
    for _ in range(3):
        idx = np.flatnonzero(free)
        jf = np.ascontiguousarray(j[:, idx])
        a = jf @ jf.T
        for i in range(rows):
            a[i, i] += damp
        x = np.linalg.solve(a, xd)
        qd[:] = 0.0
        qd[idx] = jf.T @ x
        if params[LIMIT_VELOCITY] != 0.0:
            ratio = 0.0
            for i in range(6):
                ratio = max(ratio, abs(qd[i]) / limits[VMAX, i])
            if ratio > 1.0:
                qd /= ratio
                limited = True
        crossed = False
        for i in range(6):
            qn = q[i] + qd[i] * dt
            if free[i] and (qn < limits[LOWER, i] or qn > limits[UPPER, i]):
                free[i] = False
                crossed = True
        if not crossed:
            break
        limited = True
    for i in range(6):
        out[Q_NEXT, i] = min(max(q[i] + qd[i] * dt, limits[LOWER, i]), limits[UPPER, i])
    info = out[INFO]
    info[POS_ERROR] = math.sqrt(err[0] ** 2 + err[1] ** 2 + err[2] ** 2)
    info[ROT_ERROR] = math.sqrt(err[3] ** 2 + err[4] ** 2 + err[5] ** 2)
    info[MANIPULABILITY] = np.prod(sv)
    info[SIGMA_MIN] = sigma_min
    info[DAMPING] = math.sqrt(lam2)
    info[LIMITED] = 1.0 if limited else 0.0
