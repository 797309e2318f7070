"""``assist stop``: every task graph on this ``ROS_DOMAIN_ID`` holds (``/assist/stop``).

The stop is one ``std_msgs/Header`` stamped now on ``/assist/stop``, published reliable and
transient local (:data:`assist_common.qos.LATCHED`); every task controller and ik_node hold
from their next tick on (state ``stopped``) until their ``~/resume`` service
(``std_srvs/Trigger``) is called (:mod:`assist_common.stop_listener`). The command waits
until every node that subscribes to ``/assist/stop`` reports ``stopped`` (or has already
ended, ``done`` / ``failed``) on ``/diagnostics``, prints them and exits 0; 1 when no node
heard the stop or some did not say ``stopped`` within ``timeout_s``. ``--resume`` calls
``~/resume`` of every such node instead.

A node ignores a stop stamped before it started (or before its last resume), so a stop
kept by a publisher of an earlier run never holds a later one. ``assist run`` sends the
stop on the first Ctrl-C (:func:`stop_graph`), then shuts the graph down.
"""
from __future__ import annotations

import os
import sys
import time

from assist_common import topics
from assist_common.task_status import TaskState

DISCOVER_S = 10.0        # for the subscribers of /assist/stop to show up
TIMEOUT_S = 10.0         # for every one of them to say 'stopped'
SETTLE_S = 3.0           # the set of subscribers unchanged this long: the whole graph is seen
SETTLED = (TaskState.STOPPED, TaskState.DONE, TaskState.FAILED)


def _subscribers(listener) -> list[str]:
    """Names of the nodes subscribing to /assist/stop (this one left out)."""
    own = listener.node.get_name()
    out = []
    for info in listener.node.get_subscriptions_info_by_topic(topics.STOP):
        name = info.node_name if info.node_namespace in ('/', '') else f'{info.node_namespace}/{info.node_name}'
        if info.node_name != own and name not in out:
            out.append(name)
    return out


def _states(listener, since: float = -1.0) -> dict[str, TaskState]:
    """The newest task state of every node on /diagnostics (received after ``since``, monotonic)."""
    from assist_common.diagnostics import task_status_of
    out: dict[str, TaskState] = {}
    for t, arr in listener.snapshot(topics.DIAGNOSTICS):
        if t < since:
            continue
        for st in arr.status:
            ts = task_status_of(st)
            if ts is not None:
                out[st.name.lstrip('/')] = ts.state
    return out


def _wait_subscribers(listener, discover_s: float, settle_s: float = SETTLE_S) -> list[str]:
    """The subscribers of /assist/stop once the set has not changed for ``settle_s`` (a graph's
    nodes are discovered one by one), at most ``discover_s`` after the first showed up."""
    end = time.monotonic() + discover_s
    subs, since = [], time.monotonic()
    while time.monotonic() < end:
        now_subs = _subscribers(listener)
        if set(now_subs) != set(subs):
            subs, since = now_subs, time.monotonic()
        elif subs and time.monotonic() - since >= settle_s:
            break
        time.sleep(0.1)
    return subs


def stop_graph(listener, publisher, timeout_s: float = TIMEOUT_S, discover_s: float = DISCOVER_S,
               settle_s: float = SETTLE_S) -> tuple[list[str], list[str]]:
    """Publish the stop on ``publisher`` (latched, on ``listener``'s node, which records
    /diagnostics) and wait until every subscriber says stopped: (stopped, not stopped).
    Subscribers discovered after the stop was sent get it too (latched) and are waited for."""
    from assist_common.ros_msgs import WORLD, header
    subs = _wait_subscribers(listener, discover_s, settle_s)
    publisher.publish(header(listener.node.get_clock().now().nanoseconds * 1e-9, WORLD))
    t_pub = time.monotonic()
    end, changed = t_pub + timeout_s, t_pub
    pending = list(subs)
    while time.monotonic() < end:
        more = [n for n in _subscribers(listener) if n not in subs]
        if more:
            subs, changed = subs + more, time.monotonic()
        states = _states(listener, since=t_pub)
        pending = [n for n in subs if states.get(n.lstrip('/')) not in SETTLED]
        if not pending and time.monotonic() - changed >= settle_s:
            break
        time.sleep(0.1)
    return [n for n in subs if n not in pending], pending


def resume_graph(listener, discover_s: float = DISCOVER_S, timeout_s: float = TIMEOUT_S) -> dict[str, bool]:
    """Call ``~/resume`` of every subscriber of /assist/stop: {node: resumed}."""
    from std_srvs.srv import Trigger
    out = {}
    names = _wait_subscribers(listener, discover_s)
    names += [n for n, state in _states(listener).items() if state is TaskState.STOPPED and n not in names
              and '/' not in n]                     # a stopped node not discovered yet
    for name in names:
        client = listener.node.create_client(Trigger, f'/{name.lstrip("/")}/resume')
        ok = False
        if client.wait_for_service(timeout_sec=timeout_s):
            future = client.call_async(Trigger.Request())
            end = time.monotonic() + timeout_s
            while not future.done() and time.monotonic() < end:
                time.sleep(0.05)
            ok = future.done() and future.result() is not None and future.result().success
        out[name] = ok
    return out


def main(args) -> int:
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import Header

    from assist_common import qos
    from .graph.topic_listener import TopicListener
    did = os.environ.get('ROS_DOMAIN_ID', '0')
    if not args.timeout > 0:
        print(f'assist: --timeout must be > 0, got {args.timeout}', file=sys.stderr)
        return 2
    listener = TopicListener({topics.DIAGNOSTICS: DiagnosticArray}, name='assist_stop')
    try:
        if args.resume:
            done = resume_graph(listener)
            if not done:
                print(f'assist: no task graph on ROS_DOMAIN_ID={did} (nobody subscribes to {topics.STOP})',
                      file=sys.stderr)
                return 1
            for name, ok in done.items():
                print(f'{name}: {"resumed" if ok else "not stopped (or ~/resume did not answer)"}')
            return 0
        pub = listener.publisher(Header, topics.STOP, qos.LATCHED)
        stopped, pending = stop_graph(listener, pub, timeout_s=args.timeout)
        if not stopped and not pending:
            print(f'assist: no task graph on ROS_DOMAIN_ID={did} (nobody subscribes to {topics.STOP})',
                  file=sys.stderr)
            return 1
        states = _states(listener)
        for name in stopped + pending:
            state = states.get(name.lstrip('/'))
            print(f'{name}: {"no status" if state is None else state.value}')
        if pending:
            print(f'assist: not stopped within {args.timeout:g} s: {", ".join(pending)}', file=sys.stderr)
            return 1
        print("stopped; `assist stop --resume` (or each node's ~/resume) goes on")
        return 0
    finally:
        listener.close()
