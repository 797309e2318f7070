"""A recorded human_sim stream replayed into hand_tracker + feeding_planner reproduces the
recorded planner output (issue 7, "replaying into the graph").

1. Record: in one domain human_sim (``moving_hand_f1``), hand_tracker and feeding_planner
   (``planner.use_tracker:=true``, right hand from /assist/hand_estimate) run the whole task
   while the recorder writes /assist/start, /human/measured/*, /assist/hand_estimate and
   /assist/ee_target.
2. Replay: in a fresh domain hand_tracker and feeding_planner run with ``use_sim_time:=true``;
   the player publishes the bag's /assist/start and /human/measured/* with ``/clock`` (bag
   receive time), so the replayed nodes see the recorded stamps as fresh, their timers tick
   on bag time, and task time = /clock − stamp of the replayed /assist/start.
3. Compare /assist/ee_target of both runs over task time (stamp − /assist/start stamp; the
   replayed target linearly interpolated at the recorded stamps).

Tolerance (``TOL_M``). Both runs see the same measured samples with the same stamps; what
differs is *when* each tick happens relative to them. The planner integrates
x ← x + u·Δt at 100 Hz with Δt = measured time since the last tick and |u| ≤ γ_max, so a
phase difference of up to one tick moves the target by at most γ_max·Δt = 0.1 m/s · 0.01 s
= 1 mm; late ticks on a loaded machine (Δt up to ``max_step_s``) add a few mm of integration
error in either run; the tracker predicts the hand to each tick's time, so the hand seen by
the planner differs by (hand speed ≤ 0.1 m/s) × (sample/tick phase ≤ 33 ms) ≲ 3 mm, and the
field's sensitivity to the hand position scales that into u over the task. Measured on this
machine (2 cores, other tests running): max |Δ target| ~ see docs/bags.md. The bound is 1 cm,
i.e. ~10× the one-tick figure with margin for a loaded machine, while a replay that is broken
(held inputs, wrong time base, missing samples, offsets of one measurement period in
the start) moves the target by more: the planner moves at up to γ_max, so a start shifted by
0.1 s alone is ~1 cm. Completion times must agree within 3 %.
"""
from __future__ import annotations

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped

from assist_bringup.bag import decoded_messages
from assist_bringup.ros_msgs import to_seconds
from assist_bringup.testing import Listener, NodeProcess, isolated_domain

SCENARIO = 'moving_hand_f1'
COMMON = {'scenario': SCENARIO, 'planner.use_tracker': True}
PARTS = ('head', 'right_hand', 'left_hand')
MEASURED = [f'/human/measured/{p}/{k}' for p in PARTS for k in ('pose', 'twist')]
HUMAN = ['/assist/start'] + MEASURED          # what a recording of a real person would hold
RECORDED = HUMAN + ['/assist/hand_estimate', '/assist/ee_target']
TOL_M = 0.01               # max |replayed − recorded target| (m), see the module docstring
TIME_TOL = 0.03            # relative difference of completion times
TASK_TIMEOUT_S = 60.0      # generous: a loaded 2-core machine


