from assist_mpc.glass_settle import GlassSettle


def test_done_only_when_reference_still_and_glass_settled():
    d = GlassSettle(settle_time_s=1.0)
    states = [d.update(0.1 * k, min(0.1 * k, 1.0), min(0.1 * k, 1.0), 0.0, 0.0) for k in range(30)]
    assert True not in states[:20]            # reference moving until t = 1 s, then 1 s still
    assert states[-1] is True
    d = GlassSettle(settle_time_s=1.0)
    assert not any(d.update(0.1 * k, 1.0, 0.9, 0.0, 0.0) for k in range(30))   # 10 cm off
    d = GlassSettle(settle_time_s=1.0)
    assert not any(d.update(0.1 * k, 1.0, 1.0, 0.0, 0.2 * (-1) ** k) for k in range(30))
