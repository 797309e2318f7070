"""``assist run``: a task's ROS 2 node graph, run to its end and measured.

Each node of ``config/graphs/<task>.yaml`` runs as its own process (``assist node
PACKAGE EXE``, as ``ros2 run`` would). The caller's ``ROS_DOMAIN_ID`` and
``ROS_AUTOMATIC_DISCOVERY_RANGE`` are used when set; otherwise a free domain id
is taken (lock file) and discovery stays on localhost, so two runs on one
machine never hear each other. Order: recorder (with ``--bag``), then the robot
and controllers, then human_sim (``publish_start:=false``). Once every node is up,
the run itself publishes the latched ``/assist/start`` (``std_msgs/Header``, frame
``world``) whose stamp, ``START_DELAY_S`` later, is task time 0; every node, human_sim
included, follows it. Each node's ``nice`` goes to it as ``ASSIST_NICE``, its ``realtime_priority`` as ``ASSIST_RT_PRIORITY``.
The run ends when the controller's task status on ``/diagnostics`` (read with
:func:`assist_common.diagnostics.task_status_of`) is ``done`` or ``failed``, or at the
scenario's time limit. Metrics are computed from the graph's own topics
(:mod:`assist_bringup.graph.metrics`): the end-effector by forward kinematics of
``/joint_states``, the person from human_sim's truth topics, and per node its loop
timing (``loops``).
Exit: 0 success, 1 ran but failed, 2 error (a node crashed: its log tail is printed).
The first Ctrl-C (SIGINT) stops the graph first (``/assist/stop``, :mod:`assist_bringup.stop_command`:
every controller and ik_node hold, up to ``CTRL_C_STOP_S`` for them to say so), then shuts it
down (exit 130); a second one shuts it down at once.
Node logs are kept (and their folder printed) when the run fails or
``ASSIST_KEEP_LOGS`` is set. ``view=PORT`` (``--view``) serves the run to the Foxglove app
for its duration: ``assist view`` as a child process (:mod:`assist_bringup.live_view.child`),
started before the nodes, stopped after them.
"""
from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import yaml

from .description import load_graph
from assist_common.params.registry import Scenario, flatten, scenario_tree, _walk
from assist_common.middleware import discovery_label, transport_env
from assist_common.results import finalize
from .processes import NodeProcess, allocate_domain_id

START_DELAY_S = 3.0      # from every node up to task time 0 (DDS discovery of the streams can take > 1 s on a loaded machine)
UP_TIMEOUT_S = 90.0      # every node discovered within this
STOP_MARGIN_S = 5.0      # past the scenario's time limit
CTRL_C_STOP_S = 3.0      # Ctrl-C: how long the graph has to say 'stopped' before it is shut down


class GraphError(RuntimeError):
    pass


def _overrides(scen: Scenario) -> dict:
    """The --set overrides: where the validated params differ from the scenario file."""
    base = dict(_walk(scenario_tree(scen.task, scen.name)))
    return {k: v for k, v in flatten(scen.params).items() if base.get(k) != v}


def _params_file(scen: Scenario, folder: Path) -> Path:
    """A ROS 2 parameters file (``/**: ros__parameters``) with scenario and overrides.
    Values that are not plain ROS types (nested lists, null) go as YAML strings,
    as :func:`assist_common.ros_params.declare_scenario` declares them."""
    from assist_common.ros_params import _ros_value
    params: dict = {'scenario': scen.name}
    for key, value in _overrides(scen).items():
        params[key] = _ros_value(value)[0]
    path = folder / 'params.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': params}}))
    return path


def _log(msg: str) -> None:
    print(f'[assist run] {msg}', file=sys.stderr, flush=True)


def controller_status(listener, controller: str):
    """The controller's latest :class:`~assist_common.task_status.TaskStatus` on
    /diagnostics (its status named after the node, namespaced or not), or None."""
    from assist_common.diagnostics import task_status_of
    for _, msg in reversed(listener.snapshot('/diagnostics')):
        for st in msg.status:
            if st.name == controller or st.name.endswith('/' + controller):
                status = task_status_of(st)
                if status is not None:
                    return status
    return None


def start_publisher(listener):
    """The latched /assist/start publisher, on the listener's node (keep it for the run:
    late joiners get the start from it)."""
    from std_msgs.msg import Header
    from assist_common import qos, topics
    return listener.publisher(Header, topics.START, qos.LATCHED)


def stop_publisher(listener):
    """The latched /assist/stop publisher of the run (Ctrl-C stops the graph with it)."""
    from std_msgs.msg import Header
    from assist_common import qos, topics
    return listener.publisher(Header, topics.STOP, qos.LATCHED)


def _stop_on_interrupt(listener, pub) -> None:
    from ..stop_command import stop_graph
    _log('Ctrl-C: stopping the graph (/assist/stop) before shutting it down (Ctrl-C again: at once)')
    stopped, pending = stop_graph(listener, pub, timeout_s=CTRL_C_STOP_S, discover_s=1.0, settle_s=0.5)
    _log(f'stopped: {", ".join(stopped) or "none"}'
         + (f'; not stopped in {CTRL_C_STOP_S:g} s: {", ".join(pending)}' if pending else ''))


def publish_start(listener, pub, delay_s: float = START_DELAY_S) -> float:
    """Publish /assist/start (frame ``world``) stamped ``delay_s`` from now (the
    listener node's clock); returns the stamp [s], task time 0."""
    from assist_common.ros_msgs import WORLD, header
    t0 = listener.node.get_clock().now().nanoseconds * 1e-9 + delay_s
    pub.publish(header(t0, WORLD))
    return t0


