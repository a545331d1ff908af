"""The one registry of message definitions: rosbags' Jazzy store plus boomstab_msgs/msg/*.msg.

Both the DDS backend (which generates its classes from these definitions) and any rosbag
writer use :func:`get_typestore`, so no message type is written twice. This module imports
rosbags only (no DDS, no rclpy).

Where ``boomstab_msgs/msg`` is looked for, first match wins:

1. every folder in ``$BOOMSTAB_MSGS_PATH`` (``os.pathsep``-separated);
2. ``<prefix>/share/boomstab_msgs/msg`` for each prefix in ``$AMENT_PREFIX_PATH``
   (a sourced colcon install), then ``sys.prefix``;
3. in this file's ancestors: ``boomstab_msgs/msg`` (the source tree, editable installs),
   ``share/boomstab_msgs/msg`` and ``share/boomstab_middleware/boomstab_msgs/msg`` (an
   installed boomstab_middleware, whose setup.py copies the .msg files there when built
   from the repository).
"""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path
from typing import Any

from rosbags.typesys import Stores, get_types_from_msg
from rosbags.typesys import get_typestore as _rosbags_typestore

from boomstab_middleware.names import normalize_type_name

__all__ = [
    'BOOMSTAB_PACKAGE',
    'find_msg_dir',
    'get_typestore',
    'type_hash',
]

BOOMSTAB_PACKAGE = 'boomstab_msgs'


def _candidate_msg_dirs() -> list[Path]:
    candidates: list[Path] = []
    for entry in os.environ.get('BOOMSTAB_MSGS_PATH', '').split(os.pathsep):
        if entry:
            candidates.append(Path(entry))
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            candidates.append(Path(prefix) / 'share' / BOOMSTAB_PACKAGE / 'msg')
    candidates.append(Path(sys.prefix) / 'share' / BOOMSTAB_PACKAGE / 'msg')
    for ancestor in Path(__file__).resolve().parents:
        candidates.append(ancestor / BOOMSTAB_PACKAGE / 'msg')
        candidates.append(ancestor / 'share' / BOOMSTAB_PACKAGE / 'msg')
        candidates.append(ancestor / 'share' / 'boomstab_middleware' / BOOMSTAB_PACKAGE / 'msg')
    return candidates


def find_msg_dir() -> Path:
    """Return the folder holding ``boomstab_msgs``' ``.msg`` files.

    Raises:
        FileNotFoundError: No candidate folder holds a ``.msg`` file; the message lists
            every place searched.
    """
    candidates = _candidate_msg_dirs()
    for candidate in candidates:
        if candidate.is_dir() and any(candidate.glob('*.msg')):
            return candidate
    searched = ', '.join(str(c) for c in candidates)
    raise FileNotFoundError(
        f'boomstab_msgs/msg/*.msg not found (set BOOMSTAB_MSGS_PATH); searched: {searched}')


@functools.cache
def get_typestore() -> Any:
    """Return the rosbags Jazzy typestore with boomstab_msgs registered (built once).

    Raises:
        FileNotFoundError: boomstab_msgs' ``.msg`` files are not found.
        ValueError: A ``.msg`` file does not parse (the message names the file).
    """
    store = _rosbags_typestore(Stores.ROS2_JAZZY)
    msg_dir = find_msg_dir()
    types: dict[str, Any] = {}
    for path in sorted(msg_dir.glob('*.msg')):
        name = f'{BOOMSTAB_PACKAGE}/msg/{path.stem}'
        try:
            types.update(get_types_from_msg(path.read_text(encoding='utf-8'), name))
        except Exception as exc:  # rosbags raises its own TypesysError subclasses
            raise ValueError(f'{path}: cannot parse message definition: {exc}') from exc
    store.register(types)
    return store


def type_hash(name: str) -> str:
    """Return the ROS 2 type hash ``RIHS01_<64 hex>`` of a message type, as rosidl computes it.

    Raises:
        KeyError: The type is unknown to the typestore.
    """
    full = normalize_type_name(name)
    store = get_typestore()
    if full not in store.fielddefs:
        raise KeyError(f"message type '{full}' is not in the Jazzy typestore nor boomstab_msgs")
    return str(store.hash_rihs01(full))
