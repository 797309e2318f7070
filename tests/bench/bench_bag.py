"""Recorder throughput: small messages on several topics, loss counted from the bag.

A publisher process sends ``std_msgs/UInt64`` sequence numbers on 4 topics
(reliable, keep-all) at a target total rate for a few seconds; the recorder
node (its own process) records them; the bag is then read and every sequence
number is checked. Reported per target rate: the rate the recorder sustained
(messages / log-time span in the bag), and messages lost. Goal (issue 7):
20 000 msg/s with zero loss on this 2-core machine. Never asserts.
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from assist_bags.bag import open_bag
from assist_bringup.testing import NodeProcess, isolated_domain, ros_env

RATES = (2000, 5000, 10000, 20000, 40000)
TOPICS = [f'/bench/t{i}' for i in range(4)]
PUBLISHER = r'''
import sys, time, rclpy
from rclpy.qos import QoSProfile, HistoryPolicy, ReliabilityPolicy
from std_msgs.msg import UInt64
rate, seconds = float(sys.argv[1]), float(sys.argv[2])
topics = sys.argv[3:]
rclpy.init()
node = rclpy.create_node('bench_pub')
q = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE, depth=1)
pubs = [node.create_publisher(UInt64, t, q) for t in topics]
end = time.monotonic() + 60
while any(p.get_subscription_count() == 0 for p in pubs) and time.monotonic() < end:
    time.sleep(0.05)
time.sleep(1.0)
n = int(rate * seconds)
msg = UInt64()
t0 = time.monotonic()
sent = 0
while sent < n:
    due = min(n, int((time.monotonic() - t0) * rate) + 1)
    while sent < due:
        msg.data = sent // len(pubs)
        try:
            pubs[sent % len(pubs)].publish(msg)
        except Exception:  # keep-all history full: the recorder is not keeping up
            time.sleep(0.001)
            continue
        sent += 1
    time.sleep(0.0005)
elapsed = time.monotonic() - t0
print(f'SENT {sent} {elapsed:.3f}', flush=True)
time.sleep(3.0)  # let reliable delivery finish
node.destroy_node(); rclpy.shutdown()
'''


def _case(rate: float, seconds: float = 4.0) -> dict:
    with isolated_domain() as did, tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / 'bench'
        rec = NodeProcess('assist_bringup', 'recorder', {'bag_dir': str(bag), 'topics': ','.join(TOPICS),
                                                          'discovery_period_s': 0.1}, domain_id=did)
        time.sleep(1.0)
        pub = subprocess.run([sys.executable, '-c', PUBLISHER, str(rate), str(seconds), *TOPICS],
                             env=ros_env(did), capture_output=True, text=True, timeout=300)
        rec.stop(timeout=60)
        sent_line = [ln for ln in pub.stdout.splitlines() if ln.startswith('SENT')]
        if not sent_line:
            return {'target': rate, 'error': pub.stderr[-500:] + rec.log_path.read_text()[-500:]}
        sent, pub_s = int(sent_line[0].split()[1]), float(sent_line[0].split()[2])
        seqs = {t: set() for t in TOPICS}
        times = []
        for m in open_bag(bag).messages():
            seqs[m.topic].add(int.from_bytes(m.data[4:12], 'little'))
            times.append(m.log_time_ns)
        got = sum(len(s) for s in seqs.values())
        span = (max(times) - min(times)) * 1e-9 if len(times) > 1 else float('nan')
        return {'target': rate, 'sent': sent, 'publish_rate': sent / pub_s, 'recorded': got,
                'lost': sent - got, 'recorded_rate': got / span if span else float('nan')}


def writer_only(n: int = 50000) -> float:
    """BagWriter.write alone (no DDS): messages/s of the Python mcap writer."""
    from assist_bags.bag import BagWriter, TopicInfo
    with tempfile.TemporaryDirectory() as tmp:
        w = BagWriter(Path(tmp) / 'w')
        for t in TOPICS:
            w.add_topic(TopicInfo(t, 'std_msgs/msg/UInt64'))
        data = bytes(12)
        t0 = time.perf_counter()
        for i in range(n):
            w.write(TOPICS[i % 4], data, 10**18 + i)
        w.close()
        return n / (time.perf_counter() - t0)


def run() -> list[dict]:
    out = [{'name': 'bag.writer_only[UInt64, zstd]', 'value': round(writer_only(), 0), 'unit': 'msg/s',
            'compared_with': 'upper bound of the recorder without DDS/rclpy'}]
    for rate in RATES:
        c = _case(rate)
        if 'error' in c:
            out.append({'name': f'bag.record[{rate}/s]', 'value': float('nan'), 'unit': 'msg/s',
                        'compared_with': f'error: {c["error"]}'})
            continue
        out.append({'name': f'bag.record.sustained[target {rate}/s, 4 topics, UInt64]',
                    'value': round(c['recorded_rate'], 1), 'unit': 'msg/s',
                    'compared_with': f"goal 20000 msg/s, 0 lost; publisher reached {c['publish_rate']:.0f}/s, "
                                     f"lost {c['lost']} of {c['sent']}"})
        out.append({'name': f'bag.record.lost[target {rate}/s]', 'value': c['lost'], 'unit': 'messages',
                    'compared_with': 'goal 0'})
    return out


if __name__ == '__main__':
    for row in run():
        print(row)
