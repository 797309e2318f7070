"""Node processes and ROS domains for a graph run (``assist run``, ``make demo``, tests).

- :func:`allocate_domain_id` takes a ``ROS_DOMAIN_ID`` no other run on this machine
  holds (a lock file per id); :func:`isolated_domain` sets it, with localhost-only
  discovery, for a block. :func:`ros_env` is a node's environment: that domain, localhost
  discovery unless the caller chose, and the transport of :mod:`assist_common.middleware`
  (UDP, no shared memory).
- :class:`NodeProcess` starts ``assist node PACKAGE EXE --ros-args ...`` in its own
  process (as ``ros2 run`` would), in its own process group, with its log kept. Its
  ``nice`` (the graph description's) goes to the node as ``ASSIST_NICE`` in the process
  environment, which :func:`assist_common.node_main.spin_node` applies (as the launch files
  pass it); 0 leaves the variable out, so the node runs at the caller's priority. Its
  ``rt_priority`` (the graph's ``realtime_priority``) goes as ``ASSIST_RT_PRIORITY``: the
  node's control-loop thread asks for SCHED_FIFO at it (:mod:`assist_common.control_loop`).
  On Linux the node gets SIGTERM when the thread that started it dies (``PR_SET_PDEATHSIG``),
  however it dies: a runner killed with SIGKILL (``subprocess.run`` does that to its child on
  Ctrl-C) leaves no node running.
"""
from __future__ import annotations

import fcntl
import os
import signal
import subprocess
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from assist_common.middleware import transport_env

from . import process_group

_LOCKS: list = []
_PR_SET_PDEATHSIG = 1


def _load_prctl():
    if not sys.platform.startswith('linux'):
        return None
    try:
        import ctypes
        return ctypes.CDLL('libc.so.6', use_errno=True).prctl
    except (OSError, AttributeError):
        return None


_PRCTL = _load_prctl()   # resolved here: the child after fork only calls it (no import, no lock)


def _die_with_parent() -> None:
    """preexec_fn of a node: SIGTERM when the parent thread exits."""
    _PRCTL(_PR_SET_PDEATHSIG, int(signal.SIGTERM))


def allocate_domain_id(lo: int = 20, hi: int = 100) -> int:
    """A domain id in [lo, hi) locked for this process's lifetime."""
    lock_dir = Path(tempfile.gettempdir()) / 'assist-domains'
    lock_dir.mkdir(exist_ok=True)
    start = os.getpid() % (hi - lo)
    for i in range(hi - lo):
        did = lo + (start + i) % (hi - lo)
        f = open(lock_dir / f'{did}.lock', 'w')
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _LOCKS.append(f)
        return did
    raise RuntimeError('no free ROS domain id')


def ros_env(domain_id: int) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env.update(transport_env(env))
    env['PYTHONUNBUFFERED'] = '1'
    return env


@contextmanager
def isolated_domain() -> Iterator[int]:
    """Sets a free ROS_DOMAIN_ID / localhost discovery in this process for the block."""
    with use_domain(allocate_domain_id()) as did:
        yield did


@contextmanager
def use_domain(did: int) -> Iterator[int]:
    """Sets ROS_DOMAIN_ID = ``did`` / localhost discovery in this process for the block."""
    old = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    os.environ['ROS_DOMAIN_ID'] = str(did)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    try:
        yield did
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _param_arg(key: str, value: Any) -> str:
    if isinstance(value, bool):
        value = 'true' if value else 'false'
    elif isinstance(value, (list, tuple)):
        value = '[' + ','.join(repr(float(v)) for v in value) + ']'
    return f'{key}:={value}'


class NodeProcess:
    """One node in its own process: ``assist node PACKAGE EXE --ros-args -p k:=v``."""

    def __init__(self, package: str, executable: str, params: dict[str, Any] | None = None,
                 domain_id: int | None = None, extra_args: list[str] | None = None,
                 log_dir: Path | None = None, nice: int = 0, rt_priority: int = 0):
        self.name = f'{package}/{executable}'
        args = [sys.executable, '-m', 'assist_bringup.cli', 'node', package, executable, '--ros-args']
        for k, v in (params or {}).items():
            args += ['-p', _param_arg(k, v)]
        args += extra_args or []
        env = ros_env(domain_id if domain_id is not None else int(os.environ.get('ROS_DOMAIN_ID', '0')))
        env.pop('ASSIST_NICE', None)
        env.pop('ASSIST_RT_PRIORITY', None)
        if nice:
            env['ASSIST_NICE'] = str(int(nice))
        if rt_priority:
            env['ASSIST_RT_PRIORITY'] = str(int(rt_priority))
        self.nice, self.rt_priority = int(nice), int(rt_priority)
        log_dir = Path(log_dir or tempfile.mkdtemp(prefix='assist-node-'))
        self.log_path = log_dir / f'{package}.{executable}.log'
        self._log = open(self.log_path, 'w')
        self.proc = process_group.start(args, env=env, stdout=self._log, stderr=subprocess.STDOUT,
                                        preexec_fn=_die_with_parent if _PRCTL is not None else None)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def log_tail(self, n: int = 30) -> str:
        if not self._log.closed:
            self._log.flush()
        lines = self.log_path.read_text(errors='replace').splitlines()
        return '\n'.join(lines[-n:])

    def stop(self, timeout: float = 5.0) -> int:
        """SIGINT to the node's process group, SIGKILL after ``timeout`` s."""
        rc = process_group.stop(self.proc, timeout)
        self._log.close()
        return rc

    def __enter__(self) -> 'NodeProcess':
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


__all__ = ['allocate_domain_id', 'ros_env', 'isolated_domain', 'NodeProcess']
