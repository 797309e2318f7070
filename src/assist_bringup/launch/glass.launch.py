"""ros2 launch assist_bringup glass.launch.py scenario:=NAME

Starts the glass task graph described in config/graphs/glass.yaml (the same
description `assist run glass` reads).
"""
from assist_bringup.graph.launch_description import task_launch_description


def generate_launch_description():
    return task_launch_description('glass')
