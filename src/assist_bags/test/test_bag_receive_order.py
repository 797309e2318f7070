"""ReceiveOrder: messages taken poll by poll, topic after topic, come out in receive-time order."""
import random

from assist_bags.bag.receive_order import ReceiveOrder


def _simulate(seed, topics=6, polls=200, period=20_000_000, take_ns=300_000, margin=2_000_000):
    """Random arrivals; each poll takes topic after topic, ``take_ns`` apart; a message is
    takeable ``lag`` ns after its receive stamp (lag < margin)."""
    rng = random.Random(seed)
    arrivals = sorted((rng.randrange(0, polls * period), f'/t{rng.randrange(topics)}', i)
                      for i in range(5000))
    pending = {f'/t{k}': [] for k in range(topics)}
    for t, topic, i in arrivals:
        pending[topic].append((topic, i, t, t, t + rng.randrange(0, margin // 2)))
    order = ReceiveOrder(margin)
    out = []
    for k in range(polls + 2):
        began = k * period + rng.randrange(0, period // 4)    # a late poll now and then
        taken = []
        for j, topic in enumerate(rng.sample(sorted(pending), topics)):
            at = began + j * take_ns
            q = pending[topic]                      # a reader is FIFO: take the ready prefix
            n = next((x for x, m in enumerate(q) if m[4] > at), len(q))
            ready, pending[topic] = q[:n], q[n:]
            taken += [m[:4] for m in ready]
        out += order.release(taken, began)
    out += order.release([], (polls + 3) * period, final=True)
    return arrivals, out


def test_released_stream_is_complete_and_in_receive_time_order():
    for seed in range(5):
        arrivals, out = _simulate(seed)
        times = [m[2] for m in out]
        assert times == sorted(times)
        assert sorted(m[1] for m in out) == sorted(i for _, _, i in arrivals)


def test_per_poll_sorting_alone_would_not_be_ordered():
    """The case the hold-back is for: a message taken one poll late but received earlier."""
    order = ReceiveOrder(margin_ns=0)
    # poll 1 began at 100: /b taken at 150 holds a message of 140; /a, taken at 100,
    # missed its message of 120, which poll 2 (began 200) takes.
    first = order.release([('/b', b'', 140, 140)], 100)
    second = order.release([('/a', b'', 120, 120)], 200)
    assert first == [] and [m[2] for m in second] == [120, 140]


def test_final_release_gives_everything_held():
    order = ReceiveOrder()
    assert order.release([('/a', b'', 10**12, 0)], 10**12 - 1) == []
    assert order.held and order.release([], 0, final=True) == [('/a', b'', 10**12, 0)]
    assert order.held == []
