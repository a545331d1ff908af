"""XCDR1 encoding and decoding of the DDS backend's message classes with rosbags' generated code.

cyclonedds' Python serializer walks a type description per field, per message (about 35-100 us
for one of the loop's messages on this machine); rosbags generates one straight-line Python
function per message type (5-20 us). Both write the same plain CDR (XCDR1, little endian, the
4-byte encapsulation header, padded to 4 bytes as cyclonedds' DataWriter pads), so this module
gives the backend the same bytes faster; ``tests/middleware/test_fastcdr.py`` compares the two
byte for byte and value for value.

- :func:`encoder`: ``msg -> bytes``; rosbags' serializer reads the fields by name, so it works on
  the backend's ``IdlStruct`` dataclasses unchanged.
- :func:`decoder`: ``bytes -> msg`` of the backend's own class (rosbags' deserializer builds each
  struct as ``cls(*values)`` with the class it is handed; a small stand-in for the typestore
  hands it ours, nested types too).

Only types made of primitives, unbounded strings, nested types and sequences of nested types
(everything the loop publishes, /diagnostics included) take this path: :func:`encoder` and
:func:`decoder` return ``None`` for others (primitive arrays are numpy arrays in rosbags but lists
here; bounds are checked by cyclonedds only), and the backend keeps cyclonedds' own code for them.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

from rosbags.interfaces import Nodetype
from rosbags.typesys.base import normalize_fieldname

from boomstab_middleware.dds_types import message_class
from boomstab_middleware.typestore import get_typestore

__all__ = ['decoder', 'encoder', 'supported']

_LE = 1  # CDR_LE encapsulation (the host is little endian: x86-64, aarch64)


def _fields_supported(ros_name: str, seen: frozenset[str] = frozenset()) -> bool:
    store = get_typestore()
    if ros_name not in store.fielddefs or ros_name in seen:
        return False
    for name, (node_type, spec) in store.fielddefs[ros_name][1]:
        if normalize_fieldname(name) != name:
            return False
        if node_type == Nodetype.BASE:
            type_name, bound = spec
            if type_name == 'wstring' or (type_name == 'string' and bound):
                return False
        elif node_type == Nodetype.NAME:
            if not _fields_supported(spec, seen | {ros_name}):
                return False
        elif node_type == Nodetype.SEQUENCE:
            (inner_type, inner_spec), bound = spec
            if bound or inner_type != Nodetype.NAME or not _fields_supported(
                    inner_spec, seen | {ros_name}):
                return False
        else:  # arrays: numpy in rosbags, lists here
            return False
    return True


@functools.cache
def supported(ros_name: str) -> bool:
    """Whether ``pkg/msg/Name`` takes the fast path (see the module docstring)."""
    return _fields_supported(ros_name)


class _OwnClasses:
    """The typestore as rosbags' generated deserializers see it, with the backend's classes."""

    def __init__(self, store: Any) -> None:
        self._store = store
        self.max_sequence_length = store.max_sequence_length
        self._defs: dict[str, Any] = {}

    def get_msgdef(self, typename: str) -> Any:
        found = self._defs.get(typename)
        if found is None:
            found = _OwnMsgdef(self._store.get_msgdef(typename), message_class(typename))
            self._defs[typename] = found
        return found


class _OwnMsgdef:
    __slots__ = ('cls', 'deserialize_cdr_be', 'deserialize_cdr_le')

    def __init__(self, msgdef: Any, cls: type[Any]) -> None:
        self.cls = cls
        self.deserialize_cdr_le = msgdef.deserialize_cdr_le
        self.deserialize_cdr_be = msgdef.deserialize_cdr_be


@functools.cache
def _own_classes() -> _OwnClasses:
    return _OwnClasses(get_typestore())


@functools.cache
def encoder(ros_name: str) -> Callable[[Any], bytes] | None:
    """``msg -> bytes`` (header, XCDR1 little endian, padded to 4) or None (not supported).

    The function raises ``struct.error``, ``TypeError``, ``AttributeError`` or ``ValueError``
    for a field that cannot be encoded (as cyclonedds raises for those).
    """
    if not supported(ros_name):
        return None
    store = get_typestore()
    msgdef = store.get_msgdef(ros_name)
    getsize = msgdef.getsize_cdr
    serialize = msgdef.serialize_cdr_le

    def encode(msg: Any) -> bytes:
        size = getsize(0, msg, store)
        data = bytearray(4 + ((size + 3) & ~3))
        data[1] = _LE
        serialize(memoryview(data)[4:], 0, msg, store)
        return bytes(data)

    return encode


@functools.cache
def decoder(ros_name: str) -> Callable[[bytes], Any] | None:
    """``bytes -> msg`` (an instance of :func:`message_class`) or None (not supported).

    The function raises ``ValueError`` for data that is not CDR of the type.
    """
    if not supported(ros_name):
        return None
    own = _own_classes()
    msgdef = own.get_msgdef(ros_name)
    cls = msgdef.cls
    little, big = msgdef.deserialize_cdr_le, msgdef.deserialize_cdr_be

    def decode(data: bytes) -> Any:
        if len(data) < 4 or data[0] != 0 or data[1] > 1:
            raise ValueError(f'{ros_name}: not plain CDR (encapsulation {bytes(data[:2])!r})')
        view = memoryview(data)[4:]
        try:
            return (little if data[1] else big)(view, 0, cls, own)[0]
        except Exception as exc:  # struct.error, UnicodeDecodeError, a sequence check
            raise ValueError(f'{ros_name}: cannot decode {len(data)} bytes: {exc}') from exc

    return decode