def run(scen: Scenario, bag: str | None = None, as_json: bool = False, view: int | None = None) -> int:
    from . import metrics as graph_metrics
    from .topic_listener import TopicListener

    graph = load_graph(scen.task)
    nodes = graph.active_nodes(scen.params)
    from .executables import resolve
    for n in nodes:
        try:
            resolve(n.package, n.executable)
        except LookupError as exc:
            print(f'assist: {exc}', file=sys.stderr)
            return 2
    if 'ROS_DOMAIN_ID' in os.environ:
        did = int(os.environ['ROS_DOMAIN_ID'])
    else:
        did = allocate_domain_id()
        os.environ['ROS_DOMAIN_ID'] = str(did)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.update(transport_env(os.environ))
    work = Path(tempfile.mkdtemp(prefix=f'assist-run-{scen.task}-'))
    params_file = _params_file(scen, work)
    extra = ['--params-file', str(params_file)]
    procs: list[NodeProcess] = []
    recorder = None
    viewer = None
    ok = False
    topics = graph_metrics.topics(scen.task)
    listener = TopicListener(topics, latched=graph_metrics.LATCHED_TOPICS, name='assist_run')
    start_pub = start_publisher(listener)   # early, so every node's subscription matches it
    stop_pub = stop_publisher(listener)
    try:
        _log(f'{scen.task}/{scen.name} on ROS_DOMAIN_ID={did} '
             f'({discovery_label(os.environ)}); logs in {work}')
        if view is not None:   # `assist view` as a child process for the run (live_view.child)
            from ..live_view.child import ViewProcess
            viewer = ViewProcess(view, did)
            if not viewer.wait_serving():
                raise GraphError('--view: assist view did not start (its output is above)')
        if bag:
            bag_dir = Path(bag)
            if bag_dir.exists():
                raise GraphError(f'--bag {bag}: folder exists (rosbag2 refuses to overwrite too)')
            recorder = NodeProcess('assist_bringup', 'recorder', {'bag_dir': str(bag_dir.resolve())},
                                   domain_id=did, log_dir=work)
        human = [n for n in nodes if n.package == 'human_sim']
        others = [n for n in nodes if n.package != 'human_sim']

        def start(n, params=None):
            p = NodeProcess(n.package, n.executable, {**n.params, **(params or {})}, domain_id=did,
                            extra_args=extra + [a for k, v in n.remappings.items() for a in ('-r', f'{k}:={v}')],
                            log_dir=work, nice=n.nice, rt_priority=n.realtime_priority)
            procs.append(p)
            return p

        for n in others:
            start(n)
        for n in human:
            start(n, {'publish_start': False})   # the run publishes /assist/start; human_sim follows it
        _wait_up(listener, [n.node_name for n in nodes] + (['recorder'] if recorder else []),
                 procs + ([recorder] if recorder else []))
        t_start = publish_start(listener, start_pub)
        if not listener.wait_for('/assist/start', 1, 30):
            raise GraphError('/assist/start not heard back from the DDS graph')
        _log(f'/assist/start published: task time 0 in {START_DELAY_S:.1f} s (stamp {t_start:.3f})')
        t_limit = scen.params.time_limit_s + START_DELAY_S + STOP_MARGIN_S
        t0 = time.monotonic()
        status = None
        try:
            while time.monotonic() - t0 < t_limit:
                for p in procs + ([recorder] if recorder else []):
                    if not p.alive():
                        raise GraphError(f'node {p.name} exited with code {p.proc.returncode}:\n{p.log_tail()}')
                status = controller_status(listener, graph.controller)
                if status is not None and status.state.terminal:
                    break
                time.sleep(0.05)
        except KeyboardInterrupt:
            _stop_on_interrupt(listener, stop_pub)
            raise
        state = status.state.value if status is not None else None
        values = dict(status.values) if status is not None else {}
        time.sleep(0.3)  # last messages in flight
        _log(f'controller state: {state} after {time.monotonic() - t0:.1f} s')
        metrics = graph_metrics.compute(scen, listener, state, values, graph.controller)
        metrics = finalize(scen.task, scen.name, scen.params.dt, metrics)
        metrics['domain_id'] = did
        ok = True
    except GraphError as exc:
        print(f'assist: {exc}', file=sys.stderr)
        return 2
    finally:
        for p in reversed(procs):
            p.stop()
        if recorder is not None:
            rc = recorder.stop(timeout=15)
            if rc not in (0, -2, 130) and ok:
                print(f'assist: recorder exited with {rc}:\n{recorder.log_tail()}', file=sys.stderr)
        listener.close()
        if viewer is not None:
            viewer.stop()
        if ok and metrics.get('success') and not os.environ.get('ASSIST_KEEP_LOGS'):
            shutil.rmtree(work, ignore_errors=True)
        elif ok:
            _log(f'node logs kept in {work}')
    if bag:
        metrics['bag'] = str(Path(bag).resolve())
        (Path(bag) / 'metrics.json').write_text(json.dumps(metrics, indent=2))
    if as_json:
        print(json.dumps(metrics))
    else:
        for k, v in metrics.items():
            print(f'{k:<24} {v}')
    return 0 if metrics['success'] else 1


def _wait_up(listener, names: list[str], procs: list[NodeProcess]) -> None:
    end = time.monotonic() + UP_TIMEOUT_S
    missing = set(names)
    while time.monotonic() < end:
        for p in procs:
            if not p.alive():
                raise GraphError(f'node {p.name} exited with code {p.proc.returncode} during start-up:\n'
                                 f'{p.log_tail()}')
        missing = set(names) - set(listener.node_names())
        if not missing:
            return
        time.sleep(0.1)
    raise GraphError(f'nodes not up after {UP_TIMEOUT_S:.0f} s: {sorted(missing)}')
