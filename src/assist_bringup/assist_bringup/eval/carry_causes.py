"""Why a transport or glass trial failed: one cause per failed trial, from a fixed list, and
whether the scene was solvable at all (the carrying tasks' counterpart of :mod:`.causes`).

The causes that excuse the robot are decided from the true scene alone (the partner, the
dropout, the glass, the time limit), never from what the controller did; the others name what
of the run failed, from its metrics. In order (the first that applies is the cause):

Transport (success: placed, and the box-to-hand error never above ``imitation.tolerance_max_m``,
half the box side):

0. ``partner_walks_on_unseen`` — the partner is ``scripted`` (walks on whatever the box does)
   and walks farther than the half side while unseen: hand.speed · dropout length >
   tolerance_max_m. No controller that stops can stay within the half side, and one that
   predicts only guesses the unseen path. Never for a ``coupled`` partner.
1. ``error_in_dropout`` — the error exceeded the half side inside the dropout window
   (``max_error_dropout_m``).
2. ``error_tracking`` — it exceeded the half side outside the dropout (tremor, lag, the resume).
3. ``not_placed`` — the error stayed within the half side but the box was never placed within
   ``imitation.tolerance_final_m`` by the time limit.

Glass (success: arrived within 2 cm of the goal and |θ| never above the spill angle):

0. ``spill_unavoidable`` — the move cannot be made inside the time limit by any controller
   without the steady tilt reaching the spill angle: the time limit is shorter than
   2 √(|x_f| / (g tan θ_s)) (accelerating, then braking, at the spill acceleration,
   :func:`assist_mpc.spill_limits.unavoidable_spill_time`).
1. ``spilled`` — |θ| exceeded the spill angle.
2. ``not_arrived`` — no spill, but the glass did not settle within 2 cm of the goal by the time
   limit.

``solvable``: not excused by cause 0, for every trial, failed or not.
"""
from __future__ import annotations

import math
from typing import Any

CAUSES: dict[str, tuple[str, ...]] = {
    'transport': ('partner_walks_on_unseen', 'error_in_dropout', 'error_tracking', 'not_placed'),
    'glass': ('spill_unavoidable', 'spilled', 'not_arrived'),
}
TASKS = tuple(CAUSES)
#: Columns these causes add to the eval's table.
COLUMNS = ('solvable', 'cause')
#: [m] the transport distribution's box half side (``imitation.tolerance_max_m``), for the
#: summary's share of trials whose error stayed within it.
TRANSPORT_HALF_SIDE_M = 0.1


def dropout_length_s(p) -> float:
    """[s] the transport scene's dropout (0 without one)."""
    h = p.hand
    return h.dropout_samples / h.sample_rate_hz if h.dropout_samples else 0.0


def excused(task: str, p) -> str:
    """Cause 0 of the module doc, or '' (the scene leaves the robot a chance)."""
    if task == 'transport':
        if p.hand.partner.model == 'scripted' and p.hand.speed * dropout_length_s(p) > p.imitation.tolerance_max_m:
            return 'partner_walks_on_unseen'
        return ''
    if task == 'glass':
        from assist_mpc.cart_pendulum import CartPendulum
        from assist_mpc.spill_limits import unavoidable_spill_time
        model = CartPendulum.from_params(p)
        if unavoidable_spill_time(model, p.reference.x_final_m) > p.time_limit_s:
            return 'spill_unavoidable'
        return ''
    raise ValueError(f'no carrying causes for task {task!r}')


def _over(v: Any, limit: float) -> bool:
    return v is not None and isinstance(v, (int, float)) and math.isfinite(v) and v > limit


def cause(task: str, p, m: dict[str, Any]) -> dict[str, Any]:
    """{'solvable': bool, 'cause': str ('' for a success)} from the scene ``p`` and the
    trial's metrics ``m`` (the sim's, after :func:`assist_common.results.finalize`)."""
    why = excused(task, p)
    out = {'solvable': why == '', 'cause': ''}
    if m.get('success'):
        return out
    if why:
        out['cause'] = why
    elif task == 'transport':
        tol = p.imitation.tolerance_max_m
        if _over(m.get('max_error_dropout_m'), tol):
            out['cause'] = 'error_in_dropout'
        elif _over(m.get('max_error_outside_dropout_m'), tol) or _over(m.get('max_error_m'), tol):
            out['cause'] = 'error_tracking'
        else:
            out['cause'] = 'not_placed'
    else:
        out['cause'] = 'spilled' if m.get('spilled') else 'not_arrived'
    return out
