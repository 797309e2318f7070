"""Read a rosbag2 MCAP folder (or one ``.mcap`` file) robustly, without ROS.

:func:`open_bag` resolves the path (a folder with ``metadata.yaml``, a folder
with ``.mcap`` files, or one ``.mcap`` file) and :meth:`Bag.messages` streams
``BagMessage(topic, type, log_time_ns, publish_time_ns, data)`` file by file
with the mcap ``StreamReader`` (chunk CRCs checked). A file that ends early or
is damaged part-way (after a SIGKILL, a full disk, a copy cut short) yields
every message of its intact chunks and records what was skipped in
``Bag.reports``; nothing before the damage is lost. A path that is not a bag
raises :class:`BagError`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Chunk, DataEnd, Footer, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from . import metadata as md

MAGIC = b'\x89MCAP0\r\n'


class BagError(ValueError):
    """Not a bag, or nothing readable in it."""


@dataclass
class BagMessage:
    topic: str
    type: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


@dataclass
class FileReport:
    """How reading one file went: ``closed`` = summary and footer present."""

    path: Path
    messages: int = 0
    chunks: int = 0
    closed: bool = False
    size: int = 0
    intact_bytes: int = 0
    error: str = ''

    def text(self) -> str:
        if self.closed and not self.error:
            return f'{self.path.name}: closed, {self.messages} messages in {self.chunks} chunks'
        why = self.error or 'file was not closed (no summary/footer: the recorder was killed?)'
        return (f'{self.path.name}: {why}; read {self.messages} messages from {self.chunks} intact chunks, '
                f'skipped {self.size - self.intact_bytes} of {self.size} bytes at the end')


@dataclass
class TopicSummary:
    name: str
    type: str
    count: int = 0
    first_ns: int = 0
    last_ns: int = 0
    offered_qos_profiles: list = field(default_factory=list)

    @property
    def rate_hz(self) -> float:
        span = (self.last_ns - self.first_ns) * 1e-9
        return (self.count - 1) / span if self.count > 1 and span > 0 else 0.0


class _Counting:
    """Read-only file wrapper that knows how far the reader got."""

    def __init__(self, f):
        self.f = f
        self.pos = 0

    def read(self, n: int = -1) -> bytes:
        b = self.f.read(n)
        self.pos += len(b)
        return b

    def readinto(self, buf) -> int:
        n = self.f.readinto(buf)
        self.pos += n
        return n


class Bag:
    """A resolved bag: its files, rosbag2 metadata (if any) and per-file read reports."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.metadata: dict | None = None
        if not self.path.exists():
            raise BagError(f'{self.path}: no such file or folder')
        if self.path.is_dir():
            if (self.path / md.FILENAME).is_file():
                try:
                    self.metadata = md.read(self.path)
                except md.MetadataError as exc:
                    raise BagError(str(exc)) from None
                if self.metadata.get('storage_identifier') != 'mcap':
                    raise BagError(f"{self.path}: storage '{self.metadata.get('storage_identifier')}' "
                                   'is not mcap (only MCAP bags are supported)')
                self.files = [self.path / p for p in self.metadata['relative_file_paths']]
                missing = [str(f) for f in self.files if not f.is_file()]
                if missing:
                    raise BagError(f'{self.path}: files named in metadata.yaml are missing: {", ".join(missing)}')
            else:
                self.files = sorted(self.path.glob('*.mcap'))
                if not self.files:
                    raise BagError(f'{self.path}: not a bag (no metadata.yaml and no .mcap file)')
        else:
            self.files = [self.path]
        for f in self.files:
            with open(f, 'rb') as fh:
                head = fh.read(len(MAGIC))
            if head != MAGIC:
                raise BagError(f'{f}: not an MCAP file (bad magic {head[:8]!r})')
        self.reports: list[FileReport] = []
        self._qos: dict[str, list] = {}
        if self.metadata:
            for t in self.metadata.get('topics_with_message_count') or []:
                tm = t.get('topic_metadata', {})
                q = tm.get('offered_qos_profiles') or []
                self._qos[tm.get('name')] = md.parse_qos_yaml(q) if isinstance(q, str) else q

    @property
    def closed(self) -> bool:
        """The recorder closed the bag (all files closed and metadata says so)."""
        state = ((self.metadata or {}).get('custom_data') or {}).get(md.STATE_KEY, 'closed')
        return state == 'closed' and all(r.closed and not r.error for r in self.reports)

    @property
    def damaged(self) -> list[FileReport]:
        return [r for r in self.reports if r.error or not r.closed]

    def offered_qos(self, topic: str) -> list:
        return self._qos.get(topic, [])

    def _read_file(self, path: Path, topics: set[str] | None) -> Iterator[BagMessage]:
        rep = FileReport(path, size=path.stat().st_size)
        self.reports.append(rep)
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        with open(path, 'rb') as fh:
            src = _Counting(fh)
            reader = StreamReader(src, emit_chunks=True, validate_crcs=True, record_size_limit=1 << 31)
            try:
                for rec in reader.records:
                    if isinstance(rec, Chunk):
                        inner = breakup_chunk(rec, validate_crc=True)
                        rep.chunks += 1
                    else:
                        inner = [rec]
                    for r in inner:
                        if isinstance(r, Schema):
                            schemas[r.id] = r
                        elif isinstance(r, Channel):
                            channels[r.id] = r
                            q = md.parse_qos_yaml(r.metadata.get('offered_qos_profiles', ''))
                            if q and r.topic not in self._qos:
                                self._qos[r.topic] = q
                        elif isinstance(r, Message):
                            ch = channels.get(r.channel_id)
                            if ch is None:
                                raise McapError(f'message on unknown channel {r.channel_id}')
                            rep.messages += 1
                            if topics is None or ch.topic in topics:
                                sc = schemas.get(ch.schema_id)
                                yield BagMessage(ch.topic, sc.name if sc else '', r.log_time,
                                                 r.publish_time, r.data)
                    rep.intact_bytes = src.pos
                    if isinstance(rec, (DataEnd, Footer)):
                        rep.closed = isinstance(rec, Footer) or rep.closed
                rep.closed = True
                rep.intact_bytes = rep.size
            except EndOfFile:
                rep.closed = False  # plain truncation: the file was not closed
            except Exception as exc:  # noqa: BLE001 - damaged bytes can fail anywhere in decoding
                rep.error = f'damaged at byte {rep.intact_bytes}: {type(exc).__name__}: {exc}'
                rep.closed = False

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """Every readable message, file by file, in recorded (log time) order per file."""
        self.reports = []
        sel = set(topics) if topics is not None else None
        for f in self.files:
            yield from self._read_file(f, sel)

    def summary(self) -> dict[str, TopicSummary]:
        """Per-topic type, count, first/last log time: a full scan (also fills ``reports``)."""
        out: dict[str, TopicSummary] = {}
        for m in self.messages():
            s = out.get(m.topic)
            if s is None:
                s = out[m.topic] = TopicSummary(m.topic, m.type, first_ns=m.log_time_ns)
            s.count += 1
            s.first_ns = min(s.first_ns, m.log_time_ns)
            s.last_ns = max(s.last_ns, m.log_time_ns)
        for t in (self.metadata or {}).get('topics_with_message_count') or []:  # recorded, no messages
            tm = t.get('topic_metadata', {})
            if tm.get('name') and tm['name'] not in out:
                out[tm['name']] = TopicSummary(tm['name'], tm.get('type', ''))
        for name, s in out.items():
            s.offered_qos_profiles = self.offered_qos(name)
        return out


def open_bag(path: str | Path) -> Bag:
    return Bag(path)


def raw_messages(path: str | Path, topics: Iterable[str] | None = None) -> dict[str, list[BagMessage]]:
    """All readable messages of a bag grouped by topic (undecoded CDR bytes)."""
    out: dict[str, list[BagMessage]] = {}
    for m in open_bag(path).messages(topics):
        out.setdefault(m.topic, []).append(m)
    return out
