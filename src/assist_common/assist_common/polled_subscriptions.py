"""Subscriptions that a control loop reads itself, at the start of its tick, instead of the executor.

Why: under ``rclpy``'s Python executor every delivered message costs a wake-up of the
executor thread, a rebuilt wait set and a task - about 0.2-0.3 ms of CPU here - and takes the
GIL from the loop thread. ``ik_node`` reads ``/joint_states`` at 500 Hz and ``ur_mock`` its
commands at 500 Hz; ``slosh_mpc`` reads the 500 Hz glass state for a 100 Hz loop. Taken by the
loop, a pending message costs one ``take`` (C) and the callback, and nothing at all between
ticks (as ros2_control's controllers read a realtime buffer in ``update()``).

:class:`PolledSubscriptions` creates ordinary subscriptions (visible in ``ros2 node info``,
matched, QoS as given) in a callback group the executor never waits on, and
:meth:`PolledSubscriptions.take_all` hands every message pending on each of them, oldest first,
to its callback in the calling thread. Callbacks keep their executor-style signature
``cb(msg)``; a node's tick calls ``take_all()`` first, so a message refused by its callback
holds that very tick. A message waits at most one loop period in the middleware queue (the
subscription's QoS depth bounds how many wait); its age at use is still measured from its stamp.
The executor keeps timers, services and parameter services.
"""
from __future__ import annotations

from typing import Any, Callable

from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node


class NotInExecutor(CallbackGroup):
    """A callback group whose entities no executor waits on (``can_execute`` is False)."""

    def can_execute(self, entity) -> bool:
        return False

    def beginning_execution(self, entity) -> bool:
        return False

    def ending_execution(self, entity) -> None:
        pass


class PolledSubscriptions:
    def __init__(self, node: Node, max_per_take: int = 50):
        self.node = node
        self.group = NotInExecutor()
        self.max_per_take = int(max_per_take)
        self._subs: list[tuple[Any, bool]] = []
        self.taken = 0

    def create(self, msg_type, topic: str, callback: Callable[..., None], qos_profile, with_info: bool = False,
               raw: bool = False):
        """A subscription like ``node.create_subscription(msg_type, topic, callback, qos)``,
        read only by :meth:`take_all`. ``with_info``: the callback is ``cb(msg, info)`` with
        the middleware's ``info`` dict (``source_timestamp``, ``received_timestamp``: ns of
        the system clock). ``raw``: the callback gets the serialized message (bytes), read
        with :mod:`assist_common.ros_msgs`' ``read_*`` (no message object built)."""
        sub = self.node.create_subscription(msg_type, topic, callback, qos_profile, callback_group=self.group,
                                            raw=raw)
        # What a take needs, looked up once: ``Subscription.handle`` and the attribute reads
        # cost more than the take itself (a tick of ik_node takes from 11 subscriptions).
        self._subs.append((sub.handle, sub.msg_type, sub.raw, callback, with_info))
        return sub

    def take_all(self) -> int:
        """Run the callback of every pending message (at most ``max_per_take`` per
        subscription, oldest first); returns how many were taken."""
        n = 0
        for handle, msg_type, raw, callback, with_info in self._subs:
            for _ in range(self.max_per_take):
                with handle:             # not destroyed while taking
                    got = handle.take_message(msg_type, raw)
                if got is None:
                    break
                n += 1
                if with_info:
                    callback(got[0], got[1])
                else:
                    callback(got[0])
        self.taken += n
        return n
