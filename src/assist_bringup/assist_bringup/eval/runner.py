"""The engine: trials on dask.distributed, rows gathered in trial order.

By default a ``LocalCluster`` of worker processes on this machine (``workers`` of them, one
thread each; default: the core count); with ``scheduler`` an existing cluster
(``tcp://host:port``, e.g. ``dask scheduler`` + ``dask worker`` started by hand), whose
workers must import this workspace (``sys.path`` via the venv's ``.pth``, or the packages
installed). Trials go in batches (:func:`batch_size`) so that per-task overhead stays small;
batching never changes a row, since each trial is a pure function of (task, trial).
Progress is drawn with rich on stderr while the batches complete (a plain line every 10 %
when stderr is not a terminal).
"""
from __future__ import annotations

import logging
import math
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, Optional, Sequence

from .trials import Trial
from .worker import run_batch


@dataclass(frozen=True)
class RunInfo:
    """How a run went: the engine, its worker count and the wall time (s)."""

    engine: str
    workers: int
    wall_s: float
    batch: int

    @property
    def as_dict(self) -> dict[str, Any]:
        return {'engine': self.engine, 'workers': self.workers, 'wall_s': self.wall_s, 'batch': self.batch}


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)


def batch_size(n: int, workers: int) -> int:
    """About 8 batches per worker (load balance), at most 50 trials per batch."""
    return max(1, min(50, math.ceil(n / max(1, workers * 8))))


def _batches(trials: Sequence[Trial], size: int) -> list[list[Trial]]:
    return [list(trials[i:i + size]) for i in range(0, len(trials), size)]


class _Progress:
    """rich progress bar on stderr; plain lines when stderr is not a terminal."""

    def __init__(self, total: int, label: str, enabled: bool):
        self.total, self.done, self.enabled, self.label = total, 0, enabled, label
        self._bar = None
        self._next_line = 0.1
        self._t0 = time.perf_counter()
        if not enabled:
            return
        from rich.console import Console
        console = Console(stderr=True)
        if console.is_terminal:
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeElapsedColumn, TimeRemainingColumn)
            self._bar = Progress(TextColumn('[bold]{task.description}'), BarColumn(), MofNCompleteColumn(),
                                 TextColumn('trials'), TimeElapsedColumn(), TimeRemainingColumn(),
                                 console=console, transient=False)
            self._bar.start()
            self._task = self._bar.add_task(label, total=total)

    def advance(self, n: int) -> None:
        self.done += n
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(self._task, completed=self.done)
        elif self.done >= self._next_line * self.total or self.done == self.total:
            el = time.perf_counter() - self._t0
            print(f'[assist eval] {self.label}: {self.done}/{self.total} trials, {el:.0f} s',
                  file=sys.stderr, flush=True)
            while self._next_line * self.total <= self.done:
                self._next_line += 0.1

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


def run(task: str, trials: Sequence[Trial], *, scheduler: Optional[str] = None,
        workers: Optional[int] = None, progress: bool = True, label: Optional[str] = None,
        batch: Optional[int] = None, connect_timeout_s: float = 30.0,
        client=None) -> tuple[list[dict[str, Any]], RunInfo]:
    """Run ``trials`` of ``task`` on Dask; rows sorted by trial index, and how it went.
    ``client``: an open ``distributed.Client`` to use (and leave open) instead of a new
    cluster. Raises OSError/TimeoutError when the scheduler cannot be reached."""
    return _run(task, trials, scheduler=scheduler, workers=workers, progress=progress, label=label,
                batch=batch, connect_timeout_s=connect_timeout_s, client=client)


def local_client(workers: Optional[int] = None):
    """A ``distributed.Client`` on a new ``LocalCluster`` (processes, one thread each);
    close both with ``client.close(); client.cluster.close()``."""
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1, processes=True,
                           dashboard_address=':0', silence_logs=logging.ERROR)
    return Client(cluster)


def _run(task, trials, *, scheduler, workers, progress, label, batch, connect_timeout_s, client):
    from distributed import Client, as_completed
    t0 = time.perf_counter()
    own = client is None
    if client is None and scheduler:
        client = Client(scheduler, timeout=connect_timeout_s)
        try:
            client.wait_for_workers(1, timeout=connect_timeout_s)
        except Exception:
            client.close()
            raise TimeoutError(f'no worker joined the scheduler within {connect_timeout_s:g} s') from None
    elif client is None:
        client = local_client(workers)
    n_workers = len(client.scheduler_info(n_workers=-1).get('workers', {})) or 1
    engine = (f'LocalCluster ({n_workers} worker processes)' if client.cluster is not None
              else f'scheduler {client.scheduler.address} ({n_workers} workers)')
    size = batch or batch_size(len(trials), n_workers)
    bar = _Progress(len(trials), label or f'eval {task}', progress)
    rows: list[dict[str, Any]] = []
    try:
        futures = client.map(run_batch, [task] * len(_batches(trials, size)), _batches(trials, size),
                             pure=False)
        for fut in as_completed(futures):
            part = fut.result()
            rows.extend(part)
            bar.advance(len(part))
    finally:
        bar.close()
        if own:
            cluster = client.cluster
            client.close()
            if cluster is not None:
                cluster.close()
    rows.sort(key=lambda r: r['trial'])
    return rows, RunInfo(engine, n_workers, time.perf_counter() - t0, size)


def run_inline(task: str, trials: Sequence[Trial]) -> list[dict[str, Any]]:
    """The same rows without Dask, in this process (tests, tiny samples)."""
    return run_batch(task, trials)
