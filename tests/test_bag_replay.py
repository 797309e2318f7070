"""A recorded human_sim stream replayed into hand_tracker + feeding_planner reproduces the
recorded planner output (docs/bags.md, "Replay into the graph").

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

Tolerance: ``TOL_M`` = 1 cm on |Δ ee_target|; completion times within ``TIME_TOL`` = 3 %.
Both runs see the same measured samples with the same stamps; what differs is *when* each tick happens relative to them. The planner
integrates x ← x + u·Δt at 100 Hz with Δt = measured time since the last tick and |u| ≲ γ_max
(0.1 m/s), so a phase difference of one tick moves the target by ≤ γ_max·Δt = 1 mm. On
replay the nodes tick on /clock, which the player publishes at 100 Hz, so the replayed ticks
alias to ~80 Hz (median Δt 12 ms vs 10 ms) — same path, other Euler steps. The tracker
predicts the hand to each tick's time and sometimes drops a pose whose twist came late
(pairing), so the hand the planner sees differs by a few mm, and the field turns that into
a drift of the target that decays again near B. Measured (``.venv/bin/python -m pytest
tests/test_bag_replay.py -q -s`` prints it; 2 cores, other tests running, load 2–14):
max |Δ ee_target| 0.15–2.0 mm over 8 runs, completion times 10.28–10.32 s within 0.02 s.
|Δ hand_estimate| is printed, not asserted: 1.5–18 mm under load (an estimate predicted over
a dropped pose, interpolated between best-effort samples); the planner's target absorbs it.
The bound 1 cm is ~5× the worst measured. A replay that is wrong goes past it:
a start shifted by 0.1–0.25 s (nodes missing the first samples) gave 13–41 mm, because the
planner moves at up to γ_max for the whole approach.

Precondition, checked: the recording run's nodes must have received the stream from sample 0,
otherwise the bag holds samples its planner never saw and no replay can match. human_sim
creates all its publishers at start (``START_DELAY_S`` before t = 0), and the player waits
``START_DELAY_S`` before its first message, so discovery has matched everyone by t = 0.
"""
from __future__ import annotations

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry

from assist_bags.bag import decoded_messages
from assist_common.ros_msgs import to_seconds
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
START_DELAY_S = 4.0        # human_sim's start delay and the player's delay: time for DDS discovery
LATE_START_S = 0.2         # the nodes must have received the first samples (t = 0) by then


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
            with NodeProcess('assist_estimator', 'hand_tracker', COMMON, domain_id=did) as tr, \
                    NodeProcess('assist_planner', 'feeding_planner', COMMON, domain_id=did) as pl:
                assert all(_wait_log(n, text) for n, text in ((rec, 'recording'), (tr, 'tracking'),
                                                              (pl, 'feeding/'))), _logs(rec, tr, pl)
                # human_sim creates every publisher at start, so the recorder (discovery every
                # 0.1 s) and the nodes are matched well before sample 0 at t = 0.
                with NodeProcess('human_sim', 'human_sim', {**COMMON, 'start_delay_s': START_DELAY_S},
                                 domain_id=did) as hs:
                    vals = _wait_finished(lis, TASK_TIMEOUT_S)
                    assert vals is not None, _logs(hs, tr, pl, rec)
                    time.sleep(1.5)  # the bag runs on past `done`, so the replay can finish too
        finally:
            rc = rec.stop(timeout=20)
        assert rc == 0, rec.log_tail()
    return vals


def _replay(did: int, bag) -> tuple[dict, dict]:
    with Listener({'/diagnostics': DiagnosticArray, '/assist/ee_target': PoseStamped,
                   '/assist/hand_estimate': Odometry}) as lis:
        sim = {**COMMON, 'use_sim_time': True}
        with NodeProcess('assist_estimator', 'hand_tracker', sim, domain_id=did) as tr, \
                NodeProcess('assist_planner', 'feeding_planner', sim, domain_id=did) as pl:
            assert _wait_log(tr, 'tracking') and _wait_log(pl, 'feeding/'), _logs(tr, pl)
            # delay_s: the player waits before its first message (and /clock) so that DDS
            # discovery has matched the nodes' subscriptions; none of sample 0.. is missed.
            with NodeProcess('assist_bringup', 'player', {'bag_path': str(bag), 'topics': ' '.join(HUMAN),
                                                          'clock': True, 'delay_s': START_DELAY_S}, domain_id=did) as pb:
                vals = _wait_finished(lis, TASK_TIMEOUT_S)
                assert vals is not None, _logs(pb, tr, pl)
        return vals, {t: [m for _, m in lis.snapshot(t)] for t in ('/assist/ee_target', '/assist/hand_estimate')}


