"""ROS 2 style parameter files, read the same way in both middleware backends.

A parameter file looks like the ones ``ros2 run ... --ros-args --params-file F`` takes::

    plant_node:
      ros__parameters:
        pump_flow: 4.5e-4   # m^3/s (27 l/min, seed Table 2)

Node keys follow rcl: ``plant_node:`` is the node ``/plant_node`` in the root namespace only;
under a namespace write the fully qualified name (``/boom/plant_node:``), a namespace nesting
(``boom: plant_node: ros__parameters: ...``) or a wildcard (``/**/plant_node:``, ``/**:``).

This module is pure Python (PyYAML only) so that every package's ``core/`` can load its
frozen parameter dataclass from the file the node uses.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import math
import os
import re
import sys
import types
import typing
from pathlib import Path
from typing import Any, TypeVar, Union, get_args, get_origin

import yaml

__all__ = [
    'ConfigError',
    'dataclass_from_parameters',
    'load_dataclass',
    'load_ros_parameters',
    'read_yaml',
    'shipped_config_path',
]

T = TypeVar('T')


class _RosYamlLoader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2 floats, as rcl's parser reads them.

    PyYAML follows YAML 1.1, where ``2.0e7`` (no sign after the ``e``) is a string; rcl and
    every hand-written parameter file mean a number.
    """


_RosYamlLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'''^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)
                  |\.(?:nan|NaN|NAN))$''', re.VERBOSE),
    list('-+0123456789.'),
)


class ConfigError(ValueError):
    """A parameter or scenario file that cannot be used.

    ``str()`` is one line naming the file, the key and what is wrong, suitable for a command
    line tool to print before it exits with status 2.
    """

    def __init__(self, path: str | Path | None, key: str | None, message: str) -> None:
        self.path = str(path) if path is not None else None
        self.key = key
        self.message = message
        where = self.path if self.path is not None else '<parameters>'
        what = f"key '{key}': " if key else ''
        super().__init__(f'{where}: {what}{message}')


