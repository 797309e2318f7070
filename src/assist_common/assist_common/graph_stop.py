"""Whether an operator's stop holds a node (no ROS): ``/assist/stop`` and ``~/resume``.

A stop is a ``std_msgs/Header`` on ``/assist/stop``, published reliable and transient local
(``assist stop``), so a controller that joins late still hears it. Because the topic is
latched, a stop published for an earlier run could reach a node of a later one: a stop
stamped before the node came up (``started_s``, the node clock when it was built) or before
its last resume is ignored, and said so. Any other stop holds the node from its next tick
on until :meth:`StopLatch.resume` (the node's ``~/resume`` service, ``std_srvs/Trigger``).
A stop whose stamp is not finite is obeyed (a request to stand still is never refused for
its stamp).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

STOPPED_REASON = 'stopped by /assist/stop (call ~/resume to go on)'


@dataclass
class StopLatch:
    started_s: float
    stopped_at: float | None = None     # stamp of the stop that holds the node
    resumed_at: float | None = None     # node clock of the last resume
    ignored: int = 0                    # stops older than the run (or the last resume)

    @property
    def stopped(self) -> bool:
        return self.stopped_at is not None

    @property
    def reason(self) -> str | None:
        """The hold reason while stopped, else None."""
        return STOPPED_REASON if self.stopped else None

    def on_stop(self, stamp_s: float) -> bool:
        """A stop stamped ``stamp_s`` [s, node clock]: True when it holds the node, False when
        it belongs to an earlier run (or came before the last resume)."""
        if math.isfinite(stamp_s):
            since = self.started_s if self.resumed_at is None else max(self.started_s, self.resumed_at)
            if stamp_s < since:
                self.ignored += 1
                return False
        if self.stopped_at is None:
            self.stopped_at = stamp_s
        return True

    def resume(self, now_s: float) -> bool:
        """Lift the stop at ``now_s``; False when there was none."""
        was = self.stopped
        self.stopped_at = None
        self.resumed_at = now_s
        return was
