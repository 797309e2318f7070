"""Builds a ``launch`` description from a task graph (config/graphs/<task>.yaml).

Only used on a full ROS 2 install (``launch`` and ``launch_ros`` are not on
PyPI); everything it reads is tested through :mod:`assist_bringup.graph`.
"""
from __future__ import annotations

from .graph import load_graph
from assist_common.params.registry import SCENARIOS, load_scenario


def task_launch_description(task: str):
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    def nodes(context):
        scenario = LaunchConfiguration('scenario').perform(context)
        use_sim_time = LaunchConfiguration('use_sim_time').perform(context) == 'true'
        params = load_scenario(task, scenario).params
        out = []
        for n in load_graph(task).active_nodes(params):
            out.append(Node(package=n.package, executable=n.executable, name=n.node_name,
                            parameters=[{'scenario': scenario, 'use_sim_time': use_sim_time, **n.params}],
                            remappings=list(n.remappings.items()), output='screen'))
        return out

    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value=SCENARIOS[task][0],
                              description=' | '.join(SCENARIOS[task])),
        DeclareLaunchArgument('use_sim_time', default_value='false'),
        OpaqueFunction(function=nodes),
    ])