def read_yaml(path: str | Path) -> Any:
    """Read a YAML file, turning I/O and syntax errors into :class:`ConfigError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise ConfigError(path, None, f'cannot read file ({exc.strerror or exc})') from exc
    try:
        return yaml.load(text, Loader=_RosYamlLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark is not None else ''
        problem = getattr(exc, 'problem', None) or 'syntax error'
        raise ConfigError(path, None, f'malformed YAML{where}: {problem}') from exc


def _sections(
    document: dict[Any, Any], path: str | Path, prefix: tuple[str, ...] = (),
) -> list[tuple[tuple[str, ...], dict[str, Any]]]:
    """Every ``ros__parameters`` mapping with the node-name tokens leading to it, in file order.

    ``/boom/plant_node:``, ``boom/plant_node:`` and ``boom: {plant_node: ...}`` all give the
    tokens ``('boom', 'plant_node')``; ``/**:`` gives ``('**',)``.
    """
    found: list[tuple[tuple[str, ...], dict[str, Any]]] = []
    for key, value in document.items():
        if key == 'ros__parameters':
            if not prefix:
                raise ConfigError(path, key, 'must sit below a node name')
            params = {} if value is None else value
            if not isinstance(params, dict):
                raise ConfigError(path, '/'.join(prefix), "'ros__parameters' must be a mapping")
            found.append((prefix, params))
            continue
        tokens = tuple(token for token in str(key).split('/') if token)
        if not isinstance(value, dict) or not tokens:
            name = '/'.join((*prefix, str(key)))
            raise ConfigError(path, name, "expected a node name with a 'ros__parameters' mapping")
        found.extend(_sections(value, path, (*prefix, *tokens)))
    return found


def _matches(pattern: tuple[str, ...], name: tuple[str, ...]) -> bool:
    """Match a node name as rcl does: ``**`` spans any number of tokens, ``*`` one token's text."""
    if not pattern:
        return not name
    head, rest = pattern[0], pattern[1:]
    if head == '**':
        return any(_matches(rest, name[skip:]) for skip in range(len(name) + 1))
    return bool(name) and fnmatch.fnmatchcase(name[0], head) and _matches(rest, name[1:])


def load_ros_parameters(
    path: str | Path,
    node_name: str,
    *,
    namespace: str = '',
) -> dict[str, Any]:
    """Return the ``ros__parameters`` mapping for one node from a ROS 2 parameter file.

    Node keys match as in rcl: a key names a fully qualified node (a bare ``plant_node:``
    is ``/plant_node``, the root namespace only), ``/**`` spans any namespace and ``*``
    any one name; every matching section applies, in file order, later entries winning.
    Nested mappings below ``ros__parameters`` are flattened to dotted names as rcl does.

    Args:
        path: The YAML file.
        node_name: The node's name, e.g. ``plant_node``.
        namespace: The node's namespace, e.g. ``/boom``.

    Raises:
        ConfigError: The file is unreadable, malformed, or has no section for the node.
    """
    document = read_yaml(path)
    if not isinstance(document, dict):
        raise ConfigError(path, None, 'top level must be a mapping of node names')
    fq_tokens = (*(token for token in namespace.split('/') if token), node_name)
    merged: dict[str, Any] = {}
    found = False
    for pattern, params in _sections(document, path):
        if _matches(pattern, fq_tokens):
            merged.update(_flatten(params))
            found = True
    if not found:
        fq_name = '/' + '/'.join(fq_tokens)
        raise ConfigError(path, None, f"no 'ros__parameters' section for node '{fq_name}'")
    return merged


def _flatten(mapping: dict[str, Any], prefix: str = '') -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in mapping.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            flat.update(_flatten(value, prefix=f'{name}.'))
        else:
            flat[name] = value
    return flat


def _coerce(value: Any, annotation: Any, *, path: str | Path | None, key: str) -> Any:
    """Check one value against a dataclass field annotation (float, int, bool, str, tuples)."""
    origin = get_origin(annotation)
    if origin in (Union, types.UnionType):
        options = get_args(annotation)
        if value is None and type(None) in options:
            return None
        errors = []
        for option in options:
            if option is type(None):
                continue
            try:
                return _coerce(value, option, path=path, key=key)
            except ConfigError as exc:
                errors.append(exc.message)
        raise ConfigError(path, key, '; '.join(errors))
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(path, key, f'expected a list, got {type(value).__name__}')
        args = get_args(annotation)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(item, args[0], path=path, key=key) for item in value)
        if len(args) != len(value):
            raise ConfigError(path, key, f'expected {len(args)} items, got {len(value)}')
        return tuple(
            _coerce(item, arg, path=path, key=key)
            for item, arg in zip(args, value, strict=True))
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, key, f'expected true or false, got {value!r}')
        return value
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, key, f'expected a number, got {value!r}')
        if not math.isfinite(float(value)):
            raise ConfigError(path, key, f'expected a finite number, got {value!r}')
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(path, key, f'expected an integer, got {value!r}')
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(path, key, f'expected a string, got {value!r}')
        return value
    return value


def dataclass_from_parameters(
    cls: type[T],
    parameters: dict[str, Any],
    *,
    path: str | Path | None = None,
    base: T | None = None,
) -> T:
    """Build a frozen parameter dataclass from a flat parameter mapping.

    Unknown keys and wrongly typed values are errors; missing keys keep the dataclass
    default (or the value in ``base``). The dataclass's own ``__post_init__`` validation
    (which raises ``ValueError``) is reported as a :class:`ConfigError` naming the file and,
    where the message starts with a field name, that key.

    Args:
        cls: A dataclass type.
        parameters: Flat ``name -> value`` mapping, e.g. from :func:`load_ros_parameters`.
        path: The file the mapping came from, for error messages.
        base: An instance whose values stand in for the defaults.

    Raises:
        ConfigError: Unknown key, wrong type, or a value the dataclass rejects.
    """
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f'{cls!r} is not a dataclass')
    hints = typing.get_type_hints(cls)
    fields = {field.name: field for field in dataclasses.fields(cls) if field.init}
    values: dict[str, Any] = {}
    for key, value in parameters.items():
        if key not in fields:
            known = ', '.join(sorted(fields))
            raise ConfigError(path, key, f'unknown parameter (known: {known})')
        values[key] = _coerce(value, hints[key], path=path, key=key)
    try:
        if base is not None:
            return dataclasses.replace(base, **values)  # type: ignore[type-var]
        return cls(**values)
    except ValueError as exc:
        message = str(exc)
        head, sep, tail = message.partition(':')
        if sep and head.strip() in fields:
            raise ConfigError(path, head.strip(), tail.strip()) from exc
        raise ConfigError(path, None, message) from exc
    except TypeError as exc:  # a required field without a default is missing
        raise ConfigError(path, None, str(exc)) from exc


def load_dataclass(
    cls: type[T],
    path: str | Path,
    node_name: str,
    *,
    namespace: str = '',
) -> T:
    """Load a node's parameter dataclass from a ROS 2 parameter file."""
    return dataclass_from_parameters(
        cls, load_ros_parameters(path, node_name, namespace=namespace), path=path)


def shipped_config_path(package: str, *parts: str, source_package_dir: str | Path) -> Path:
    """A file a package ships in its ``config/`` folder, wherever the package runs from.

    Looked for, in order: the source tree (``<source_package_dir>/config``, an editable or
    in-place run), every ``$AMENT_PREFIX_PATH`` entry's ``share/<package>/config`` (a sourced
    ROS 2 or colcon install space, as ament_index finds it), and ``<sys.prefix>/share``
    (a pip install).

    Args:
        package: The ROS package name, e.g. ``boomstab_sim``.
        *parts: Path below ``config/``, e.g. ``'scenarios', 'paper.yaml'``.
        source_package_dir: The package's folder in the source tree (the one holding
            ``package.xml``).

    Raises:
        ConfigError: The file is in none of those places (they are listed).
    """
    candidates = [Path(source_package_dir).joinpath('config', *parts)]
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            candidates.append(Path(prefix).joinpath('share', package, 'config', *parts))
    candidates.append(Path(sys.prefix).joinpath('share', package, 'config', *parts))
    for candidate in candidates:
        if candidate.exists():
            return candidate
    raise ConfigError(candidates[0], None, 'shipped file not found here nor in '
                      + ', '.join(str(c) for c in candidates[1:]))
