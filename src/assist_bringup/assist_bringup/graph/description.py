"""Task graph descriptions: which nodes run for a task, with which parameters.

Written once per task in ``config/graphs/<task>.yaml`` and read by both front
ends: the Python launch files (``ros2 launch assist_bringup <task>.launch.py``)
and ``assist run``. No ROS imports here.

Each node entry: ``package``, ``executable``, optional ``name``, ``params``
(extra ROS parameters on top of ``scenario``), ``remappings`` (``from: to``) and
``when`` (a dotted boolean scenario key; the node runs only if it is true, e.g.
the hand tracker when ``planner.use_tracker``) and ``nice`` (scheduling priority, an
increment as ``nice -n N`` takes: negative for control loops with deadlines; ``assist run``
and the launch files both pass it to the node as the environment variable ``ASSIST_NICE``,
which :func:`assist_common.node_main.spin_node` applies when permitted) and
``realtime_priority`` (1..99: the node's control-loop thread asks for ``SCHED_FIFO`` at it,
passed as ``ASSIST_RT_PRIORITY``; :mod:`assist_common.control_loop`; the node's executor
thread then runs at priority 1). Priorities follow the rates, highest for the hardware side,
as ros2_control runs its loop at 50: ur_mock and glass_plant 50, ik_node 45, slosh_mpc 40, the
100 Hz planners, imitation controller and hand tracker 30, the simulated person 20. Every loop
of a graph is real-time: with the planners left normal, a recorded feeding run had their
ticks up to 2.6 periods late behind the recorder. ``controller`` names the node whose ``/diagnostics`` task state ends the run.

The task starts on the latched ``/assist/start``: ``assist run`` publishes it (human_sim
runs with ``publish_start:=false`` and follows it); under ``ros2 launch`` human_sim
publishes it (``publish_start:=true``).
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any, Optional

import yaml
from pydantic import BaseModel, ConfigDict, Field

from assist_common.params.registry import SCENARIOS, ParamError, flatten


class GraphNode(BaseModel):
    model_config = ConfigDict(extra='forbid', strict=True)
    package: str
    executable: str
    name: Optional[str] = None
    params: dict[str, Any] = Field(default_factory=dict)
    remappings: dict[str, str] = Field(default_factory=dict)
    when: Optional[str] = None
    nice: int = Field(default=0, ge=-20, le=19)
    realtime_priority: int = Field(default=0, ge=0, le=99)   # 0: normal scheduling

    @property
    def node_name(self) -> str:
        return self.name or self.executable


class TaskGraph(BaseModel):
    model_config = ConfigDict(extra='forbid', strict=True)
    task: str
    controller: str
    nodes: list[GraphNode]
    metrics_topics: list[str] = Field(default_factory=list)

    def active_nodes(self, params) -> list[GraphNode]:
        """Nodes that run for these scenario parameters (``when`` evaluated)."""
        flat = flatten(params) if params is not None else {}
        out = []
        for n in self.nodes:
            if n.when is not None:
                if n.when not in flat:
                    raise ParamError(f'graph {self.task}', n.when, 'unknown key in `when`')
                if not flat[n.when]:
                    continue
            out.append(n)
        return out


def graph_env(node: GraphNode) -> dict[str, str]:
    """The environment a node gets from its entry: ``ASSIST_NICE``, ``ASSIST_RT_PRIORITY``."""
    env = {}
    if node.nice:
        env['ASSIST_NICE'] = str(node.nice)
    if node.realtime_priority:
        env['ASSIST_RT_PRIORITY'] = str(node.realtime_priority)
    return env


def graph_path(task: str) -> Path:
    return Path(str(resources.files('assist_bringup'))) / 'config' / 'graphs' / f'{task}.yaml'


def load_graph(task: str) -> TaskGraph:
    if task not in SCENARIOS:
        raise ParamError('TASK', '', f'unknown task {task!r}; valid: ' + ', '.join(SCENARIOS))
    path = graph_path(task)
    try:
        g = TaskGraph.model_validate(yaml.safe_load(path.read_text()))
    except Exception as exc:
        raise ParamError(str(path), '', f'invalid graph description: {exc}') from None
    if g.task != task:
        raise ParamError(str(path), 'task', f'says {g.task!r}, expected {task!r}')
    if g.controller not in [n.node_name for n in g.nodes]:
        raise ParamError(str(path), 'controller', f'{g.controller!r} is not one of the nodes')
    return g
