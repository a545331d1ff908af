"""Cyclone DDS Python message classes generated at run time from the rosbags typestore.

Each ROS 2 message ``pkg/msg/Name`` becomes a final (XCDR1-compatible) ``IdlStruct`` dataclass
registered under the DDS type name ``pkg::msg::dds_::Name_`` that rmw_fastrtps_cpp and
rmw_cyclonedds_cpp use. Field names, defaults and constants match the rosidl-generated Python
classes closely enough for node code to be written once: keyword construction
(``FluidPressure(fluid_pressure=1e5)``), attribute access, and class constants
(``ValveCommand.CONTROLLER``). Numeric arrays are Python lists here (numpy arrays in rclpy).
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as _idl_types
from cyclonedds.idl._main import IdlMeta as _IdlMeta
from rosbags.interfaces import Nodetype

from boomstab_middleware.names import normalize_type_name
from boomstab_middleware.typestore import get_typestore

__all__ = ['dds_type_name', 'message_class', 'ros_type_name']

# cyclonedds' generic holders (array[T, N], sequence[T], bounded_str[N]) and its metaclass
# are not typed for mypy; they are used through Any.
idl_types: Any = _idl_types
IdlMeta: Any = _IdlMeta

# ROS 2 primitive -> (cyclonedds annotation, default). rosidl maps 'char' to IDL uint8 and
# 'byte' to IDL octet (cyclonedds 'byte'), both one byte on the wire; the distinction matters
# only to peers that compare XTypes type information.
_PRIMITIVES: dict[str, tuple[Any, Any]] = {
    'bool': (bool, False),
    'byte': (idl_types.byte, 0),
    'char': (idl_types.uint8, 0),
    'int8': (idl_types.int8, 0),
    'uint8': (idl_types.uint8, 0),
    'int16': (idl_types.int16, 0),
    'uint16': (idl_types.uint16, 0),
    'int32': (idl_types.int32, 0),
    'uint32': (idl_types.uint32, 0),
    'int64': (idl_types.int64, 0),
    'uint64': (idl_types.uint64, 0),
    'float32': (idl_types.float32, 0.0),
    'float64': (idl_types.float64, 0.0),
}


def dds_type_name(ros_name: str) -> str:
    """DDS type name of a ROS 2 message: ``pkg/msg/Name`` -> ``pkg::msg::dds_::Name_``."""
    package, kind, name = normalize_type_name(ros_name).split('/')
    return f'{package}::{kind}::dds_::{name}_'


def ros_type_name(dds_name: str) -> str:
    """Inverse of :func:`dds_type_name`.

    Raises:
        ValueError: The name is not of the form ``pkg::msg::dds_::Name_``.
    """
    parts = dds_name.split('::')
    if len(parts) != 4 or parts[2] != 'dds_' or not parts[3].endswith('_'):
        raise ValueError(f"DDS type name '{dds_name}': expected 'pkg::msg::dds_::Name_'")
    return f'{parts[0]}/{parts[1]}/{parts[3][:-1]}'


def _base_annotation(spec: tuple[str, int]) -> tuple[Any, Any]:
    type_name, bound = spec
    if type_name == 'string':
        return (idl_types.bounded_str[bound] if bound else str), ''
    if type_name == 'wstring':
        raise TypeError('wstring fields are not supported by the DDS backend')
    return _PRIMITIVES[type_name]


def _element(desc: tuple[Any, Any]) -> tuple[Any, Any]:
    """Return (annotation, default factory) for a field description from the typestore."""
    node_type, spec = desc
    if node_type == Nodetype.BASE:
        annotation, default = _base_annotation(spec)
        return annotation, (lambda: default)
    if node_type == Nodetype.NAME:
        cls = message_class(spec)
        return cls, cls
    if node_type == Nodetype.ARRAY:
        inner, length = spec
        annotation, factory = _element(inner)
        return idl_types.array[annotation, length], (lambda: [factory() for _ in range(length)])
    if node_type == Nodetype.SEQUENCE:
        inner, bound = spec
        annotation, _factory = _element(inner)
        seq = idl_types.sequence[annotation, bound] if bound else idl_types.sequence[annotation]
        return seq, list
    raise TypeError(f'unsupported field node type {node_type!r}')


@functools.cache
def message_class(ros_name: str) -> type[Any]:
    """Return the generated class for a ROS 2 message type (cached: one class per type).

    Args:
        ros_name: ``pkg/msg/Name`` (``pkg/Name`` accepted).

    Raises:
        KeyError: The type is neither in the Jazzy typestore nor in boomstab_msgs.
    """
    full = normalize_type_name(ros_name)
    if full != ros_name:
        return message_class(full)
    store = get_typestore()
    if full not in store.fielddefs:
        raise KeyError(f"message type '{full}' is not in the Jazzy typestore nor boomstab_msgs")
    constants, fields = store.fielddefs[full]
    class_name = full.rsplit('/', 1)[1]
    namespace = IdlMeta.__prepare__(class_name, (IdlStruct,), typename=dds_type_name(full))
    for field_name, desc in fields:
        annotation, factory = _element(desc)
        namespace['__annotations__'][field_name] = annotation
        namespace[field_name] = dataclasses.field(default_factory=factory)
    cls: type[Any] = dataclasses.dataclass(IdlMeta(class_name, (IdlStruct,), namespace))
    for const_name, _const_type, value in constants:
        setattr(cls, const_name, value)
    cls.__msgtype__ = full
    cls.__doc__ = f'{full} (DDS type {dds_type_name(full)}), generated from its definition.'
    return cls
