"""Recorder throughput: small messages on several topics, loss counted from the bag.

A publisher process sends ``std_msgs/UInt64`` sequence numbers on 4 topics
(reliable, keep-all) at a target total rate for a few seconds; the recorder
node (its own process) records them; the bag is then read and every sequence
number is checked. Reported per target rate: the rate the recorder sustained
(messages / log-time span in the bag), and messages lost. Goal:
20 000 msg/s with zero loss on this 2-core machine.

Recorder off the critical path (docs/bags.md), each beside its baseline in one run:
- ``bag.write_path``: messages/s the receiving thread hands over with the writer thread
  (:class:`BackgroundWriter`, batches of one 20 ms poll) vs the inline path
  (``BagWriter.write`` per message in the receiving thread), and end to end (until the
  bag is closed), on a glass-graph message mix, in process (no DDS).
- ``bag.recorder.cpu``: the recorder's CPU (percent of one core) recording a glass-graph
  mix (~2 000 msg/s on 9 topics, one publisher process) vs the baseline design
  (executor callbacks, drain, inline write: ``CALLBACK_RECORDER`` below), and messages lost.
Never asserts.
"""
from __future__ import annotations

import os
import signal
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


#: the glass graph's streams (topic, type, rate Hz), under /bench/
MIX = [('/bench/joint_states', 'sensor_msgs/msg/JointState', 500),
       ('/bench/glass/joint_states', 'sensor_msgs/msg/JointState', 500),
       ('/bench/commands', 'std_msgs/msg/Float64MultiArray', 500),
       ('/bench/ee_target', 'geometry_msgs/msg/PoseStamped', 100),
       ('/bench/ee_twist', 'geometry_msgs/msg/TwistStamped', 100),
       ('/bench/force', 'geometry_msgs/msg/WrenchStamped', 100),
       ('/bench/truth/pose', 'geometry_msgs/msg/PoseStamped', 100),
       ('/bench/truth/twist', 'geometry_msgs/msg/TwistStamped', 100),
       ('/bench/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', 20)]


def _mix_messages(n: int) -> list[tuple[str, bytes, int, int]]:
    """n serialized messages in the MIX's proportions, 1 ms apart."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message
    from assist_bags.bag.decode import message_class
    samples = {}
    for topic, typ, _ in MIX:
        m = message_class(typ)()
        if typ.endswith('JointState'):
            m.name = [f'joint_{i}' for i in range(6)]
            m.position, m.velocity = [0.1] * 6, [0.0] * 6
        elif typ.endswith('Float64MultiArray'):
            m.data = [0.1] * 6
        elif isinstance(m, DiagnosticArray):
            m.status = [DiagnosticStatus(name='n/loop', values=[KeyValue(key=f'k{i}', value='1.0') for i in range(10)])]
        samples[topic] = serialize_message(m)
    weights = [(t, r) for t, _, r in MIX]
    total = sum(r for _, r in weights)
    seq = [t for t, r in weights for _ in range(r)]
    return [(seq[i % total], samples[seq[i % total]], 10**18 + i * 10**6, 10**18 + i * 10**6) for i in range(n)]


def write_path(n: int = 60000, poll_batch: int = 40) -> dict:
    """Receiving-thread and end-to-end messages/s: BackgroundWriter vs inline BagWriter.write."""
    from assist_bags.bag import BagWriter, TopicInfo
    from assist_bags.bag.background_writer import BackgroundWriter
    msgs = _mix_messages(n)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        w = BagWriter(Path(tmp) / 'inline')
        for t, typ, _ in MIX:
            w.add_topic(TopicInfo(t, typ))
        t0 = time.perf_counter()
        for m in msgs:
            w.write(*m)
        t1 = time.perf_counter()
        w.close()
        t2 = time.perf_counter()
        out['inline_receiving'], out['inline_end_to_end'] = n / (t1 - t0), n / (t2 - t0)
        bw = BackgroundWriter(BagWriter(Path(tmp) / 'threaded'))
        for t, typ, _ in MIX:
            bw.add_topic(TopicInfo(t, typ))
        bw.sync()
        t0 = time.perf_counter()
        for k in range(0, n, poll_batch):
            bw.put(msgs[k:k + poll_batch])
        t1 = time.perf_counter()
        s = bw.close()
        t2 = time.perf_counter()
        out['thread_receiving'], out['thread_end_to_end'] = n / (t1 - t0), n / (t2 - t0)
        out['thread_written'] = s.total
    return out


MIX_PUBLISHER = r"""
import sys, time, rclpy
from rclpy.qos import QoSProfile, HistoryPolicy, ReliabilityPolicy
from assist_bags.bag.decode import message_class
seconds = float(sys.argv[1])
mix = [(a.split('=')[0], a.split('=')[1], int(a.split('=')[2])) for a in sys.argv[2:]]
rclpy.init()
node = rclpy.create_node('bench_mix')
q = QoSProfile(history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE, depth=10)
pubs = [(node.create_publisher(message_class(ty), t, q), message_class(ty)(), r) for t, ty, r in mix]
for p, m, _ in pubs:
    if hasattr(m, 'name') and hasattr(m, 'position'):
        m.name = [f'joint_{i}' for i in range(6)]; m.position = [0.1] * 6; m.velocity = [0.0] * 6
