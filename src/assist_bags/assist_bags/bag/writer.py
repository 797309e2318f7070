"""Write a rosbag2 folder: chunked, compressed MCAP files plus ``metadata.yaml``.

Layout (as ``ros2 bag record -o DIR -s mcap`` writes it)::

    DIR/metadata.yaml
    DIR/DIR_0.mcap, DIR/DIR_1.mcap, ...   (a new file on each split)

Each file: MCAP profile ``ros2``; one ``ros2msg`` schema per type (full
definition with dependencies, :mod:`.msgdefs`); one channel per topic with
message encoding ``cdr`` and channel metadata ``offered_qos_profiles`` (YAML)
and ``topic_type_hash``; messages with ``log_time`` = receive time and
``publish_time`` = the publisher's source time (ns); chunks compressed with
zstd or lz4; on close the summary and a ``rosbag2`` metadata record.

Durability: the file is opened unbuffered, so every complete chunk is in the
kernel as soon as the mcap writer emits it; after a SIGKILL the file ends
after the last complete chunk (no summary/footer), which :mod:`.reader`
reads and reports as "not closed". :meth:`BagWriter.flush_chunk` closes the
pending chunk early (the recorder calls it every ``flush_interval_s``) so
sparse topics are not held in memory for long.

Splitting: a new file when the current one reaches ``max_file_size`` bytes or
spans ``max_file_duration_ns`` of log time (0 = never). Write failures
(``OSError``) are counted per topic and raised as :class:`BagWriteError`.
No ROS import here.
"""
from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path

from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import CompressionType, Writer

from . import metadata as md
from .msgdefs import message_definition

LIBRARY = 'assist_bags recorder (mcap python)'
COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4, 'none': CompressionType.NONE}


class BagWriteError(OSError):
    """A message (or a file) could not be written; the message is counted as failed."""


class BagExistsError(FileExistsError):
    pass


class _RawFile:
    """Unbuffered file for the mcap writer: every write reaches the kernel at once."""

    def __init__(self, path: Path):
        self.f = io.FileIO(path, 'xb')

    def write(self, data) -> int:
        view = memoryview(data)
        while view.nbytes:
            n = self.f.write(view)
            view = view[n:]
        return len(data)

    def tell(self) -> int:
        return self.f.tell()

    def flush(self) -> None:
        pass

    def close(self) -> None:
        self.f.close()


@dataclass
class BagSummary:
    """What was recorded: per-topic counts, failed writes, files, times (ns)."""

    bag_dir: Path
    counts: dict[str, int]
    failed: dict[str, int]
    files: list[md.FileStats]
    errors: list[str] = field(default_factory=list)

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    def text(self) -> str:
        lines = [f'bag {self.bag_dir}: {self.total} messages on {len(self.counts)} topics '
                 f'in {len(self.files)} file(s)']
        w = max((len(t) for t in self.counts), default=0)
        for t in sorted(self.counts):
            fail = f'  ({self.failed[t]} NOT written)' if self.failed.get(t) else ''
            lines.append(f'  {t:<{w}}  {self.counts[t]}{fail}')
        if sum(self.failed.values()):
            lines.append(f'  {sum(self.failed.values())} messages could not be written: '
                         + '; '.join(self.errors[-3:]))
        return '\n'.join(lines)


