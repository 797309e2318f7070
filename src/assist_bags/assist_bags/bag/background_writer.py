"""A :class:`~.writer.BagWriter` in its own thread, fed by a queue.

The receiving side (the recorder's receive thread) hands over batches of raw messages,
``(topic, cdr_bytes, log_time_ns, publish_time_ns)``, with :meth:`BackgroundWriter.put`:
one ``SimpleQueue.put`` per batch and no MCAP record building, compression or file I/O
in the receiving thread, so a slow chunk write or a stalled disk never delays taking
messages out of the DDS readers. The writer thread owns the BagWriter: it registers
topics (in queue order, so before their messages), appends messages, closes the pending
chunk once the oldest unflushed message has waited ``flush_interval_s`` (so a SIGKILL
loses at most about that much; 0 = only full chunks), and finishes the bag on
:meth:`close`.

Backlog bound: at most ``max_queued`` messages wait in memory; a batch that would go
beyond it is dropped whole and its messages are counted as failed per topic (as rosbag2
drops messages when its cache is full). Write errors are counted by the BagWriter per
topic and passed to ``on_error`` (called in the writer thread). Counters read by other
threads (``written``, ``failed``, ``dropped``, ``queued``, ``queued_max``) are plain ints.
No ROS import here.
"""
from __future__ import annotations

import queue
import threading
import time
from typing import Callable, Iterable

from . import metadata as md
from .msgdefs import message_definition
from .writer import BagSummary, BagWriteError, BagWriter

#: one message: topic, serialized CDR bytes, log (receive) time [ns], publish (source) time [ns]
Message = tuple[str, bytes, int, int]

_TOPIC, _MESSAGES, _SYNC, _CLOSE = 'topic', 'messages', 'sync', 'close'


class BackgroundWriter:
    """Writes to ``writer`` from a thread of its own (see module docstring)."""

    def __init__(self, writer: BagWriter, flush_interval_s: float = 1.0, max_queued: int = 100_000,
                 on_error: Callable[[Exception], None] | None = None):
        if flush_interval_s < 0 or max_queued < 1:
            raise ValueError('flush_interval_s must be >= 0 and max_queued >= 1')
        self.writer = writer
        self.flush_interval_s = float(flush_interval_s)
        self.max_queued = int(max_queued)
        self._on_error = on_error or (lambda exc: None)
        self._q: queue.SimpleQueue = queue.SimpleQueue()
        self._lock = threading.Lock()        # the backlog count and the drop counters
        self._closing = False
        self.queued = 0                      # messages put and not yet written
        self.queued_max = 0                  # the largest backlog seen
        self.written = 0                     # messages appended to the bag
        self.failed = 0                      # messages the BagWriter could not write
        self.dropped = 0                     # messages refused before the writer (backlog full, closed, no topic)
        self._dropped: dict[str, int] = {}
        self._drop_reasons: list[str] = []
        self._topics: set[str] = set()
        self._summary: BagSummary | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name='bag-writer', daemon=True)
        self._thread.start()

    # -- caller side ---------------------------------------------------------
    def add_topic(self, info: md.TopicInfo) -> None:
        """Register a topic before its messages. The schema text is looked up here, in the
        caller's thread, so an unknown type raises :class:`~.msgdefs.UnknownMessageType` at once."""
        if self._closing:
            raise BagWriteError('bag is closed')
        if info.name in self._topics:
            return
        definition = message_definition(info.type)
        self._topics.add(info.name)
        self._q.put((_TOPIC, info, definition))

    def put(self, batch: list[Message]) -> int:
        """Queue messages (in the order given) for writing; returns how many were dropped."""
        n = len(batch)
        if not n:
            return 0
        with self._lock:
            reason = ('bag is closed' if self._closing else
                      f'backlog full ({self.max_queued} messages waiting)' if self.queued + n > self.max_queued
                      else '')
            if reason:
                self._drop(batch, reason)
                return n
            self.queued += n
            self.queued_max = max(self.queued_max, self.queued)
            self._q.put((_MESSAGES, batch))  # under the lock: never behind close()'s sentinel
        return 0

    def sync(self, timeout: float | None = None) -> bool:
        """Wait until everything queued so far is written (True) or ``timeout`` passes."""
        done = threading.Event()
        self._q.put((_SYNC, done))
        return done.wait(timeout)

    def close(self) -> BagSummary:
        """Write what is queued, finish the bag, join the thread; the summary counts dropped
        messages as failed. Raises :class:`BagWriteError` if the bag could not be finished."""
        with self._lock:
            first = not self._closing
            self._closing = True
        if first:
            self._q.put((_CLOSE,))
        self._thread.join()
        if self._error is not None:
            raise self._error
        s = self._summary
        failed = dict(s.failed)
        with self._lock:
            for topic, n in self._dropped.items():
                failed[topic] = failed.get(topic, 0) + n
            errors = list(s.errors) + [f'{self.dropped} messages dropped: ' + '; '.join(self._drop_reasons)] \
                if self.dropped else list(s.errors)
        return BagSummary(s.bag_dir, dict(s.counts), failed, list(s.files), errors)

    def _drop(self, batch: Iterable[Message], reason: str) -> None:
        for m in batch:
            self._dropped[m[0]] = self._dropped.get(m[0], 0) + 1
            self.dropped += 1
        if reason not in self._drop_reasons:
            self._drop_reasons.append(reason)

    # -- writer thread -------------------------------------------------------
    def _run(self) -> None:
        w = self.writer
        unflushed_since = None               # monotonic time of the oldest message not yet in a closed chunk
        try:
            while True:
                timeout = None
                if unflushed_since is not None and self.flush_interval_s > 0:
                    timeout = max(0.0, unflushed_since + self.flush_interval_s - time.monotonic())
                try:
                    item = self._q.get(timeout=timeout)
                except queue.Empty:
                    item = None
                if item is None or (unflushed_since is not None and self.flush_interval_s > 0 and
                                    time.monotonic() - unflushed_since >= self.flush_interval_s):
                    self._flush()
                    unflushed_since = None
                if item is None:
                    continue
                kind = item[0]
                if kind is _MESSAGES:
                    if unflushed_since is None:
                        unflushed_since = time.monotonic()
                    self._write(item[1])
                elif kind is _TOPIC:
                    try:
                        w.add_topic(item[1], item[2])
                    except BagWriteError as exc:
                        self._on_error(exc)
                elif kind is _SYNC:
                    item[1].set()
                elif kind is _CLOSE:
                    break
            self._summary = w.close()
        except BaseException as exc:  # noqa: BLE001 - handed to close(), which raises it
            self._error = exc
            try:
                self._summary = w.close()
            except BaseException:  # noqa: BLE001 - the first error is the one to report
                pass

    def _write(self, batch: list[Message]) -> None:
        w = self.writer
        ok = 0
        for topic, data, log_ns, pub_ns in batch:
            try:
                w.write(topic, data, log_ns, pub_ns)
                ok += 1
            except BagWriteError as exc:     # counted per topic by the BagWriter
                self.failed += 1
                self._on_error(exc)
            except KeyError:                 # its topic could not be registered
                with self._lock:
                    self._drop([(topic, b'', 0, 0)], f'{topic} not registered in the bag')
        self.written += ok
        with self._lock:
            self.queued -= len(batch)

    def _flush(self) -> None:
        try:
            self.writer.flush_chunk()
        except BagWriteError as exc:
            self._on_error(exc)
