"""Helpers for tests that run real nodes as separate processes over Fast DDS.

Production code does not import this module: the process handling lives in
:mod:`assist_bringup.graph.processes`, re-exported here with the test's topic recorder.

- :func:`isolated_domain`, :class:`NodeProcess`: see :mod:`assist_bringup.graph.processes`.
- :class:`Listener` (:class:`assist_bringup.graph.topic_listener.TopicListener`) records
  every message of the topics it is given, with receive times.
"""
from .graph.processes import NodeProcess, allocate_domain_id, isolated_domain, ros_env
from .graph.topic_listener import TopicListener as Listener

__all__ = ['allocate_domain_id', 'ros_env', 'isolated_domain', 'NodeProcess', 'Listener']