class BagWriter:
    """rosbag2-compatible MCAP writer (see module docstring)."""

    def __init__(self, bag_dir: str | Path, compression: str = 'zstd', chunk_size: int = 256 * 1024,
                 max_file_size: int = 0, max_file_duration_ns: int = 0):
        if compression not in COMPRESSION:
            raise ValueError(f"compression must be one of {', '.join(COMPRESSION)}, not '{compression}'")
        if chunk_size <= 0 or max_file_size < 0 or max_file_duration_ns < 0:
            raise ValueError('chunk_size must be > 0, max_file_size and max_file_duration_ns >= 0')
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists() and (not self.bag_dir.is_dir() or any(self.bag_dir.iterdir())):
            raise BagExistsError(f'{self.bag_dir} exists and is not an empty folder')
        self.bag_dir.mkdir(parents=True, exist_ok=True)
        self.compression = compression
        self.chunk_size = int(chunk_size)
        self.max_file_size = int(max_file_size)
        self.max_file_duration_ns = int(max_file_duration_ns)
        self.topics: dict[str, md.TopicInfo] = {}
        self.counts: dict[str, int] = {}
        self.failed: dict[str, int] = {}
        self.errors: list[str] = []
        self.files: list[md.FileStats] = []
        self._definitions: dict[str, str] = {}
        self._channels: dict[str, int] = {}
        self._writer: Writer | None = None
        self._file: _RawFile | None = None
        self.closed = False
        self._open_file()

    # -- files ---------------------------------------------------------------
    def _open_file(self) -> None:
        name = f'{self.bag_dir.name}_{len(self.files)}.mcap'
        self._file = _RawFile(self.bag_dir / name)
        self._writer = Writer(self._file, chunk_size=self.chunk_size,
                              compression=COMPRESSION[self.compression])
        self._writer.start(profile=Profile.ROS2, library=LIBRARY)
        self.files.append(md.FileStats(name))
        self._schemas: dict[str, int] = {}
        self._channels = {}
        for info in self.topics.values():
            self._register(info)
        self.write_metadata()

    def _finish_file(self) -> None:
        w, f = self._writer, self._file
        self._writer = self._file = None
        try:
            w.add_metadata('rosbag2', {'serialized_metadata': md.dump(self._info(closed=True))})
            w.finish()
        finally:
            f.close()

    def _register(self, info: md.TopicInfo) -> None:
        if info.type not in self._schemas:
            self._schemas[info.type] = self._writer.register_schema(
                name=info.type, encoding=SchemaEncoding.ROS2,
                data=self._definitions[info.type].encode())
        meta = {'offered_qos_profiles': md.qos_yaml(info.offered_qos_profiles)}
        if info.type_description_hash:
            meta['topic_type_hash'] = info.type_description_hash
        self._channels[info.name] = self._writer.register_channel(
            topic=info.name, message_encoding=MessageEncoding.CDR,
            schema_id=self._schemas[info.type], metadata=meta)

    # -- API -----------------------------------------------------------------
    def add_topic(self, info: md.TopicInfo, definition: str | None = None) -> None:
        """Register a topic. Its schema text is ``definition`` when given (already looked up
        with :func:`.msgdefs.message_definition`), else looked up now (raises UnknownMessageType)."""
        if self.closed:
            raise BagWriteError('bag is closed')
        if info.name in self.topics:
            return
        if info.type not in self._definitions:
            self._definitions[info.type] = definition or message_definition(info.type)
        self.topics[info.name] = info
        self.counts[info.name] = 0
        self.failed[info.name] = 0
        try:
            self._register(info)
        except OSError as exc:
            raise self._fail(info.name, exc) from exc

    def _fail(self, topic: str, exc: Exception) -> BagWriteError:
        self.failed[topic] = self.failed.get(topic, 0) + 1
        msg = f'{topic}: {exc}'
        self.errors.append(msg)
        del self.errors[:-20]
        return BagWriteError(f'could not write to {self.bag_dir}: {msg}')

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Append one serialized (CDR) message of a registered topic."""
        if topic not in self.topics:
            raise KeyError(f"topic '{topic}' was not added")
        if self.closed:
            raise self._fail(topic, OSError('bag is closed'))
        try:
            cur = self.files[-1]
            if cur.message_count and (
                    (self.max_file_size and self._file.tell() >= self.max_file_size) or
                    (self.max_file_duration_ns and log_time_ns - cur.start_ns >= self.max_file_duration_ns)):
                self._finish_file()
                self._open_file()
                cur = self.files[-1]
            self._writer.add_message(channel_id=self._channels[topic], log_time=int(log_time_ns),
                                     data=bytes(data), publish_time=int(publish_time_ns or log_time_ns))
        except OSError as exc:
            raise self._fail(topic, exc) from exc
        cur.add(int(log_time_ns))
        self.counts[topic] += 1

    def flush_chunk(self) -> None:
        """Close the pending chunk now so it is on disk (mcap has no public call for it)."""
        finalize = getattr(self._writer, '_Writer__finalize_chunk', None)
        if finalize is not None and not self.closed:
            try:
                finalize()
            except OSError as exc:
                self.errors.append(f'flush: {exc}')
                raise BagWriteError(f'could not write to {self.bag_dir}: {exc}') from exc

    def _info(self, closed: bool) -> dict:
        return md.bag_info_dict(list(self.topics.values()), self.counts, self.files, closed)

    def write_metadata(self) -> None:
        md.write(self.bag_dir, self._info(closed=self.closed))

    def close(self) -> BagSummary:
        """Finish the file (summary, footer) and write the final ``metadata.yaml``."""
        if not self.closed:
            self.closed = True
            try:
                self._finish_file()
                self.write_metadata()
            except OSError as exc:
                self.errors.append(f'close: {exc}')
                raise BagWriteError(f'could not finish {self.bag_dir}: {exc}') from exc
        return BagSummary(self.bag_dir, dict(self.counts), dict(self.failed), list(self.files),
                          list(self.errors))

    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, *exc) -> None:
        self.close()
