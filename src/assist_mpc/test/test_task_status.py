from assist_mpc.task_status import SettleDetector


def test_done_only_when_reference_still_and_glass_settled():
    d = SettleDetector(settle_time_s=1.0)
    states = [d.update(0.1 * k, min(0.1 * k, 1.0), min(0.1 * k, 1.0), 0.0, 0.0) for k in range(30)]
    assert 'done' not in states[:20]          # reference moving until t = 1 s, then 1 s still
    assert states[-1] == 'done'
    d = SettleDetector(settle_time_s=1.0)
    assert all(d.update(0.1 * k, 1.0, 0.9, 0.0, 0.0) == 'running' for k in range(30))   # 10 cm off
    d = SettleDetector(settle_time_s=1.0)
    assert all(d.update(0.1 * k, 1.0, 1.0, 0.0, 0.2 * (-1) ** k) == 'running' for k in range(30))
