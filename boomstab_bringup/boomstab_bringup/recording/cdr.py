"""The exact CDR bytes of a received message, whichever middleware backend delivered it.

The DDS backend's message classes serialise themselves (XCDR1, little endian, with the
4-byte encapsulation header), byte-identical to what ``rosbags`` writes (checked in
tests/recording). Any other message object (rclpy's rosidl classes) is copied field by
field into the rosbags class of the same type, which rosbags then serialises.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype

__all__ = ['message_cdr', 'to_rosbags_message']

_NUMPY_DTYPES = {
    'bool': np.bool_, 'byte': np.uint8, 'char': np.uint8, 'int8': np.int8, 'uint8': np.uint8,
    'int16': np.int16, 'uint16': np.uint16, 'int32': np.int32, 'uint32': np.uint32,
    'int64': np.int64, 'uint64': np.uint64, 'float32': np.float32, 'float64': np.float64,
}


def _base_value(value: Any, type_name: str) -> Any:
    if type_name in ('string', 'wstring'):
        return str(value)
    if isinstance(value, (bytes, bytearray)):  # rclpy spells 'byte' fields as bytes
        return int.from_bytes(value, 'little')
    if type_name == 'bool':
        return bool(value)
    if type_name.startswith('float'):
        return float(value)
    return int(value)


def _convert(value: Any, desc: tuple[Any, Any], typestore: Any) -> Any:
    node_type, spec = desc
    if node_type == Nodetype.BASE:
        return _base_value(value, spec[0])
    if node_type == Nodetype.NAME:
        return to_rosbags_message(value, spec, typestore)
    inner, _size = spec
    if inner[0] == Nodetype.BASE and inner[1][0] not in ('string', 'wstring'):
        items = value if not isinstance(value, (bytes, bytearray)) else list(value)
        return np.asarray(items, dtype=_NUMPY_DTYPES[inner[1][0]])
    return [_convert(item, inner, typestore) for item in value]


def to_rosbags_message(msg: Any, msgtype: str, typestore: Any) -> Any:
    """Copy any message object with the right attribute names into rosbags' class for it.

    Raises:
        KeyError: ``msgtype`` is not in the typestore.
        AttributeError: ``msg`` lacks a field of the type.
    """
    _constants, fields = typestore.fielddefs[msgtype]
    values = {name: _convert(getattr(msg, name), desc, typestore) for name, desc in fields}
    return typestore.types[msgtype](**values)


def message_cdr(msg: Any, msgtype: str, typestore: Any) -> bytes:
    """The serialised message (CDR with encapsulation header), as it travels on the wire."""
    serialize = getattr(msg, 'serialize', None)
    if callable(serialize):  # DDS backend classes (cyclonedds IdlStruct, XCDR1 pinned)
        return bytes(serialize())
    return bytes(typestore.serialize_cdr(to_rosbags_message(msg, msgtype, typestore), msgtype))
