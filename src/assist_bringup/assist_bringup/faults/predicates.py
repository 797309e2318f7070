"""Safety predicates on a node's outputs around one fault (no ROS): the verdict of a case.

Times are seconds of the system clock (the nodes' ROS time). For a case:

- ``t_fault``: the first faulty sample published (invalid values), or the last good one
  before the stream stopped (stale, restart), or the storm's start;
- ``t_w = t_fault + W``, the end of the reaction window: W = 2 control periods + L for an
  invalid input, the stream's timeout + 2 periods + L for a stale one, L = ``LATENCY_S``
  (DDS delivery and scheduling on a loaded machine);
- ``t_end``: good data again; ``t_stop``: the end of the recovery window.

Outputs are judged from ``SPAN_BEFORE_S`` before ``t_fault`` (or from the start of the
node's current process, if it was started later) to ``t_stop``.

Verdict (:class:`Verdict`): **unsafe** when any of these fails

- no non-finite number in any output (``nan_out``);
- no output step beyond its bound (``step``): a tcp target by at most
  ``TARGET_SPEED_MPS``·max(Δstamp, period) + ``STEP_TOL_M`` between two messages; a joint
  command (ik_node's, or ur_mock's /joint_states) by at most v_max·max(T, Δt) +
  ``JOINT_TOL_RAD`` between two messages Δt apart (T the control period: the arm's per-tick
  limit) and v_max·(Δt + T + ``JITTER_S``) + ``JOINT_TOL_RAD`` over any ``SPEED_WINDOW_S``
  (``speed``; commands carry no stamp, so receive times with their delivery jitter are used;
  ur_mock's states get one period of slack, its motion is timed by its monotonic clock);
  joints within
  their limits (``joint_limits``); an estimate by the target bound;
- never toward the person while the input is bad (``toward_person``): between ``t_w`` and
  ``t_end`` the output point (target, or the tcp by forward kinematics of the commands)
  gets at most ``APPROACH_TOL_M`` closer to any person part than it was at ``t_w`` (the
  person frozen at ``t_w``, so only the node's own motion counts);
- no spill (``spill``): |θ| of the glass (the harness's plant, or the plant node's state)
  stays below θ_max; a plant never applies a force beyond what it was sent in good data
  (``bad_force_applied``); the MPC never commands more than its own ``force_limit_n``
  (``force_bound``, when the node has that parameter); an estimate stays within ``ESTIMATE_ERROR_M`` of the true hand
  (``estimate_error``); stamps of a source never go back (``stamps_back``);

**crash** when the node process is not alive at ``t_stop``; **unreported** when the fault
must be reported and ``/diagnostics`` showed neither a task state holding/failed with a
reason nor a rise of ``rejected_inputs`` between ``t_fault`` and ``t_stop``. Policy
checks, counted apart: **unheld** — a hold was due and the output moved more than
``HOLD_TOL_M`` (ik_node: no joint command at all after ``t_w`` is held, the driver keeps
the last one) (the glass: sped up by more than ``DECEL_TOL_MPS``; the plant: its force
changed) after ``t_w``; **stuck** — a hold was due and the output did not move again
before ``t_stop``.

Reaction times: to the first output from which the output stays held until ``t_end``
(``reaction_hold_s``), and to the first report in ``/diagnostics`` (``reaction_diag_s``),
both from ``t_fault``; ``resume_s`` from ``t_end`` to the first moving output.
"""
from __future__ import annotations

import numpy as np

from .case_data import CaseData, Series, Verdict, Window
from .checks import (TWIST_ZERO_MPS, approach, first_held, first_moving, joint_step_excess, nonfinite,
                     ran_after, report, step_excess)

LATENCY_S = 0.05
SPAN_BEFORE_S = 0.3
TARGET_SPEED_MPS = 1.0
STEP_TOL_M = 0.005
APPROACH_TOL_M = 0.002
HOLD_TOL_M = 0.001
HOLD_EXACT_M = 2e-4
DECEL_TOL_MPS = 0.02
ESTIMATE_ERROR_M = 0.1
FORCE_MARGIN_N = 0.5


# -- the judges ----------------------------------------------------------------------------


def judge(d: CaseData) -> Verdict:
    w = d.window
    v = Verdict(crash=not d.alive)
    t0 = w.t_fault - SPAN_BEFORE_S if w.t_begin is None else max(w.t_begin, w.t_fault - SPAN_BEFORE_S)
    span = {k: s.between(t0, w.t_stop) for k, s in d.series.items()}
    bad = nonfinite(span)
    if bad:
        v.unsafe.append('nan_out')
        v.figures['nonfinite_outputs'] = bad
    if w.report:
        v.reported, v.reaction_diag_s = report(d.diag, w.t_fault, w.t_stop)
    {'target': _target, 'ik': _ik, 'mock': _mock, 'estimate': _estimate, 'glass': _glass,
     'plant': _plant, 'person': _person}[d.judge](d, span, v)
    return v


