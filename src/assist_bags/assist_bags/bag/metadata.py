"""rosbag2 ``metadata.yaml`` (format version 9, as ROS 2 Jazzy writes it).

The file sits beside the ``.mcap`` files of a bag folder and holds::

    rosbag2_bagfile_information:
      version: 9
      storage_identifier: mcap
      duration: {nanoseconds: <last log time - first log time>}
      starting_time: {nanoseconds_since_epoch: <first log time>}
      message_count: <N>
      topics_with_message_count: [{topic_metadata: {name, type, serialization_format,
                                   offered_qos_profiles: [QoS dicts], type_description_hash},
                                   message_count}]
      compression_format: ''   # MCAP compresses chunks itself (storage level)
      compression_mode: ''
      relative_file_paths: [<bag>_0.mcap, ...]
      files: [{path, starting_time, duration, message_count}]
      custom_data: {assist.state: recording | closed}
      ros_distro: jazzy

Times are nanoseconds of the recorder's clock (ROS time, Unix epoch). QoS dicts
use rosbag2's v9 keys: history, depth, reliability, durability, deadline,
lifespan, liveliness, liveliness_lease_duration, avoid_ros_namespace_conventions.
``custom_data['assist.state']`` says whether the recorder closed the bag
(``closed``) or was killed while recording (``recording``). No ROS import here.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

VERSION = 9
FILENAME = 'metadata.yaml'
STATE_KEY = 'assist.state'

#: rmw's "unspecified" duration (rmw_time_t infinite, as rosbag2 writes it).
INFINITE = {'sec': 9223372036, 'nsec': 854775807}


def qos_dict(history: str = 'keep_last', depth: int = 10, reliability: str = 'reliable',
             durability: str = 'volatile', liveliness: str = 'automatic') -> dict[str, Any]:
    """One offered-QoS entry in rosbag2 v9 form (policy names lower case)."""
    return {'history': history, 'depth': int(depth), 'reliability': reliability,
            'durability': durability, 'deadline': dict(INFINITE), 'lifespan': dict(INFINITE),
            'liveliness': liveliness, 'liveliness_lease_duration': dict(INFINITE),
            'avoid_ros_namespace_conventions': False}


@dataclass
class TopicInfo:
    """One recorded topic: name, ``pkg/msg/Type``, ``cdr``, offered QoS of its publishers."""

    name: str
    type: str
    serialization_format: str = 'cdr'
    offered_qos_profiles: list[dict[str, Any]] = field(default_factory=list)
    type_description_hash: str = ''

    def as_dict(self) -> dict[str, Any]:
        return {'name': self.name, 'type': self.type, 'serialization_format': self.serialization_format,
                'offered_qos_profiles': list(self.offered_qos_profiles),
                'type_description_hash': self.type_description_hash}


@dataclass
class FileStats:
    """Per ``.mcap`` file: relative path, first log time (ns), duration (ns), message count."""

    path: str
    start_ns: int = 0
    end_ns: int = 0
    message_count: int = 0

    def add(self, log_time_ns: int) -> None:
        if self.message_count == 0:
            self.start_ns = self.end_ns = log_time_ns
        else:
            self.start_ns = min(self.start_ns, log_time_ns)
            self.end_ns = max(self.end_ns, log_time_ns)
        self.message_count += 1


def bag_info_dict(topics: list[TopicInfo], counts: dict[str, int], files: list[FileStats],
                  closed: bool) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping."""
    used = [f for f in files if f.message_count]
    start = min((f.start_ns for f in used), default=0)
    end = max((f.end_ns for f in used), default=0)
    return {
        'version': VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': max(0, end - start)},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': int(sum(counts.values())),
        'topics_with_message_count': [
            {'topic_metadata': t.as_dict(), 'message_count': int(counts.get(t.name, 0))} for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in files],
        'files': [{'path': f.path, 'starting_time': {'nanoseconds_since_epoch': f.start_ns},
                   'duration': {'nanoseconds': max(0, f.end_ns - f.start_ns)},
                   'message_count': f.message_count} for f in files],
        'custom_data': {STATE_KEY: 'closed' if closed else 'recording'},
        'ros_distro': 'jazzy',
    }


def dump(info: dict[str, Any]) -> str:
    return yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False)


def write(bag_dir: Path, info: dict[str, Any]) -> None:
    """Atomically (write + rename) replace ``bag_dir/metadata.yaml``."""
    bag_dir = Path(bag_dir)
    tmp = bag_dir / f'.{FILENAME}.tmp'
    tmp.write_text(dump(info))
    os.replace(tmp, bag_dir / FILENAME)


class MetadataError(ValueError):
    """``metadata.yaml`` missing keys or not YAML."""


def read(bag_dir: Path) -> dict[str, Any]:
    """Parse ``bag_dir/metadata.yaml`` → the ``rosbag2_bagfile_information`` mapping."""
    path = Path(bag_dir) / FILENAME
    try:
        doc = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise MetadataError(f'{path}: not YAML ({exc})') from None
    if not isinstance(doc, dict) or not isinstance(doc.get('rosbag2_bagfile_information'), dict):
        raise MetadataError(f'{path}: no rosbag2_bagfile_information mapping')
    info = doc['rosbag2_bagfile_information']
    for key in ('version', 'storage_identifier', 'relative_file_paths'):
        if key not in info:
            raise MetadataError(f'{path}: missing key {key}')
    return info


def qos_yaml(profiles: list[dict[str, Any]]) -> str:
    """QoS list as the YAML string rosbag2 stores in MCAP channel metadata."""
    return yaml.safe_dump(profiles, sort_keys=False) if profiles else ''


def parse_qos_yaml(text: str) -> list[dict[str, Any]]:
    try:
        out = yaml.safe_load(text) if text else []
    except yaml.YAMLError:
        return []
    return out if isinstance(out, list) else []
