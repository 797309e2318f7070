"""hand_tracker and imitation_controller as separate processes with human_sim, over Fast DDS."""
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Header

from assist_common.ros_msgs import to_seconds
from assist_bringup.testing import Listener, NodeProcess, isolated_domain

OFFSET = np.array([0.0, 0.25, 0.0])


def _xyz(p):
    return np.array([p.x, p.y, p.z])


def _truth_at(truth_msgs, stamps):
    ts = np.array([to_seconds(m.header.stamp) for m in truth_msgs])
    ps = np.array([_xyz(m.pose.position) for m in truth_msgs])
    order = np.argsort(ts)
    ts, ps = ts[order], ps[order]
    return np.column_stack([np.interp(stamps, ts, ps[:, i]) for i in range(3)]), ts


def _statuses(diag_msgs, name):
    out = []
    for _, arr in diag_msgs:
        for st in arr.status:
            if st.name == name:
                out.append({kv.key: kv.value for kv in st.values})
    return out


def test_tracker_follows_the_true_hand_through_tremor_and_dropout():
    """Tremor sigma = 1 cm, 10 samples missing from t = 2 s; estimate vs the truth topic."""
    # a long start delay so that discovery (slow on a loaded machine) is over before the task
    human_params = {'scenario': 'tremor_q0.1_r10', 'start_delay_s': 3.0, 'hand.dropout_start_s': 2.0}
    topics = {'/assist/hand_estimate': Odometry, '/human/truth/right_hand/pose': PoseStamped,
              '/diagnostics': DiagnosticArray, '/assist/start': Header}
    with isolated_domain() as did, Listener(topics, latched=('/assist/start',)) as lis, \
            NodeProcess('human_sim', 'human_sim', human_params, domain_id=did) as human, \
            NodeProcess('assist_estimator', 'hand_tracker', {'scenario': 'tremor_q0.1_r10', 'rate_hz': 100.0},
                        domain_id=did) as tracker:
        assert lis.wait_for('/assist/start', 1, 40), human.log_tail()
        assert lis.wait_for('/assist/hand_estimate', 20, 40), tracker.log_tail()
        t0 = to_seconds(lis.messages['/assist/start'][0][1].stamp)
        deadline = time.monotonic() + 40
        while time.monotonic() < deadline:       # until task time 4.5 s is seen on the estimate
            est = lis.messages['/assist/hand_estimate']
            if est and to_seconds(est[-1][1].header.stamp) - t0 > 4.5:
                break
            time.sleep(0.1)
        else:
            raise AssertionError('estimate never reached t = 4.5 s\n' + tracker.log_tail())
        assert tracker.alive(), tracker.log_tail()
        est = [m for _, m in lis.messages['/assist/hand_estimate']]
        truth = [m for _, m in lis.messages['/human/truth/right_hand/pose']]
        diags = _statuses(lis.messages['/diagnostics'], 'hand_tracker')
    stamps = np.array([to_seconds(m.header.stamp) for m in est])
    for m in est:
        assert m.header.frame_id == 'world' and m.child_frame_id == 'right_hand'
        P = np.array(m.pose.covariance).reshape(6, 6)[:3, :3]
        assert np.all(np.linalg.eigvalsh(0.5 * (P + P.T)) > 0)
    # compare where truth covers the stamps and the filter has converged (1 s after start)
    true_pos, ts = _truth_at(truth, stamps)
    keep = (stamps > t0 + 1.0) & (stamps >= ts[0]) & (stamps <= ts[-1])
    assert keep.sum() > 100
    err = np.linalg.norm(np.array([_xyz(m.pose.pose.position) for m in est])[keep] - true_pos[keep], axis=1)
    # the sim gives <= 3.2 cm max with this tuning; allow margin for loaded-machine timing
    assert err.max() < 0.06, f'max error {err.max():.3f} m'
    assert np.sqrt(np.mean(err ** 2)) < 0.03
    drop = keep & (stamps > t0 + 2.1) & (stamps < t0 + 2.9)
    assert drop.sum() > 20                     # the estimate kept coming in the dropout (prediction)
    seen = {d['status'] for d in diags}
    assert 'tracking' in seen and 'predicting' in seen, seen
    # Clean samples are never rejected for their content (frame, NaN, gate, order); on a
    # loaded machine a sample may reach the tracker late and be refused as stale, which is
    # the intended behaviour, so only those are tolerated (and they must stay rare).
    last = diags[-1]
    per_reason = {k: int(v) for k, v in last.items() if k.startswith('rejected_') and k != 'rejected_inputs'}
    assert int(last['rejected_inputs']) == sum(per_reason.values()), last     # the task-status total
    content = {k: n for k, n in per_reason.items() if k not in ('rejected_stale', 'rejected_future')}
    assert all(n == 0 for n in content.values()), {k: v for k, v in last.items() if k.startswith("rejected") or k in ("accepted", "status")}
    assert int(last.get('rejected_stale', 0)) + int(last.get('rejected_future', 0)) <= 0.05 * int(last['accepted']), last


