"""A ROS message as the flat list of its primitive leaves, in CDR order.

In XCDR1 with final extensibility a nested message adds no header and no padding of its own, so
a message whose members are primitives, strings and nested messages serialises exactly as the
sequence of its leaves. The interop peers exchange messages in that flat form: the Fast DDS peer
is told the leaf types ("i32,u32,str,f64,f64" for sensor_msgs/FluidPressure) and reads and
writes the leaf values as text. The definitions come from the rosbags type store, which holds
the standard Jazzy messages and registers ours from boomstab_msgs/msg/*.msg.

Used by the interop conftest (loaded by path) and by the peer scripts (imported as a sibling).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

REPO_ROOT = Path(__file__).resolve().parents[2]
MSG_DIR = REPO_ROOT / 'boomstab_msgs' / 'msg'

# ROS primitive -> the Fast DDS peer's leaf code (tests/interop/peer/ros_cdr_type.hpp).
LEAF_CODES = {
    'bool': 'bool', 'byte': 'u8', 'char': 'u8', 'int8': 'i8', 'uint8': 'u8',
    'int16': 'i16', 'uint16': 'u16', 'int32': 'i32', 'uint32': 'u32',
    'int64': 'i64', 'uint64': 'u64', 'float32': 'f32', 'float64': 'f64', 'string': 'str',
}


def jazzy_typestore(*, with_boomstab: bool = True) -> Typestore:
    """The Jazzy type store, plus boomstab_msgs' definitions where the .msg files exist."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    if with_boomstab and MSG_DIR.is_dir():
        definitions: dict[str, Any] = {}
        for msg_file in sorted(MSG_DIR.glob('*.msg')):
            name = f'boomstab_msgs/msg/{msg_file.stem}'
            definitions.update(get_types_from_msg(msg_file.read_text(encoding='utf-8'), name))
        typestore.register(definitions)
    return typestore


def dds_type_name(ros_type: str) -> str:
    """'sensor_msgs/msg/FluidPressure' -> 'sensor_msgs::msg::dds_::FluidPressure_'."""
    package, kind, name = ros_type.split('/')
    return f'{package}::{kind}::dds_::{name}_'


def _fields(typestore: Typestore, ros_type: str) -> list[tuple[str, str, str]]:
    """(field name, 'base' | 'name', primitive or message type) for each field."""
    _, fields = typestore.fielddefs[ros_type]
    out = []
    for field_name, (node_type, detail) in fields:
        kind = node_type.name.lower()
        if kind == 'base':
            out.append((field_name, 'base', detail[0]))
        elif kind == 'name':
            out.append((field_name, 'name', detail))
        else:
            raise ValueError(f'{ros_type}.{field_name}: arrays and sequences are not flattened')
    return out


def leaf_codes(typestore: Typestore, ros_type: str) -> list[str]:
    """The leaf codes of `ros_type` in CDR order."""
    codes: list[str] = []
    for _, kind, detail in _fields(typestore, ros_type):
        if kind == 'base':
            codes.append(LEAF_CODES[detail])
        else:
            codes.extend(leaf_codes(typestore, detail))
    return codes


def flatten(typestore: Typestore, ros_type: str, message: Any) -> list[Any]:
    """The leaf values of `message` (any object with the ROS field names as attributes)."""
    values: list[Any] = []
    for field_name, kind, detail in _fields(typestore, ros_type):
        value = getattr(message, field_name)
        if kind == 'base':
            values.append(value)
        else:
            values.extend(flatten(typestore, detail, value))
    return values


def build(
    typestore: Typestore,
    ros_type: str,
    values: Sequence[Any],
    make: Callable[[str, dict[str, Any]], Any],
) -> Any:
    """Build a message of `ros_type` from its leaf values with `make(ros_type, fields)`."""
    remaining = list(values)

    def take(type_name: str) -> Any:
        fields: dict[str, Any] = {}
        for field_name, kind, detail in _fields(typestore, type_name):
            fields[field_name] = remaining.pop(0) if kind == 'base' else take(detail)
        return make(type_name, fields)

    message = take(ros_type)
    if remaining:
        raise ValueError(f'{ros_type}: {len(remaining)} leaf values left over')
    return message


def on_the_wire(cdr: bytes) -> bytes:
    """A CDR payload as a DDS reader receives it: zero-padded to a multiple of 4 bytes.

    RTPS submessages are 4-byte aligned and carry no payload length, so the reader sees the
    padding. Fast DDS 2.9 itself pads this way and leaves the encapsulation options at 0
    (measured: a ValveCommand from the C++ publisher arrives as 29 + 3 bytes).
    """
    return bytes(cdr) + bytes(-len(cdr) % 4)


def as_text(value: Any) -> str:
    """A leaf value as the Fast DDS publisher reads it (exact for floats: shortest repr)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    return str(value)
