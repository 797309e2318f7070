"""ros2 launch assist_bringup transport.launch.py scenario:=NAME

Starts the transport task graph described in config/graphs/transport.yaml (the same
description `assist run transport` reads).
"""
from assist_bringup.graph.launch_description import task_launch_description


def generate_launch_description():
    return task_launch_description('transport')
