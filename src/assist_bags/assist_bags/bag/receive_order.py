"""Messages taken poll by poll from several readers, released in receive-time order.

The recorder's receive thread takes, every poll, what each subscription holds, one topic
after the other. A message received at time ``t`` on topic A is taken in poll ``k`` if A
is taken after ``t``, else in poll ``k + 1``; since every topic of poll ``k`` is taken
after the poll began at ``b_k``, every message with ``t < b_k`` has been taken by the end
of poll ``k``. So after poll ``k`` the messages with ``t < b_k - margin`` are released,
sorted by ``t``, and the rest are held for the next poll: the released stream is in
receive-time order and each message waits at most about one poll more. ``margin`` covers
the moment between DDS stamping a message received and the message being takeable.
Times are ns of one clock (the system clock of the DDS receive timestamps).
No ROS import here.
"""
from __future__ import annotations

from bisect import bisect_left
from operator import itemgetter

_TIME = itemgetter(2)   # messages are (topic, data, receive_ns, publish_ns)


class ReceiveOrder:
    """Holds the recently received messages of a poll until no earlier one can still come."""

    def __init__(self, margin_ns: int = 2_000_000):
        self.margin_ns = int(margin_ns)
        self.held: list[tuple] = []

    def release(self, taken: list[tuple], poll_began_ns: int, final: bool = False) -> list[tuple]:
        """Add one poll's ``taken`` messages; return, sorted by receive time, those received
        before ``poll_began_ns - margin_ns`` (with ``final``, all of them)."""
        batch = self.held + taken if self.held else list(taken)
        if not batch:
            return []
        batch.sort(key=_TIME)
        if final:
            self.held = []
            return batch
        cut = bisect_left(batch, poll_began_ns - self.margin_ns, key=_TIME)
        self.held = batch[cut:]
        return batch[:cut]
