"""``assist run --view``: ``assist view`` as a child process for the run's duration.

A child, not a thread of the run: the run's own listener (which measures the graph from
its 500 Hz topics) keeps its interpreter to itself, and the viewer runs at ``nice`` 10
(``ASSIST_NICE``), below every node of the graph, when a client pulls data. It joins the
run's domain (:func:`assist_bringup.graph.processes.ros_env`), in a process group of its own;
its output goes to the caller's stderr, one ``[assist view]`` line at a time (stdout stays
the run's: ``--json`` keeps its last line). :meth:`ViewProcess.wait_serving` waits for the
banner's URL; :meth:`ViewProcess.stop` sends SIGINT (SIGKILL after ``timeout``).
"""
from __future__ import annotations

import subprocess
import sys
import threading

from ..graph import process_group
from ..graph.processes import ros_env
from .recipe import served_url

VIEW_NICE = 10


class ViewProcess:
    def __init__(self, port: int, domain_id: int, throttle_hz: float | None = None, out=None):
        cmd = [sys.executable, '-m', 'assist_bringup.cli', 'view', '--port', str(int(port)), '--quiet']
        if throttle_hz is not None:
            cmd += ['--throttle-hz', str(throttle_hz)]
        env = ros_env(domain_id)
        env['ASSIST_NICE'] = str(VIEW_NICE)
        self._out = out or sys.stderr
        self.url: str | None = None
        self._serving = threading.Event()
        self.proc = process_group.start(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                        text=True)
        self._reader = threading.Thread(target=self._forward, name='assist_view_output', daemon=True)
        self._reader.start()

    def _forward(self) -> None:
        for line in self.proc.stdout:
            line = line.rstrip('\n')
            if self.url is None:
                self.url = served_url(line)
                if self.url is not None:
                    self._serving.set()
            print(f'[assist view] {line}', file=self._out, flush=True)
        self._serving.set()   # the process ended: stop waiting

    def wait_serving(self, timeout: float = 30.0) -> bool:
        """True once the server prints its URL; False if it exits first or ``timeout`` passes."""
        self._serving.wait(timeout)
        return self.url is not None

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout: float = 5.0) -> int:
        rc = process_group.stop(self.proc, timeout)
        self._reader.join(2.0)
        return rc