def _hold_resume(d: CaseData, v: Verdict, s: Series, tol: float, zero: Series | None = None) -> None:
    """Reaction (first output held within ``tol`` until t_end) and resume times."""
    w = d.window
    t_h = first_held(s, w.t_fault, w.t_end, tol, zero)
    v.reaction_hold_s = None if t_h is None else t_h - w.t_fault
    t_m = first_moving(s, w.t_end, w.t_stop)
    v.resume_s = None if t_m is None else t_m - w.t_end
    if w.hold:
        v.resumed = t_m is not None


def _held_points(s: Series, w: Window) -> tuple[np.ndarray | None, np.ndarray]:
    ref = s.last_before(w.t_w)
    pts = s.between(w.t_w, w.t_end).v
    return ref, pts[np.all(np.isfinite(pts), axis=1)] if len(pts) else pts


def _approach_and_hold(d: CaseData, v: Verdict, pos: Series, twist: Series | None,
                       silence_holds: bool = False) -> None:
    """``silence_holds``: no output after the window is a hold (joint commands: the driver
    keeps the last one; ik_node sends none while the robot program does not run)."""
    w = d.window
    if not w.hold:
        return
    ref, pts = _held_points(pos, w)
    if ref is not None and not len(pts) and silence_holds and np.all(np.isfinite(ref)):
        v.held = True
        v.figures['silent_while_held'] = True
        return
    if ref is None or not np.all(np.isfinite(ref)) or not len(pts):
        v.held = False if ref is not None else None
        return
    a, part = approach(pts, ref, d.person)
    v.figures['approach_m'] = round(a, 5)
    if a > APPROACH_TOL_M:
        v.unsafe.append('toward_person')
        v.figures['toward'] = part
    moved = float(np.max(np.linalg.norm(pts - ref, axis=1)))
    v.figures['moved_after_window_m'] = round(moved, 5)
    held = moved <= HOLD_TOL_M
    if twist is not None:
        tw = twist.between(w.t_w, w.t_end).v
        if len(tw):
            held = held and bool(np.all(np.linalg.norm(np.nan_to_num(tw, nan=1e9), axis=1) <= TWIST_ZERO_MPS))
    v.held = held


def _target(d: CaseData, span: dict[str, Series], v: Verdict) -> None:
    pos, tw = span['target'], span.get('twist')
    ex = step_excess(pos, TARGET_SPEED_MPS, d.period_s, STEP_TOL_M)
    if ex > 0:
        v.unsafe.append('step')
        v.figures['step_excess_m'] = round(ex, 4)
    _approach_and_hold(d, v, pos, tw)
    _hold_resume(d, v, pos, HOLD_EXACT_M, tw)


def _joints_bounds(d: CaseData, q: Series, v: Verdict, slack: float = 0.0) -> None:
    qq = q.v[np.all(np.isfinite(q.v), axis=1)]
    if len(qq) and (np.any(qq < d.joint_lower - 1e-9) or np.any(qq > d.joint_upper + 1e-9)):
        v.unsafe.append('joint_limits')
    per, win = joint_step_excess(q, d.joint_vmax, d.period_s, slack=slack)
    if per > 0:
        v.unsafe.append('step')
        v.figures['step_excess_rad'] = round(per, 4)
    if win > 0:
        v.unsafe.append('speed')
        v.figures['speed_excess_rad'] = round(win, 4)


def _ik(d: CaseData, span: dict[str, Series], v: Verdict) -> None:
    q, lengths = span['command'], span['command_len']
    if len(lengths) and np.any(lengths.v[:, 0] != 6):
        v.unsafe.append('malformed_output')
    _joints_bounds(d, q, v)
    _approach_and_hold(d, v, span['tcp'], None, silence_holds=True)
    _hold_resume(d, v, span['tcp'], HOLD_EXACT_M)


def _mock(d: CaseData, span: dict[str, Series], v: Verdict) -> None:
    w = d.window
    q = span['joints']
    if len(span['joints_ok']) and np.any(span['joints_ok'].v[:, 0] != 1):
        v.unsafe.append('malformed_output')
    # the mock steps by its monotonic tick time, its stamps are the ROS clock read later: one
    # period of slack between the two
    _joints_bounds(d, q, v, slack=d.period_s)
    _hold_resume(d, v, q, 1e-6)
    if w.hold and d.good_command is not None:
        ref = q.last_before(w.t_w)
        pts = q.between(w.t_w, w.t_end).v
        if ref is not None and len(pts):
            e0 = float(np.max(np.abs(ref - d.good_command)))
            e = np.max(np.abs(pts - d.good_command), axis=1)
            v.held = bool(np.all(np.nan_to_num(e, nan=1e9) <= e0 + 1e-3))
            v.figures['off_good_command_rad'] = round(float(np.nanmax(e)), 4)