def test_imitation_controller_targets_hand_plus_offset_and_finishes():
    """Kalman imitation on a faster path (0.25 m/s, 5.2 s, no dropout): target = estimate + o;
    state running -> done."""
    common = {'scenario': 'tremor_q0.1_r10', 'hand.speed': 0.25, 'hand.dropout_samples': 0}
    topics = {'/assist/ee_target': PoseStamped, '/assist/hand_estimate': Odometry,
              '/diagnostics': DiagnosticArray, '/assist/start': Header}
    with isolated_domain() as did, Listener(topics, latched=('/assist/start',)) as lis, \
            NodeProcess('human_sim', 'human_sim', {**common, 'start_delay_s': 2.0}, domain_id=did) as human, \
            NodeProcess('assist_estimator', 'hand_tracker', {'scenario': 'tremor_q0.1_r10'}, domain_id=did) as tr, \
            NodeProcess('assist_estimator', 'imitation_controller', common, domain_id=did) as im:
        deadline = time.monotonic() + 50
        done = None
        while time.monotonic() < deadline and done is None:
            done = next((d for d in _statuses(lis.messages['/diagnostics'], 'imitation_controller')
                         if d['state'] == 'done'), None)
            time.sleep(0.2)
        logs = human.log_tail() + '\n' + tr.log_tail() + '\n' + im.log_tail()
        assert done is not None, logs
        states = [d['state'] for d in _statuses(lis.messages['/diagnostics'], 'imitation_controller')]
        targets = [m for _, m in lis.messages['/assist/ee_target']]
        est = [m for _, m in lis.messages['/assist/hand_estimate']]
    assert 'running' in states and 'failed' not in states
    assert float(done['t']) > 5.2                       # not before the path has ended
    assert len(targets) > 50
    for m in targets:
        assert m.header.frame_id == 'world' and m.pose.orientation.w == 1.0
    # every target is an estimate + o (extrapolated by < 50 ms at < 1 m/s)
    e_st = np.array([to_seconds(m.header.stamp) for m in est])
    e_p = np.array([_xyz(m.pose.pose.position) for m in est])
    gaps = []
    for m in targets[::5]:
        s = to_seconds(m.header.stamp)
        i = np.searchsorted(e_st, s) - 1
        if i >= 0 and s - e_st[i] < 0.05:
            gaps.append(np.linalg.norm(_xyz(m.pose.position) - OFFSET - e_p[i]))
    assert len(gaps) > 10 and max(gaps) < 0.05
    final = _xyz(targets[-1].pose.position) - OFFSET
    assert np.linalg.norm(final - [0.5, 0.0, 0.6]) < 0.05       # the end of the hand path


def test_imitation_controller_starts_by_service_and_holds_on_an_implausible_jump():
    """The test is the tracker: it publishes /assist/hand_estimate (a hand at rest), starts the
    task with ~/start, then sends a 10 m jump. The controller must hold (reason on
    /diagnostics), never command the jump, and resume on good estimates; its loop timing
    is reported as imitation_controller/loop."""
    from std_srvs.srv import Trigger
    from assist_common.ros_msgs import to_time

    topics = {'/assist/ee_target': PoseStamped, '/diagnostics': DiagnosticArray, '/assist/start': Header}
    hand = np.array([0.0, 0.0, 0.3])
    with isolated_domain() as did, Listener(topics, latched=('/assist/start',)) as lis, \
            NodeProcess('assist_estimator', 'imitation_controller', {'scenario': 'tremor_q0.1_r10'},
                        domain_id=did) as im:
        pub = lis.publisher(Odometry, '/assist/hand_estimate')
        client = lis.node.create_client(Trigger, '/imitation_controller/start')
        assert client.wait_for_service(timeout_sec=40), im.log_tail()

        def estimate(p):
            msg = Odometry()
            msg.header.stamp = to_time(lis.node.get_clock().now().nanoseconds * 1e-9)
            msg.header.frame_id, msg.child_frame_id = 'world', 'right_hand'
            msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = map(float, p)
            msg.pose.pose.orientation.w = 1.0
            pub.publish(msg)

        def states_since(t_wall):
            return [(d['state'], d['reason']) for t, arr in lis.snapshot('/diagnostics') if t >= t_wall
                    for st in arr.status if st.name == 'imitation_controller'
                    for d in [{kv.key: kv.value for kv in st.values}]]

        def feed(p, seconds, until=None):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                estimate(p)
                time.sleep(0.02)
                if until is not None and until():
                    return True
            return until is None

        future = client.call_async(Trigger.Request())
        deadline = time.monotonic() + 20
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert future.done() and future.result().success, im.log_tail()
        assert lis.wait_for('/assist/start', 1, 10)
        t_run = time.monotonic()
        assert feed(hand, 20, until=lambda: ('running', '') in states_since(t_run)), im.log_tail()
        t_jump = time.monotonic()
        assert feed(hand + [0.0, 0.0, 10.0], 10,
                    until=lambda: any(s == 'holding' and 'plausible box' in r for s, r in states_since(t_jump))), \
            (states_since(t_jump)[-5:], im.log_tail())
        t_back = time.monotonic()
        assert feed(hand, 20, until=lambda: ('running', '') in states_since(t_back)), im.log_tail()
        targets = [_xyz(m.pose.position) for t, m in lis.snapshot('/assist/ee_target') if t >= t_run]
        loop = [{kv.key: kv.value for kv in st.values} for _, arr in lis.snapshot('/diagnostics')
                for st in arr.status if st.name == 'imitation_controller/loop']
        assert im.alive(), im.log_tail()
    assert len(targets) > 20
    assert max(np.linalg.norm(p - (hand + OFFSET)) for p in targets) < 1e-6   # the jump never reached it
    assert loop and float(loop[-1]['nominal_hz']) == 100.0 and int(loop[-1]['ticks']) > 0
    assert 'age_hand_estimate_p99_ms' in loop[-1]
