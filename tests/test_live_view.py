"""``assist view`` as its own process, seen by a WebSocket client speaking the Foxglove protocol.

The client is the ``websockets`` package, not the Foxglove SDK: it checks the wire
(serverInfo → advertise → subscribe → binary message frames: opcode 1, subscription id,
uint64 timestamp, CDR payload) and decodes the payloads with ``rclpy.serialization``.
``foxglove-sdk`` speaks the ``foxglove.websocket.v1`` protocol under the subprotocol
name ``foxglove.sdk.v1`` (it refuses ``foxglove.websocket.v1`` as a name with HTTP 400); the client offers both.
"""
from __future__ import annotations

import asyncio
import json
import os
import select
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
from geometry_msgs.msg import PoseStamped
from rclpy.serialization import deserialize_message
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from assist_bags.bag.msgdefs import message_definition
from assist_bringup.live_view.recipe import served_url
from assist_bringup.testing import Listener, NodeProcess, isolated_domain, ros_env
from assist_common import topics
from assist_common.params.registry import load_scenario

websockets = pytest.importorskip('websockets')

ROOT = Path(__file__).resolve().parents[1]
SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']
HEAD = topics.truth('head')
MESSAGE_DATA = 0x01


class View:
    """``assist view`` in its own process group; ``url`` from its first line."""

    def __init__(self, domain_id: int, *args: str, timeout: float = 60.0):
        self.proc = subprocess.Popen([sys.executable, '-m', 'assist_bringup.cli', 'view', '--port', '0', *args],
                                     env=ros_env(domain_id), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, start_new_session=True)
        self.url = None
        end = time.monotonic() + timeout
        while self.url is None and time.monotonic() < end and self.proc.poll() is None:
            ready, _, _ = select.select([self.proc.stdout], [], [], 0.5)
            if ready:
                self.url = served_url(self.proc.stdout.readline())
        assert self.url is not None, self.proc.stderr.read() if self.proc.poll() is not None else 'no URL printed'

    def signal(self, sig) -> int:
        os.killpg(self.proc.pid, sig)
        try:
            return self.proc.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
            raise

    def close(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()


def _message_frame(frame: bytes) -> tuple[int, int, bytes]:
    """(subscription id, timestamp ns, payload) of a Message Data frame."""
    assert frame[0] == MESSAGE_DATA
    _, sub_id, stamp = struct.unpack_from('<BIQ', frame)
    return sub_id, stamp, frame[13:]


async def _advertised(ws, wanted: set[str], timeout: float) -> dict[str, dict]:
    channels: dict[str, dict] = {}
    end = time.monotonic() + timeout
    while not wanted <= set(channels):
        msg = json.loads(await asyncio.wait_for(ws.recv(), max(0.1, end - time.monotonic())))
        if msg['op'] == 'advertise':
            channels.update({c['topic']: c for c in msg['channels']})
    return channels


async def _frames(ws, wanted: dict[int, int], timeout: float) -> dict[int, list[tuple[int, bytes]]]:
    """Message frames per subscription id until each has ``wanted[id]``."""
    got: dict[int, list] = {i: [] for i in wanted}
    end = time.monotonic() + timeout
    while any(len(got[i]) < n for i, n in wanted.items()):
        frame = await asyncio.wait_for(ws.recv(), max(0.1, end - time.monotonic()))
        if isinstance(frame, bytes):
            sub_id, stamp, payload = _message_frame(frame)
            if sub_id in got:
                got[sub_id].append((stamp, payload))
    return got


def _wait_count(fn, value: int, timeout: float = 20.0) -> int:
    end = time.monotonic() + timeout
    while fn() != value and time.monotonic() < end:
        time.sleep(0.1)
    return fn()


def test_view_serves_graph_topics_raw_lazily_and_throttled():
    head = load_scenario('feeding', 'no_obstacles').params.human.head
    throttle_hz = 10.0
    with isolated_domain() as did, Listener({}, name='view_test_graph') as graph:
        view = View(did, '--throttle-hz', str(throttle_hz))
        try:
            # human_sim starts after the view: its topics must appear as they are discovered
            with NodeProcess('human_sim', 'human_sim', {'scenario': 'no_obstacles'}, domain_id=did) as hs:
                async def client():
                    async with websockets.connect(view.url, subprotocols=SUBPROTOCOLS, compression=None,
                                                  max_size=None) as ws:
                        assert ws.subprotocol in SUBPROTOCOLS
                        info = json.loads(await asyncio.wait_for(ws.recv(), 10))
                        assert info['op'] == 'serverInfo'
                        channels = await _advertised(ws, {topics.HUMAN_MARKERS, HEAD, topics.START}, 60)
                        for name, kind in ((topics.HUMAN_MARKERS, 'visualization_msgs/msg/MarkerArray'),
                                           (HEAD, 'geometry_msgs/msg/PoseStamped')):
                            c = channels[name]
                            assert (c['encoding'], c['schemaEncoding'], c['schemaName']) == ('cdr', 'ros2msg', kind)
                            assert c['schema'] == message_definition(kind)
                        # no client subscription yet: no ROS reader on the graph (once the graph
                        # knows the view's node, and one more discovery period, a reader would show)
                        assert _wait_count(lambda: int('assist_view' in graph.node_names()), 1) == 1
                        time.sleep(1.5)
                        assert graph.node.count_subscribers(HEAD) == 0
                        assert graph.node.count_subscribers(topics.HUMAN_MARKERS) == 0
                        await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                            {'id': 1, 'channelId': channels[topics.HUMAN_MARKERS]['id']},
                            {'id': 2, 'channelId': channels[HEAD]['id']},
                            {'id': 3, 'channelId': channels[topics.START]['id']}]}))
                        got = await _frames(ws, {1: 3, 2: 20, 3: 1}, 60)
                        readers = _wait_count(lambda: graph.node.count_subscribers(HEAD), 1)
                        # a second client on the latched /assist/start: the view's reader took the
                        # sample already; the view sends its last one again to the new subscriber
                        async with websockets.connect(view.url, subprotocols=SUBPROTOCOLS, compression=None,
                                                      max_size=None) as late:
                            await _advertised(late, {topics.START}, 30)
                            await late.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                                {'id': 9, 'channelId': channels[topics.START]['id']}]}))
                            got.update(await _frames(late, {9: 1}, 30))
                        await ws.send(json.dumps({'op': 'unsubscribe', 'subscriptionIds': [1, 2, 3]}))
                        return got, readers
                got, readers_while_subscribed = asyncio.run(client())
                readers_after = _wait_count(lambda: graph.node.count_subscribers(HEAD), 0)
                assert hs.alive(), hs.log_tail()
        finally:
            rc = view.signal(signal.SIGINT) if view.proc.poll() is None else view.proc.returncode
            view.close()
    assert rc == 0, view.proc.stderr.read()
    assert readers_while_subscribed == 1 and readers_after == 0

    pose = deserialize_message(got[2][-1][1], PoseStamped)
    assert pose.header.frame_id == 'world'
    assert [pose.pose.position.x, pose.pose.position.y, pose.pose.position.z] == pytest.approx(head.center, abs=1e-9)
    markers = deserialize_message(got[1][-1][1], MarkerArray).markers
    assert markers and all(m.header.frame_id == 'world' for m in markers)
    (head_marker,) = [m for m in markers if m.ns == 'head']
    p = head_marker.pose.position
    assert [p.x, p.y, p.z] == pytest.approx(head.center, abs=1e-9)
    assert head_marker.scale.x == pytest.approx(2 * head.radius)

    start = deserialize_message(got[3][0][1], Header)
    assert start.frame_id == 'world' and got[9][0][1] == got[3][0][1]

    # the 100 Hz truth pose, throttled: at most throttle_hz frames per second, by their own stamps
    stamps = [s for s, _ in got[2]]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    rate = (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)
    assert rate < 1.5 * throttle_hz, rate


