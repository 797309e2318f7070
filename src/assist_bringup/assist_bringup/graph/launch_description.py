"""Builds a ``launch`` description from a task graph (config/graphs/<task>.yaml).

:func:`node_specs` turns the graph description into the keyword arguments of one
``launch_ros.actions.Node`` per active node (no launch import, so it is tested without a
ROS install); :func:`task_launch_description` wraps them for ``ros2 launch`` (``launch``
and ``launch_ros`` are not on PyPI).

What the description adds to each node:
- ``parameters``: ``scenario``, ``use_sim_time`` and the graph entry's ``params``;
  human_sim also gets ``publish_start: true`` (under ``ros2 launch`` nothing else publishes
  ``/assist/start``; ``assist run`` passes false and publishes it itself).
- ``additional_env``: ``ASSIST_NICE`` = the entry's ``nice`` when not 0, applied by the node
  itself (:func:`assist_common.node_main.spin_node`), and ``ASSIST_RT_PRIORITY`` = its
  ``realtime_priority`` when not 0 (its control loop's thread applies it), exactly as under
  ``assist run``.
"""
from __future__ import annotations

from typing import Any

from .description import graph_env, load_graph
from assist_common.params.registry import SCENARIOS, load_scenario

START_PUBLISHER = 'human_sim'   # the package whose node publishes /assist/start under ros2 launch


def node_specs(task: str, scenario: str, use_sim_time: bool = False) -> list[dict[str, Any]]:
    """``launch_ros.actions.Node`` keyword arguments, one dict per active node, in order."""
    params = load_scenario(task, scenario).params
    out = []
    for n in load_graph(task).active_nodes(params):
        ros_params: dict[str, Any] = {'scenario': scenario, 'use_sim_time': use_sim_time}
        if n.package == START_PUBLISHER:
            ros_params['publish_start'] = True
        ros_params.update(n.params)
        spec: dict[str, Any] = dict(package=n.package, executable=n.executable, name=n.node_name,
                                    parameters=[ros_params], remappings=list(n.remappings.items()),
                                    output='screen')
        env = graph_env(n)
        if env:
            spec['additional_env'] = env
        out.append(spec)
    return out


def task_launch_description(task: str):
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    def nodes(context):
        scenario = LaunchConfiguration('scenario').perform(context)
        use_sim_time = LaunchConfiguration('use_sim_time').perform(context) == 'true'
        return [Node(**spec) for spec in node_specs(task, scenario, use_sim_time)]

    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value=SCENARIOS[task][0],
                              description=' | '.join(SCENARIOS[task])),
        DeclareLaunchArgument('use_sim_time', default_value='false'),
        OpaqueFunction(function=nodes),
    ])