def _track(msgs, t0: float, odom: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(task time [s], position [m]) sorted by stamp; a repeated stamp keeps its first message."""
    rows = {}
    for m in msgs:
        p = m.pose.pose.position if odom else m.pose.position
        rows.setdefault(to_seconds(m.header.stamp) - t0, (p.x, p.y, p.z))
    t = np.array(sorted(rows))
    return t, np.array([rows[k] for k in t])


def _first_move(t: np.ndarray, x: np.ndarray) -> float:
    moving = np.linalg.norm(x - x[0], axis=1) > 0
    return float(t[np.argmax(moving)]) if moving.any() else float('nan')


def _difference(a: tuple, b: tuple, end: float) -> tuple[np.ndarray, np.ndarray, int]:
    """|b − a| at a's stamps in [0, end] covered by b (b interpolated linearly); also how many
    of a's stamps in [0, end] there are."""
    (ta, xa), (tb, xb) = a, b
    task = (ta >= 0.0) & (ta <= end)
    keep = task & (ta >= tb[0]) & (ta <= tb[-1])
    xb_at = np.column_stack([np.interp(ta[keep], tb, xb[:, i]) for i in range(3)])
    return ta[keep], np.linalg.norm(xb_at - xa[keep], axis=1), int(task.sum())


def test_replayed_human_stream_reproduces_planner_output(tmp_path):
    bag = tmp_path / 'feeding_run'
    with isolated_domain() as did:
        rec_vals = _record(did, bag)
    assert rec_vals['state'] == 'done', rec_vals
    with isolated_domain() as did:
        rep_vals, replayed = _replay(did, bag)
    assert rep_vals['state'] == 'done', rep_vals

    t_rec, t_rep = float(rec_vals['completion_time_s']), float(rep_vals['completion_time_s'])
    assert abs(t_rep - t_rec) <= TIME_TOL * t_rec, (t_rec, t_rep)

    recorded = decoded_messages(bag, ['/assist/start', '/assist/ee_target', '/assist/hand_estimate'])
    t0 = to_seconds(recorded['/assist/start'][0][1].stamp)
    target_rec = _track([m for _, m in recorded['/assist/ee_target']], t0)
    target_rep = _track(replayed['/assist/ee_target'], t0)
    end = min(t_rec, t_rep)
    t, err, n_task = _difference(target_rec, target_rep, end)
    _, err_hand, _ = _difference(_track([m for _, m in recorded['/assist/hand_estimate']], t0, odom=True),
                                 _track(replayed['/assist/hand_estimate'], t0, odom=True), end)
    moved = np.linalg.norm(target_rec[1][-1] - target_rec[1][0])
    first = {t: to_seconds(v[0][1].header.stamp) - t0 for t, v in
             decoded_messages(bag, MEASURED + ['/assist/hand_estimate']).items() if v}
    why = (f'first recorded stamps {first}; target starts moving at {_first_move(*target_rec):.3f} s '
           f'recorded, {_first_move(*target_rep):.3f} s replayed')
    print('\n' + why)
    assert first['/assist/hand_estimate'] <= LATE_START_S, (
        'recording run: hand_tracker missed the first samples (DDS discovery slower than '
        f'start_delay_s), so the bag holds samples its planner never saw: {why}')
    print(f'max |Δ ee_target| {err.max() * 1000:.2f} mm at t = {t[err.argmax()]:.2f} s '
          f'(mean {err.mean() * 1000:.2f} mm over {len(t)} ticks, path {moved:.3f} m); '
          f'max |Δ hand_estimate| {err_hand.max() * 1000:.2f} mm; completion {t_rec:.3f} s recorded, '
          f'{t_rep:.3f} s replayed')
    assert len(t) >= 0.8 * n_task, (len(t), n_task)  # the replay covers the task
    assert moved > 0.3                                 # the planner really went from A to B
    assert err.max() <= TOL_M, (err.max(), t[err.argmax()], why)
