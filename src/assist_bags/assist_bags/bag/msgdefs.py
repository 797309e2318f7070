"""Message definitions for ``ros2msg`` MCAP schemas, looked up as rosbag2 does.

rosbag2 stores, per topic type, the ``.msg`` text of the type followed by the
text of every type it depends on (recursively, each once), each dependency
introduced by a line of 80 ``=`` and ``MSG: pkg/Type``::

    <text of pkg/msg/Top>
    ================================================================================
    MSG: std_msgs/Header
    <text of std_msgs/msg/Header>
    ...

The ``.msg`` files ship in ``<prefix>/share/<pkg>/msg/`` of every ament prefix;
``ament_index_python`` finds them through ``AMENT_PREFIX_PATH``, which a bare
venv leaves unset, so :func:`ensure_ament_prefix` adds ``sys.prefix``.
No ROS import here (``ament_index_python`` is plain Python).
"""
from __future__ import annotations

import os
import re
import sys
from functools import lru_cache
from pathlib import Path

SEPARATOR = '=' * 80

#: Built-in field types of the ROS 2 interface definition language.
PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring', 'time', 'duration'})


class UnknownMessageType(LookupError):
    """No ``.msg`` file for a type name on the ament prefix path."""


def ensure_ament_prefix() -> None:
    """Append ``sys.prefix`` to ``AMENT_PREFIX_PATH`` when it does not name it."""
    paths = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    if sys.prefix not in paths:
        os.environ['AMENT_PREFIX_PATH'] = os.pathsep.join(paths + [sys.prefix])


def split_type(type_name: str) -> tuple[str, str, str]:
    """``'geometry_msgs/msg/Pose'`` or ``'geometry_msgs/Pose'`` → ``('geometry_msgs', 'msg', 'Pose')``."""
    parts = type_name.strip().split('/')
    if len(parts) == 2:
        return parts[0], 'msg', parts[1]
    if len(parts) == 3 and parts[1] in ('msg', 'srv', 'action'):
        return parts[0], parts[1], parts[2]
    raise UnknownMessageType(f"'{type_name}' is not a message type name (pkg/msg/Type)")


@lru_cache(maxsize=None)
def msg_file(type_name: str) -> Path:
    """Path of the ``.msg`` file of ``type_name`` on the ament prefix path."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    ensure_ament_prefix()
    pkg, kind, name = split_type(type_name)
    try:
        share = Path(get_package_share_directory(pkg))
    except (PackageNotFoundError, ValueError):
        raise UnknownMessageType(f"message package '{pkg}' of type '{type_name}' is not installed "
                                 f"(AMENT_PREFIX_PATH={os.environ.get('AMENT_PREFIX_PATH')})") from None
    path = share / kind / f'{name}.msg'
    if not path.is_file():
        raise UnknownMessageType(f"no definition {path} for type '{type_name}'")
    return path


_ARRAY = re.compile(r'\[[^\]]*\]$')


def field_types(text: str, package: str) -> list[str]:
    """Non-primitive field types (``pkg/Type``) named in a ``.msg`` text, in order."""
    out: list[str] = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) < 2 or '=' in parts[1] or (len(parts) > 2 and parts[2].startswith('=')):
            continue  # constant, not a field
        base = _ARRAY.sub('', parts[0])
        base = re.sub(r'<=\d+$', '', base)  # bounded string<=N
        if base in PRIMITIVES:
            continue
        if base == 'Header':
            base = 'std_msgs/Header'
        elif '/' not in base:
            base = f'{package}/{base}'
        out.append(base)
    return out


@lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """Full ``ros2msg`` schema text of ``type_name`` with its dependencies (rosbag2 layout)."""
    pkg, _, name = split_type(type_name)
    top = msg_file(type_name).read_text()
    seen: list[str] = []

    def visit(text: str, package: str) -> None:
        for dep in field_types(text, package):
            if dep in seen:
                continue
            seen.append(dep)
            dpkg, _, _ = split_type(dep)
            visit(msg_file(dep).read_text(), dpkg)

    visit(top, pkg)
    parts = [top]
    for dep in seen:
        parts.append(f'{SEPARATOR}\nMSG: {dep}\n{msg_file(dep).read_text()}')
    return '\n'.join(p.rstrip('\n') for p in parts) + '\n'
