"""What ``assist view`` prints: the URL to open and how to open it in the Foxglove app.

The first line is fixed, for people and for scripts (``assist run --view``, the tests)::

    assist view: serving ws://HOST:PORT (ROS_DOMAIN_ID=7, LOCALHOST discovery, ≤ 30 Hz per channel)
"""
from __future__ import annotations

import re
import socket
from pathlib import Path
from urllib.parse import quote

FOXGLOVE_WEB = 'https://app.foxglove.dev/'
SERVING = re.compile(r'^assist view: serving (ws://\S+)')
#: The repository's layout (absent in an installed package).
LAYOUT_FILE = Path(__file__).resolve().parents[4] / 'docs' / 'foxglove' / 'assist_layout.json'


def ws_url(host: str, port: int) -> str:
    """The address a client opens; a wildcard bind is shown as this machine's name."""
    if host in ('', '0.0.0.0', '::'):
        host = socket.gethostname()
    if ':' in host and not host.startswith('['):
        host = f'[{host}]'
    return f'ws://{host}:{port}'


def web_app_url(url: str) -> str:
    """The Foxglove web app, opened on this WebSocket data source."""
    return f'{FOXGLOVE_WEB}?ds=foxglove-websocket&ds.url={quote(url, safe="")}'


def banner(url: str, domain_id: int, discovery: str, throttle_hz: float,
           layout: Path | None = LAYOUT_FILE) -> str:
    lines = [
        f'assist view: serving {url} (ROS_DOMAIN_ID={domain_id}, {discovery}, '
        f'at most {throttle_hz:g} Hz per channel)',
        f'  Foxglove app: Open connection… → Foxglove WebSocket → WebSocket URL {url} → Open',
        f'  web app: {web_app_url(url)}',
    ]
    if layout is not None and layout.is_file():
        lines.append(f'  layout: Layouts → Import from file… → {layout}')
    lines.append('  Ctrl-C stops the server')
    return '\n'.join(lines)


def served_url(line: str) -> str | None:
    """The URL of a banner's first line, or None."""
    m = SERVING.match(line.strip())
    return m.group(1) if m else None
