"""A child process in a process group of its own, and stopping that whole group.

A node or viewer started through ``python -m assist_bringup.cli`` may fork helpers of
its own; signalling the group (``os.killpg``) reaches all of them, and keeps the
caller's terminal's Ctrl-C (sent to the caller's group) from reaching the child
directly, so the caller decides the order of shutdown.

- :func:`start` is :class:`subprocess.Popen` with ``start_new_session=True`` (the child
  leads a new session and process group whose id is its pid).
- :func:`signal_group` sends one signal to the group; a group already gone is not an error.
- :func:`interrupt` sends a signal and waits up to ``timeout`` s: the exit code, or
  ``None`` while the child still runs (nothing more is sent).
- :func:`stop` sends ``sig`` (SIGINT: the nodes' clean shutdown), and SIGKILL to the group
  if the child has not exited after ``timeout`` s; returns the exit code (negative: the
  signal that ended it).
"""
from __future__ import annotations

import os
import signal
import subprocess


def start(args, **popen_kwargs) -> subprocess.Popen:
    """``subprocess.Popen(args, start_new_session=True, **popen_kwargs)``."""
    return subprocess.Popen(args, start_new_session=True, **popen_kwargs)


def signal_group(proc: subprocess.Popen, sig: int) -> bool:
    """Send ``sig`` to the child's process group; False if the group no longer exists."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        return False
    return True


def interrupt(proc: subprocess.Popen, sig: int, timeout: float) -> int | None:
    """Send ``sig`` to the group of a running child and wait up to ``timeout`` s for it to
    exit; its exit code, or None if it still runs (the caller decides what follows)."""
    if proc.poll() is None and signal_group(proc, sig):
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            pass
    return proc.poll()


def stop(proc: subprocess.Popen, timeout: float = 5.0, sig: int = signal.SIGINT) -> int:
    """Stop a child and its group: ``sig``, then SIGKILL after ``timeout`` s; the exit code."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, sig)
            proc.wait(timeout)
        except (subprocess.TimeoutExpired, ProcessLookupError):
            signal_group(proc, signal.SIGKILL)
            proc.wait()
    return proc.returncode


__all__ = ['start', 'signal_group', 'interrupt', 'stop']
