"""Decode bag messages into rclpy message objects, for computing metrics from a bag.

``decoded_messages(path, topics)`` → ``{topic: [(log_time_s, msg), ...]}``: the
same ``(time, msg)`` pairs the test Listener (``assist_bringup.testing``) collects,
with the message class found from the schema name (``pkg/msg/Type``) and the
CDR bytes turned into a message by ``rclpy.serialization.deserialize_message``.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable

from .reader import BagError, open_bag


@lru_cache(maxsize=None)
def message_class(type_name: str) -> type:
    """The Python message class of ``pkg/msg/Type`` (raises BagError when not installed)."""
    import importlib

    from .msgdefs import UnknownMessageType, split_type
    try:
        pkg, kind, name = split_type(type_name)
        return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
    except (AttributeError, ModuleNotFoundError, UnknownMessageType) as exc:
        raise BagError(f"unknown message type '{type_name}': {exc}") from None


def decoded_messages(path: str | Path, topics: Iterable[str] | None = None) -> dict[str, list[tuple[float, Any]]]:
    """Every readable message of the bag as ``(log_time_s, msg)`` per topic."""
    from rclpy.serialization import deserialize_message
    out: dict[str, list[tuple[float, Any]]] = {}
    for m in open_bag(path).messages(topics):
        out.setdefault(m.topic, []).append((m.log_time_ns * 1e-9, deserialize_message(m.data, message_class(m.type))))
    return out