def test_view_exits_0_on_sigterm_and_2_on_bad_arguments():
    bad = subprocess.run([sys.executable, '-m', 'assist_bringup.cli', 'view', '--throttle-hz', 'nan'],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and '--throttle-hz' in bad.stderr
    with isolated_domain() as did:
        with socket.socket() as taken:
            taken.bind(('127.0.0.1', 0))
            taken.listen()
            port = taken.getsockname()[1]
            busy = subprocess.run([sys.executable, '-m', 'assist_bringup.cli', 'view', '--port', str(port)],
                                  env=ros_env(did), capture_output=True, text=True, timeout=60)
        assert busy.returncode == 2 and str(port) in busy.stderr
        view = View(did)
        try:
            assert view.signal(signal.SIGTERM) == 0
        finally:
            view.close()


def test_layout_file_shows_the_markers_in_world_and_plots_ee_and_glass():
    layout = json.loads((ROOT / 'docs' / 'foxglove' / 'assist_layout.json').read_text())
    configs = layout['configById']

    def panels(node):
        return [node] if isinstance(node, str) else panels(node['first']) + panels(node['second'])

    used = panels(layout['layout'])
    assert sorted(used) == sorted(configs)
    (three_d,) = [configs[p] for p in used if p.startswith('3D!')]
    assert three_d['followTf'] == 'world'
    shown = {t for t, s in three_d['topics'].items() if s.get('visible')}
    assert shown == {topics.HUMAN_MARKERS, topics.ASSIST_MARKERS, topics.ROBOT_MARKERS}
    plotted = {s['value'] for p in used if p.startswith('Plot!') for s in configs[p]['paths']}
    assert {f'{topics.EE_TARGET}.pose.position.{a}' for a in 'xyz'} <= plotted
    assert {f'{topics.GLASS_JOINT_STATES}.position[0]', f'{topics.GLASS_JOINT_STATES}.position[1]'} <= plotted
