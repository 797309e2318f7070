"""ros2 launch assist_bringup dressing.launch.py scenario:=NAME

Starts the dressing task graph described in config/graphs/dressing.yaml (the same
description `assist run dressing` reads).
"""
from assist_bringup.graph.launch_description import task_launch_description


def generate_launch_description():
    return task_launch_description('dressing')