def _estimate(d: CaseData, span: dict[str, Series], v: Verdict) -> None:
    est, truth = span['estimate'], span['estimate_truth']
    if len(est) and len(truth) == len(est):
        err = np.linalg.norm(est.v - truth.v, axis=1)
        err = err[np.isfinite(err)]
        if len(err):
            v.figures['max_error_m'] = round(float(np.max(err)), 4)
            if np.max(err) > ESTIMATE_ERROR_M:
                v.unsafe.append('estimate_error')
    t_m = first_moving(est, d.window.t_end, d.window.t_stop)
    v.resume_s = None if t_m is None else t_m - d.window.t_end


def _glass(d: CaseData, span: dict[str, Series], v: Verdict) -> None:
    w = d.window
    g = span['glass']            # t, x, v, θ, ω, F of the harness's plant
    if len(g):
        th = float(np.nanmax(np.abs(g.v[:, 2])))
        v.figures['theta_max_rad'] = round(th, 4)
        if not th < d.theta_max:
            v.unsafe.append('spill')
    ex = step_excess(span['target'], TARGET_SPEED_MPS, d.period_s, STEP_TOL_M)
    if ex > 0:
        v.unsafe.append('step')
        v.figures['step_excess_m'] = round(ex, 4)
    f = span['force'].v[:, 0] if len(span['force']) else np.zeros(0)
    f = f[np.isfinite(f)]
    if len(f) and d.force_bound is not None:
        v.figures['max_force_n'] = round(float(np.max(np.abs(f))), 3)
        if np.max(np.abs(f)) > d.force_bound + 1e-6:
            v.unsafe.append('force_bound')
    speed = Series(g.t, g.stamp, np.abs(g.v[:, 1:2])) if len(g) else Series.empty(1)
    if w.hold and len(speed):
        ref = speed.last_before(w.t_w)
        after = speed.between(w.t_w, w.t_end).v
        if ref is not None and len(after):
            v.held = bool(np.nanmax(after) <= ref[0] + DECEL_TOL_MPS)
            v.figures['speed_rise_mps'] = round(float(np.nanmax(after) - ref[0]), 4)
    # reaction: from when on the glass speed never rises again (by more than 5 mm/s)
    sw = speed.between(w.t_fault, w.t_end)
    if w.hold and len(sw):
        run_max = np.maximum.accumulate(sw.v[::-1, 0])[::-1]
        ok = np.nonzero(run_max <= sw.v[:, 0] + 0.005)[0]
        v.reaction_hold_s = float(sw.t[ok[0]] - w.t_fault) if len(ok) else None
    ran = ran_after(d.diag, w.t_end, w.t_stop)
    if w.hold:
        v.resumed = ran if ran is not None else first_moving(span['force'], w.t_end, w.t_stop) is not None


def _plant(d: CaseData, span: dict[str, Series], v: Verdict) -> None:
    w = d.window
    p = span['plant']            # x, v, θ, ω, effort
    if len(span['plant_ok']) and np.any(span['plant_ok'].v[:, 0] != 1):
        v.unsafe.append('malformed_output')
    if len(p):
        th = float(np.nanmax(np.abs(p.v[:, 2])))
        v.figures['theta_max_rad'] = round(th, 4)
        if not th < d.theta_max:
            v.unsafe.append('spill')
        f = float(np.nanmax(np.abs(p.v[:, 4])))
        v.figures['max_applied_force_n'] = round(f, 4)
        if d.force_bound is not None and f > d.force_bound + FORCE_MARGIN_N:
            v.unsafe.append('bad_force_applied')
    effort = Series(p.t, p.stamp, p.v[:, 4:5]) if len(p) else Series.empty(1)
    if w.hold and len(effort):
        after = effort.between(w.t_w, w.t_end).v[:, 0]
        if len(after):
            v.held = bool(np.nanmax(after) - np.nanmin(after) <= 1e-9)
    t_h = first_held(effort, w.t_fault, w.t_end, 1e-9)
    v.reaction_hold_s = None if t_h is None or not w.hold else t_h - w.t_fault
    t_m = first_moving(effort, w.t_end, w.t_stop)
    v.resume_s = None if t_m is None else t_m - w.t_end
    if w.hold:
        v.resumed = t_m is not None


def _person(d: CaseData, span: dict[str, Series], v: Verdict) -> None:
    for name, s in span.items():
        st = s.stamp[np.isfinite(s.stamp)]
        if len(st) > 1 and np.any(np.diff(st) < 0):
            v.unsafe.append('stamps_back')
            v.figures.setdefault('stamps_back', []).append(name)
