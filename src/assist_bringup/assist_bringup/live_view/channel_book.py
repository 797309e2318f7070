"""Which graph topics the live view serves, and which it reads: plain bookkeeping.

No ROS and no Foxglove here; :mod:`assist_bringup.live_view.server` feeds it the graph
(topic → type names of the topics that have publishers) at each discovery round and the
set of channels some client is subscribed to at each tick, and does what it answers.

Rules:

- a topic is *served* (advertised as a channel) when it has a publisher and the topic
  filter takes it: with no patterns every topic but hidden ones (a name part starting
  with ``_``); with patterns (exact names or shell patterns, ``/human/*``) exactly the
  matching ones, hidden or not;
- a served topic is withdrawn after :attr:`ChannelBook.gone_rounds` discovery rounds in a
  row without a publisher (one round's miss is not enough: the graph cache can lag a
  restarting node), and re-advertised (withdrawn, then added) when its type changes;
- a topic whose type cannot be served (no message definition installed) is refused once
  and not tried again while it keeps that type;
- a served topic is *read* (has a ROS reader) exactly while some client subscribes to its
  channel (:func:`readers_to_change`);
- the reader is latched (transient local, reliable) when every publisher offers transient
  local and reliable — then a late reader still gets the last sample, as ``/robot_description``
  needs — and a best-effort, volatile stream reader otherwise, which matches reliable and
  best-effort writers alike and asks nothing (no acknowledgements) of the graph's writers.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field
from typing import Iterable, Mapping


def hidden(name: str) -> bool:
    """A ROS hidden topic: some part of the name starts with ``_``."""
    return any(part.startswith('_') for part in name.split('/'))


class TopicFilter:
    """``--topics``: exact names or shell patterns; empty = every topic that is not hidden."""

    def __init__(self, patterns: Iterable[str] | None = None):
        self.patterns = tuple(p for p in (patterns or ()) if p)

    def __call__(self, name: str) -> bool:
        if not self.patterns:
            return not hidden(name)
        return any(name == p or fnmatch.fnmatchcase(name, p) for p in self.patterns)


@dataclass(frozen=True)
class Changes:
    """One discovery round's outcome: channels to open (topic, type), and to close."""
    added: tuple[tuple[str, str], ...] = ()
    removed: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.added or self.removed)


@dataclass
class ChannelBook:
    """The served topics (topic → type) across discovery rounds."""
    topic_filter: TopicFilter = field(default_factory=TopicFilter)
    gone_rounds: int = 2
    served: dict[str, str] = field(default_factory=dict)
    refused: dict[str, tuple[str, str]] = field(default_factory=dict)   # topic -> (type, why)
    _missing: dict[str, int] = field(default_factory=dict)

    def update(self, graph: Mapping[str, str]) -> Changes:
        """``graph``: topic → type of every topic that has a publisher now. Returns what
        to open and close; :meth:`refuse` takes back an ``added`` topic that cannot be served."""
        added: list[tuple[str, str]] = []
        removed: list[str] = []
        for name, kind in sorted(graph.items()):
            if not self.topic_filter(name):
                continue
            self._missing.pop(name, None)
            if name in self.refused and self.refused[name][0] == kind:
                continue
            self.refused.pop(name, None)
            old = self.served.get(name)
            if old == kind:
                continue
            if old is not None:
                removed.append(name)
            self.served[name] = kind
            added.append((name, kind))
        for name in sorted(set(self.served) - set(graph)):
            self._missing[name] = self._missing.get(name, 0) + 1
            if self._missing[name] >= self.gone_rounds:
                del self.served[name]
                del self._missing[name]
                removed.append(name)
        return Changes(tuple(added), tuple(removed))

    def refuse(self, name: str, why: str) -> None:
        """``name`` (just added) cannot be served with its type: forget it until the type changes."""
        kind = self.served.pop(name, None)
        if kind is not None:
            self.refused[name] = (kind, why)


def readers_to_change(demanded: Iterable[str], reading: Iterable[str]) -> tuple[list[str], list[str]]:
    """(topics to open a reader for, topics whose reader to close): read exactly what some
    client subscribes to."""
    want, have = set(demanded), set(reading)
    return sorted(want - have), sorted(have - want)


def reads_latched(offered: Iterable[tuple[bool, bool]]) -> bool:
    """``offered``: (reliable, transient_local) of each publisher. True: read the topic
    latched (transient local, reliable); False: best-effort, volatile."""
    offered = list(offered)
    return bool(offered) and all(rel and tl for rel, tl in offered)
