"""ros2 launch assist_bringup feeding.launch.py scenario:=NAME

Starts the feeding task graph described in config/graphs/feeding.yaml (the same
description `assist run feeding` reads).
"""
from assist_bringup.graph.launch_description import task_launch_description


def generate_launch_description():
    return task_launch_description('feeding')