end = time.monotonic() + 60
while any(p.get_subscription_count() == 0 for p, _, _ in pubs) and time.monotonic() < end:
    time.sleep(0.05)
time.sleep(1.0)
print('GO', flush=True)
period = 1.0 / 500
t0 = time.monotonic(); k = 0; sent = 0
while k < int(seconds * 500):
    for p, m, r in pubs:
        if k % (500 // r) == 0:
            p.publish(m); sent += 1
    k += 1
    delay = t0 + k * period - time.monotonic()
    if delay > 0:
        time.sleep(delay)
print(f'SENT {sent} {time.monotonic() - t0:.3f}', flush=True)
time.sleep(2.0)
node.destroy_node(); rclpy.shutdown()
"""

#: The baseline recorder design: executor callbacks (one wake-up per message,
#: draining what else the subscription holds), BagWriter.write inline in the callback.
CALLBACK_RECORDER = r"""
import signal, sys, threading, time, rclpy
from rclpy.qos import QoSProfile, HistoryPolicy, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.executors import SingleThreadedExecutor
from assist_bags.bag import BagWriter, TopicInfo
from assist_bags.bag.decode import message_class
bag = sys.argv[1]
mix = [(a.split('=')[0], a.split('=')[1]) for a in sys.argv[2:]]
stop = threading.Event()
for s in (signal.SIGINT, signal.SIGTERM):
    signal.signal(s, lambda *_: stop.set())
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node('old_recorder')
w = BagWriter(bag)
q = QoSProfile(history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE, depth=1000)
subs = {}
def cb_for(topic):
    def cb(data, info):
        recv = info['received_timestamp'] or time.time_ns()
        w.write(topic, data, recv, info['source_timestamp'] or recv)
        sub = subs[topic]
        for _ in range(1000):
            with sub.handle:
                got = sub.handle.take_message(sub.msg_type, True)
            if got is None:
                break
            d, i = got
            r = i['received_timestamp'] or time.time_ns()
            w.write(topic, d, r, i['source_timestamp'] or r)
    return cb
for t, ty in mix:
    w.add_topic(TopicInfo(t, ty))
    subs[t] = node.create_subscription(message_class(ty), t, cb_for(t), q, raw=True)
node.create_timer(1.0, lambda: w.flush_chunk())
ex = SingleThreadedExecutor(); ex.add_node(node)
print('recording', flush=True)
while not stop.is_set():
    ex.spin_once(timeout_sec=0.1)
w.close()
node.destroy_node(); rclpy.try_shutdown()
"""


def _recorder_cpu(kind: str, seconds: float) -> dict:
    """CPU of one recorder process (``kind`` 'thread' = the node, 'callbacks' = CALLBACK_RECORDER)
    over the publishing window of the MIX, and messages lost (sent - in the bag)."""
    import psutil
    args = [f'{t}={ty}={r}' for t, ty, r in MIX]
    with isolated_domain() as did, tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / 'b'
        env = ros_env(did)
        if kind == 'callbacks':
            rec = subprocess.Popen([sys.executable, '-c', CALLBACK_RECORDER, str(bag), *[a.rsplit('=', 1)[0] for a in args]],
                                   env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   start_new_session=True)
            pid, stop = rec.pid, lambda: (os.killpg(rec.pid, signal.SIGINT), rec.wait(60))
        else:
            node = NodeProcess('assist_bringup', 'recorder', {'bag_dir': str(bag), 'discovery_period_s': 0.1,
                                                               'topics': ','.join(t for t, _, _ in MIX)}, domain_id=did)
            pid, stop = node.proc.pid, lambda: node.stop(timeout=60)
        pub = subprocess.Popen([sys.executable, '-c', MIX_PUBLISHER, str(seconds), *args], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        proc = psutil.Process(pid)
        sent, c0, c1 = None, None, None
        for line in pub.stdout:
            if line.startswith('GO'):
                c0, t0 = proc.cpu_times(), time.monotonic()
            elif line.startswith('SENT'):
                c1, t1 = proc.cpu_times(), time.monotonic()
                sent = int(line.split()[1])
        pub.wait(120)
        stop()
        if sent is None or c0 is None:
            return {'error': pub.stderr.read()[-500:]}
        got = sum(1 for _ in open_bag(bag).messages())
        cpu = (c1.user + c1.system - c0.user - c0.system) / (t1 - t0)
        return {'cpu_pct': 100 * cpu, 'sent': sent, 'lost': sent - got, 'rate': sent / (t1 - t0)}


def recorder_cpu(seconds: float = 8.0) -> list[dict]:
    new, old = _recorder_cpu('thread', seconds), _recorder_cpu('callbacks', seconds)
    if 'error' in new or 'error' in old:
        return [{'name': 'bag.recorder.cpu[glass mix]', 'value': float('nan'), 'unit': '% of one core',
                 'compared_with': f"error: {new.get('error', '')} {old.get('error', '')}"}]
    return [{'name': f"bag.recorder.cpu[glass mix, {new['rate']:.0f} msg/s, 9 topics]",
             'value': round(new['cpu_pct'], 1), 'unit': '% of one core',
             'compared_with': f"baseline recorder (executor callbacks, inline write) {old['cpu_pct']:.1f} % "
                              f"(ratio threads/callbacks {new['cpu_pct'] / old['cpu_pct']:.2f}); "
                              f"lost {new['lost']} of {new['sent']} (callbacks: {old['lost']} of {old['sent']})"}]


def run() -> list[dict]:
    out = [{'name': 'bag.writer_only[UInt64, zstd]', 'value': round(writer_only(), 0), 'unit': 'msg/s',
            'compared_with': 'upper bound of the recorder without DDS/rclpy'}]
    wp = write_path()
    out.append({'name': 'bag.write_path.receiving_thread[writer thread, glass mix]',
                'value': round(wp['thread_receiving'], 0), 'unit': 'msg/s',
                'compared_with': f"inline BagWriter.write {wp['inline_receiving']:.0f} msg/s "
                                 f"(ratio {wp['thread_receiving'] / wp['inline_receiving']:.1f})"})
    out.append({'name': 'bag.write_path.end_to_end[writer thread, glass mix]',
                'value': round(wp['thread_end_to_end'], 0), 'unit': 'msg/s',
                'compared_with': f"inline {wp['inline_end_to_end']:.0f} msg/s "
                                 f"(ratio {wp['thread_end_to_end'] / wp['inline_end_to_end']:.2f}); "
                                 f"{wp['thread_written']} written"})
    out += recorder_cpu()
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
