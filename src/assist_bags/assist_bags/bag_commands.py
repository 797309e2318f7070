"""``assist bag record|info|play`` (each ``f(args) -> exit code``).

- ``record DIR [--topics T...] [--max-bag-size B] [--max-bag-duration S] [--compression C]``:
  the recorder node in this process until SIGINT/SIGTERM (like ``ros2 bag record -o DIR``).
- ``info PATH``: duration, topics, types, counts and rates (like ``ros2 bag info``);
  says when a file was not closed or is damaged. Exit 2 if PATH is not a bag.
- ``gaps PATH [--topics T...] [--periods K] [--bound S] [--json]``: per topic the largest gap
  between the messages' header stamps (the publishing loop's own clock) and between their
  receive times (as recorded), where it starts and how many gaps exceed K periods and S
  seconds (:mod:`assist_bags.bag.stream_gaps`).
- ``play PATH [--rate R] [--loop] [--topics T...] [--start-offset S] [--remap FROM:=TO]
  [--clock] [--delay S]``: the player node in this process.
Bad input (not a bag, corrupt file, unknown type, a filter matching nothing): stderr, exit 2.
"""
from __future__ import annotations

import sys
from datetime import datetime, timezone

from .bag.reader import BagError, open_bag


def _err(msg: str) -> int:
    print(f'assist bag: {msg}', file=sys.stderr)
    return 2


def record(args) -> int:
    from .recorder_node import main
    overrides = {'bag_dir': str(args.dir), 'topics': ' '.join(args.topics or [])}
    for flag, key in (('max_bag_size', 'max_bag_size'), ('max_bag_duration', 'max_bag_duration_s'),
                      ('compression', 'compression')):
        v = getattr(args, flag, None)
        if v is not None:
            overrides[key] = float(v) if key == 'max_bag_duration_s' else v
    return main([sys.argv[0]], **overrides)  # no ROS args from the assist command line


def _stamp(ns: int) -> str:
    return datetime.fromtimestamp(ns * 1e-9, tz=timezone.utc).strftime('%b %d %Y %H:%M:%S.%f')[:-3] + ' UTC'


def _size(n: int) -> str:
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if n < 1024 or unit == 'GiB':
            return f'{n:.1f} {unit}' if unit != 'B' else f'{n} B'
        n /= 1024
    return f'{n}'


def info_text(path) -> tuple[str, bool]:
    """``ros2 bag info``-like text, and the number of readable messages."""
    bag = open_bag(path)
    summ = bag.summary()
    used = [s for s in summ.values() if s.count]
    start = min((s.first_ns for s in used), default=0)
    end = max((s.last_ns for s in used), default=0)
    size = sum(f.stat().st_size for f in bag.files)
    total = sum(s.count for s in summ.values())
    state = 'closed' if bag.closed else 'NOT CLOSED (recorder killed or still recording)'
    lines = [f'Files:             {", ".join(f.name for f in bag.files)}',
             f'Bag size:          {_size(size)}',
             'Storage id:        mcap',
             f'State:             {state}',
             f'Duration:          {(end - start) * 1e-9:.3f}s']
    if used:
        lines += [f'Start:             {_stamp(start)} ({start * 1e-9:.9f})',
                  f'End:               {_stamp(end)} ({end * 1e-9:.9f})']
    lines.append(f'Messages:          {total}')
    w = max((len(t) for t in summ), default=0)
    tw = max((len(s.type) for s in summ.values()), default=0)
    for i, (t, s) in enumerate(sorted(summ.items())):
        head = 'Topic information: ' if i == 0 else ' ' * 19
        lines.append(f'{head}Topic: {t:<{w}} | Type: {s.type:<{tw}} | Count: {s.count:>7} | '
                     f'Rate: {s.rate_hz:8.2f} Hz | Serialization Format: cdr')
    for r in bag.reports:
        if r.error or not r.closed:
            lines.append(f'Warning:           {r.text()}')
    meta_n = (bag.metadata or {}).get('message_count')
    if meta_n is not None and meta_n != total:
        lines.append(f'Warning:           metadata.yaml says {meta_n} messages, {total} are readable')
    return '\n'.join(lines), total


def info(args) -> int:
    """Exit 0 when messages are readable (even from an unclosed bag, with a warning);
    2 when PATH is not a bag or nothing in it is readable."""
    try:
        text, total = info_text(args.path)
    except BagError as exc:
        return _err(str(exc))
    print(text)
    if total == 0 and 'Warning:' in text:
        return _err(f'{args.path}: no readable messages (damaged or truncated)')
    return 0


def gaps_table(path, topics=None, k_periods: float = 5.0, bound_s: float = 0.02) -> dict[str, dict]:
    """``{topic: {'stamp': StreamGaps row or None, 'recorded': StreamGaps row}}``; stamps for
    messages with a ``header``."""
    from .bag.decode import decoded_messages
    from .bag.stream_gaps import stream_gaps
    out = {}
    for topic, msgs in sorted(decoded_messages(path, topics).items()):
        recv = [t for t, _ in msgs]
        heads = [m.header.stamp for _, m in msgs if hasattr(m, 'header')]
        stamp = None
        if heads and len(heads) == len(msgs):
            stamp = stream_gaps([h.sec + h.nanosec * 1e-9 for h in heads], k_periods, bound_s).row()
        out[topic] = {'stamp': stamp, 'recorded': stream_gaps(recv, k_periods, bound_s).row()}
    return out


def gaps(args) -> int:
    import json
    try:
        table = gaps_table(args.path, args.topics, args.periods, args.bound)
    except BagError as exc:
        return _err(str(exc))
    if not table:
        return _err(f'{args.path}: no messages on {" ".join(args.topics or []) or "any topic"}')
    if args.json:
        print(json.dumps(table, indent=1))
        return 0
    k, b = f'>{args.periods:g}T', f'>{args.bound * 1e3:g}ms'
    w = max(len(t) for t in table)

    def cells(r):
        if r is None:
            return f'{"(no header)":>31}'
        return f'{r["max_gap_s"] * 1e3:8.1f} @{r["max_gap_at_s"]:7.2f}s {r["over_periods"]:5d} {r["over_bound"]:6d}'
    print(f'{"topic":<{w}} {"count":>7} {"T ms":>6} | stamps: {"max ms":>8} {"at":>9} {k:>5} {b:>6} '
          f'| recorded: {"max ms":>8} {"at":>9} {k:>5} {b:>6}')
    for t, r in table.items():
        rec = r['recorded']
        per = r['stamp']['period_s'] if r['stamp'] else rec['period_s']
        print(f'{t:<{w}} {rec["count"]:>7} {per * 1e3:6.2f} | {cells(r["stamp"])} | {"":>2}{cells(rec)}')
    return 0


def play(args) -> int:
    from .bag.schedule import parse_remap
    from .player_node import play_until_done
    try:
        parse_remap(args.remap or [])
    except ValueError as exc:
        return _err(str(exc))
    if not args.rate > 0 or args.start_offset < 0:
        return _err('--rate must be > 0 and --start-offset >= 0')
    overrides = {'bag_path': str(args.path), 'rate': float(args.rate), 'loop': bool(args.loop),
                 'topics': ' '.join(args.topics or []), 'start_offset_s': float(args.start_offset),
                 'remap': ' '.join(args.remap or []), 'clock': bool(args.clock)}
    if getattr(args, 'delay', None) is not None:
        overrides['delay_s'] = float(args.delay)
    try:  # check the bag before starting ROS, for a clean exit 2
        open_bag(args.path)
    except BagError as exc:
        return _err(str(exc))
    return play_until_done([sys.argv[0]], **overrides)
