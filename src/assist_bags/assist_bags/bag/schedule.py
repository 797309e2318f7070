"""When to publish each recorded message during playback.

A message logged at ``t`` (ns) is published at wall offset
``(t - t_first - start_offset) / rate`` seconds after playback starts, where
``t_first`` is the first log time of the bag; messages before
``t_first + start_offset`` are skipped. The bag time shown on ``/clock`` at a
wall offset ``w`` is ``t_first + start_offset + w * rate``. No ROS import here.
"""
from __future__ import annotations

from typing import Iterable, Iterator, TypeVar

T = TypeVar('T')


def check_playback(rate: float, start_offset_s: float) -> None:
    if not rate > 0 or rate != rate:
        raise ValueError(f'rate must be > 0, got {rate}')
    if not start_offset_s >= 0:
        raise ValueError(f'start offset must be >= 0 s, got {start_offset_s}')


def schedule(items: Iterable[tuple[int, T]], first_ns: int, rate: float = 1.0,
             start_offset_s: float = 0.0) -> Iterator[tuple[float, int, T]]:
    """``(log_time_ns, item)`` in log-time order → ``(wall_offset_s, log_time_ns, item)``."""
    check_playback(rate, start_offset_s)
    begin = first_ns + int(round(start_offset_s * 1e9))
    for t, item in items:
        if t < begin:
            continue
        yield (t - begin) * 1e-9 / rate, t, item


def bag_time_ns(wall_offset_s: float, first_ns: int, rate: float = 1.0, start_offset_s: float = 0.0) -> int:
    """Bag time (ns) to publish on ``/clock`` at ``wall_offset_s`` into playback."""
    return first_ns + int(round(start_offset_s * 1e9)) + int(round(wall_offset_s * rate * 1e9))


def parse_remap(items: Iterable[str]) -> dict[str, str]:
    """``['/a:=/b', ...]`` → ``{'/a': '/b'}`` (raises ValueError naming a bad item)."""
    out: dict[str, str] = {}
    for it in items:
        src, sep, dst = it.partition(':=')
        if not sep or not src.strip() or not dst.strip():
            raise ValueError(f"remap '{it}' is not FROM:=TO")
        out[src.strip()] = dst.strip()
    return out