def _wait_log(node: NodeProcess, text: str, timeout: float = 30.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if text in node.log_path.read_text(errors='replace'):
            return True
        if not node.alive():
            return False
        time.sleep(0.1)
    return False


def _final_status(lis: Listener, name: str = 'feeding_planner') -> dict | None:
    for _, msg in reversed(lis.snapshot('/diagnostics')):
        for st in msg.status:
            if st.name == name:
                vals = {kv.key: kv.value for kv in st.values}
                if vals.get('state') in ('done', 'failed'):
                    return vals
    return None


def _wait_finished(lis: Listener, timeout: float) -> dict | None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        vals = _final_status(lis)
        if vals is not None:
            return vals
        time.sleep(0.2)
    return None


def _logs(*nodes: NodeProcess) -> str:
    return '\n'.join(f'--- {n.name}\n{n.log_tail(15)}' for n in nodes)


def _record(did: int, bag) -> dict:
    with Listener({'/diagnostics': DiagnosticArray}) as lis:
        rec = NodeProcess('assist_bringup', 'recorder', {'bag_dir': str(bag), 'topics': ' '.join(RECORDED),
                                                         'discovery_period_s': 0.1}, domain_id=did)
        try:
            assert _wait_log(rec, 'recording'), rec.log_tail()
            with NodeProcess('assist_estimator', 'hand_tracker', COMMON, domain_id=did) as tr, \
                    NodeProcess('assist_planner', 'feeding_planner', COMMON, domain_id=did) as pl:
                assert _wait_log(tr, 'tracking') and _wait_log(pl, 'feeding/'), _logs(tr, pl)
                with NodeProcess('human_sim', 'human_sim', {**COMMON, 'start_delay_s': 3.0},
                                 domain_id=did) as hs:
                    vals = _wait_finished(lis, TASK_TIMEOUT_S)
                    assert vals is not None, _logs(hs, tr, pl, rec)
                    time.sleep(2.0)  # the bag runs on past `done`, so the replay can finish too
        finally:
            rc = rec.stop(timeout=20)
        assert rc == 0, rec.log_tail()
    return vals


def _replay(did: int, bag) -> tuple[dict, list]:
    from nav_msgs.msg import Odometry
    with Listener({'/diagnostics': DiagnosticArray, '/assist/ee_target': PoseStamped, '/assist/hand_estimate': Odometry}) as lis:
        sim = {**COMMON, 'use_sim_time': True}
        with NodeProcess('assist_estimator', 'hand_tracker', sim, domain_id=did) as tr, \
                NodeProcess('assist_planner', 'feeding_planner', sim, domain_id=did) as pl:
            assert _wait_log(tr, 'tracking') and _wait_log(pl, 'feeding/'), _logs(tr, pl)
            with NodeProcess('assist_bringup', 'player', {'bag_path': str(bag), 'topics': ' '.join(HUMAN),
                                                          'clock': True, 'delay_s': 2.0}, domain_id=did) as pb:
                vals = _wait_finished(lis, TASK_TIMEOUT_S)
                assert vals is not None, _logs(pb, tr, pl)
        import pickle, os
        diag = [(r, m) for r, m in lis.snapshot('/diagnostics')]
        pickle.dump({'diag': [[(st.name, st.message, {kv.key: kv.value for kv in st.values}) for st in m.status] for _, m in diag],
                     'he': [(to_seconds(m.header.stamp), m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z) for _, m in lis.snapshot('/assist/hand_estimate')],
                     'bag': str(bag)}, open('/tmp/replay_dbg.pkl', 'wb'))
        os.system(f'cp -r {bag} /tmp/replay_dbg_bag; cp {pl.log_path} /tmp/replay_dbg_pl.log; cp {tr.log_path} /tmp/replay_dbg_tr.log')
        return vals, lis.snapshot('/assist/ee_target')


def _track(msgs, t0: float) -> tuple[np.ndarray, np.ndarray]:
    """(task time, position) of targets, sorted by stamp, duplicates of a stamp dropped."""
    rows = {}
    for m in msgs:
        p = m.pose.position
        rows.setdefault(to_seconds(m.header.stamp) - t0, (p.x, p.y, p.z))
    t = np.array(sorted(rows))
    return t, np.array([rows[k] for k in t])


def test_replayed_human_stream_reproduces_planner_output(tmp_path):
    bag = tmp_path / 'feeding_run'
    with isolated_domain() as did:
        rec_vals = _record(did, bag)
    assert rec_vals['state'] == 'done', rec_vals
    with isolated_domain() as did:
        rep_vals, rep_msgs = _replay(did, bag)
    assert rep_vals['state'] == 'done', rep_vals

    t_rec, t_rep = float(rec_vals['completion_time_s']), float(rep_vals['completion_time_s'])
    assert abs(t_rep - t_rec) <= TIME_TOL * t_rec, (t_rec, t_rep)

    recorded = decoded_messages(bag, ['/assist/start', '/assist/ee_target'])
    t0 = to_seconds(recorded['/assist/start'][0][1].stamp)
    ta, xa = _track([m for _, m in recorded['/assist/ee_target']], t0)
    tb, xb = _track([m for _, m in rep_msgs], t0)
    end = min(t_rec, t_rep)
    keep = (ta >= max(0.0, tb[0])) & (ta <= min(end, tb[-1]))
    assert keep.sum() > 0.8 * end * 100 * 0.5, (keep.sum(), end)  # most ticks of the task compared
    xb_at = np.column_stack([np.interp(ta[keep], tb, xb[:, i]) for i in range(3)])
    err = np.linalg.norm(xb_at - xa[keep], axis=1)
    moved = np.linalg.norm(xa[keep][-1] - xa[keep][0])
    print(f'max |Δ target| {err.max() * 1000:.2f} mm at t = {ta[keep][err.argmax()]:.2f} s '
          f'(mean {err.mean() * 1000:.2f} mm, path {moved:.3f} m); completion {t_rec:.3f} s vs {t_rep:.3f} s')
    np.savez('/tmp/replay_dbg.npz', ta=ta, xa=xa, tb=tb, xb=xb)
    assert moved > 0.1  # the planner really went somewhere
    assert err.max() <= TOL_M, (err.max(), ta[keep][err.argmax()])
