"""The node under test: one node alone in its own process, restarted when it ends or sticks.

Started as :class:`assist_bringup.graph.processes.NodeProcess` in the ROS domain of the
caller (:func:`assist_bringup.graph.processes.isolated_domain`), one log directory per run;
where the node has a task start the player latches a new ``/assist/start`` for each run.
:meth:`NodeUnderTest.sigterm` is the case of its own at the end of a session: SIGTERM to
the node's process group, its exit code within ``EXIT_TIMEOUT_S``.
"""
from __future__ import annotations

import math
import os
import signal
from pathlib import Path

from .catalog import Session
from .player import Player
from .windows import now_s

EXIT_TIMEOUT_S = 10.0
TRACEBACK = 'Traceback (most recent call last)'


class NodeUnderTest:
    def __init__(self, session: Session, player: Player, world, log_dir: Path, extra: dict | None = None):
        self.session, self.player, self.world, self.log_dir = session, player, world, log_dir
        self.params = {'scenario': session.scenario, **session.params, **(extra or {})}
        self.proc = None
        self.runs = 0
        self.started_at = -math.inf

    def start(self) -> None:
        from ..graph.processes import NodeProcess
        self.runs += 1
        log_dir = self.log_dir / f'run{self.runs}'
        log_dir.mkdir(parents=True, exist_ok=True)
        self.started_at = now_s()
        self.proc = NodeProcess(self.session.package, self.session.executable, self.params,
                                domain_id=int(os.environ.get('ROS_DOMAIN_ID', '0')), log_dir=log_dir)
        if self.session.publishes_start:
            self.player.publish_start(now_s())

    def alive(self) -> bool:
        return self.proc is not None and self.proc.alive()

    def restart(self) -> None:
        self.stop_quietly()
        if hasattr(self.world, 'restart'):
            self.world.restart()
        self.start()

    def stop_quietly(self) -> None:
        if self.proc is not None:
            self.proc.stop(timeout=5.0)

    def sigterm(self) -> tuple[int | None, str]:
        p = self.proc
        if p is None or not p.alive():
            return (None if p is None else p.proc.returncode), (p.log_tail(40) if p else '')
        from ..graph import process_group
        rc = process_group.interrupt(p.proc, signal.SIGTERM, EXIT_TIMEOUT_S)
        tail = p.log_tail(40)
        p.stop(timeout=2.0)
        return rc, tail
