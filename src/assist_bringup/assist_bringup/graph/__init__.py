"""A task's graph as separate node processes: its description, running and measuring it.

- :mod:`.description`: the graph of a task (``config/graphs/TASK.yaml``): nodes, their
  parameters, scheduling; no ROS import.
- :mod:`.launch_description`: the same nodes for ``ros2 launch``.
- :mod:`.executables`: ``PACKAGE EXE`` to the entry point ``assist node`` calls.
- :mod:`.process_group`: start a child in a process group of its own and stop the group.
- :mod:`.processes`: ROS domains and :class:`~.processes.NodeProcess` (one node, one process).
- :mod:`.topic_listener`: records the graph's topics with receive times.
- :mod:`.run`: ``assist run`` (start, measure, stop); :mod:`.metrics`: the task's figures
  from the recorded topics; :mod:`.sweep`: ``assist sweep`` over tasks and options.
"""
