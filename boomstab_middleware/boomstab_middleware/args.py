"""``--ros-args`` command lines, parsed the way rcl parses them, for the DDS backend.

Supported inside ``--ros-args ... [--]`` (several such sections may appear)::

    -p name:=value | --param name:=value     parameter override, value parsed as YAML
    -r from:=to    | --remap from:=to        topic remap; __ns:=/boom and __node:=name too
    [node:]...                               a node-name prefix limits -p/-r to that node
    --params-file FILE                       ROS 2 parameter file (boomstab_middleware.paramfile)
    --log-level LEVEL | --log-level name:=LEVEL   debug, info, warn, error, fatal
    --enable-/--disable-rosout-logs, -stdout-logs, -external-lib-logs,
    --log-config-file F, --log-file-name N, -e/--enclave E   accepted and ignored

Anything outside those sections is returned as ``non_ros_args`` for the program. Any other
``--ros-args`` flag is an error (rcl also rejects unknown ROS arguments).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from boomstab_middleware.names import RosNameError, validate_namespace, validate_node_name
from boomstab_middleware.paramfile import ConfigError, load_ros_parameters

__all__ = [
    'LOG_LEVELS',
    'ParameterOverride',
    'RosArgs',
    'RosArgsError',
    'parse_parameter_value',
    'parse_ros_args',
    'remove_ros_args',
]

LOG_LEVELS = ('debug', 'info', 'warn', 'error', 'fatal')
# rcl options that only steer ROS's own logging or security: accepted so that a command line
# written for rclpy also starts a DDS-backend node, and otherwise ignored.
_IGNORED_FLAGS = frozenset({
    '--enable-rosout-logs', '--disable-rosout-logs', '--enable-stdout-logs',
    '--disable-stdout-logs', '--enable-external-lib-logs', '--disable-external-lib-logs',
})
_IGNORED_WITH_VALUE = frozenset({'--log-config-file', '--log-file-name', '-e', '--enclave'})


class RosArgsError(ValueError):
    """A malformed ``--ros-args`` command line (one line, suitable for printing)."""


@dataclass(frozen=True, kw_only=True)
class ParameterOverride:
    """One parameter value from the command line or a parameter file.

    Attributes:
        name: Parameter name (dotted for nested YAML keys).
        value: The value (bool, int, float, str or a list of one of those).
        source: Where it came from, for error messages ('-p' or the file path).
    """

    name: str
    value: Any
    source: str


@dataclass(frozen=True, kw_only=True)
class RosArgs:
    """The ROS part of a command line, resolved for one node.

    Attributes:
        node_name: ``__node`` remap, or None to keep the program's default.
        namespace: ``__ns`` remap (normalised), or None for the default.
        remaps: Topic remaps, ``from -> to`` as written (expanded later by the node).
        parameter_overrides: In command-line order; later entries win.
        params_files: ``--params-file`` paths in order.
        log_level: Requested log level or None.
        non_ros_args: Arguments outside ``--ros-args`` sections.
    """

    node_name: str | None = None
    namespace: str | None = None
    remaps: tuple[tuple[str, str], ...] = ()
    parameter_overrides: tuple[ParameterOverride, ...] = ()
    params_files: tuple[Path, ...] = ()
    log_level: str | None = None
    non_ros_args: tuple[str, ...] = field(default=())

    def parameters_for(self, node_name: str, namespace: str) -> dict[str, ParameterOverride]:
        """Merge the parameter files and ``-p`` overrides for the node actually created.

        Files are read here (so a ``__node`` or ``__ns`` remap picks the right section);
        a file without a section for the node contributes nothing, as in rcl.

        Raises:
            ConfigError: A file is unreadable or malformed.
        """
        merged: dict[str, ParameterOverride] = {}
        for path in self.params_files:
            try:
                values = load_ros_parameters(path, node_name, namespace=namespace)
            except ConfigError as exc:
                if exc.key is None and 'no \'ros__parameters\' section' in exc.message:
                    continue
                raise
            for name, value in values.items():
                merged[name] = ParameterOverride(name=name, value=value, source=str(path))
        for override in self.parameter_overrides:
            merged[override.name] = override
        return merged


def parse_parameter_value(text: str) -> Any:
    """Parse a ``-p name:=value`` value as rcl does (YAML scalar or flow list).

    YAML 1.1 reads ``1e-3`` as a string; rcl (strtod) reads it as a double, so such strings
    are retried as numbers.
    """
    try:
        value = yaml.safe_load(text) if text.strip() else ''
    except yaml.YAMLError:
        return text
    if value is None:
        return text
    if isinstance(value, str):
        quoted = text.strip()[:1] in ('"', "'")
        return value if quoted else _number_or_string(value)
    return value


def _number_or_string(text: str) -> Any:
    try:
        return int(text)
    except ValueError:
        pass
    try:
        number = float(text)
    except ValueError:
        return text
    return number if math.isfinite(number) or text.lower() in ('inf', '-inf', 'nan') else text


def _split_assignment(flag: str, text: str | None) -> tuple[str | None, str, str]:
    if text is None:
        raise RosArgsError(f"'{flag}' needs an argument 'name:=value'")
    if ':=' not in text:
        raise RosArgsError(f"'{flag} {text}': expected 'name:=value'")
    lhs, rhs = text.split(':=', 1)
    node: str | None = None
    if ':' in lhs:
        node, lhs = lhs.split(':', 1)
    if not lhs:
        raise RosArgsError(f"'{flag} {text}': empty name before ':='")
    return node, lhs, rhs


def parse_ros_args(argv: Sequence[str], *, node_name: str | None = None) -> RosArgs:
    """Parse a command line (without the program name).

    Args:
        argv: The arguments, e.g. ``sys.argv[1:]``.
        node_name: The node's default name; arguments prefixed ``othernode:`` are dropped.

    Raises:
        RosArgsError: Unknown flag, missing value, bad name, bad log level, missing file.
    """
    new_name: str | None = None
    namespace: str | None = None
    remaps: list[tuple[str | None, tuple[str, str]]] = []
    overrides: list[tuple[str | None, ParameterOverride]] = []
    files: list[Path] = []
    log_level: str | None = None
    others: list[str] = []
    in_ros = False
    args = list(argv)
    index = 0

    def take_value(flag: str) -> str | None:
        nonlocal index
        index += 1
        if index >= len(args) or args[index] in ('--ros-args', '--'):
            return None
        return args[index]

    while index < len(args):
        arg = args[index]
        if arg == '--ros-args':
            in_ros = True
        elif not in_ros:
            others.append(arg)
        elif arg == '--':
            in_ros = False
        elif arg in ('-p', '--param'):
            target, name, text = _split_assignment(arg, take_value(arg))
            if not text:
                raise RosArgsError(f"'{arg} {name}:=': empty value (rcl rejects it too)")
            overrides.append((target, ParameterOverride(
                name=name, value=parse_parameter_value(text), source='-p')))
        elif arg in ('-r', '--remap'):
            target, lhs, rhs = _split_assignment(arg, take_value(arg))
            if lhs.startswith('__') and target is not None and target != node_name:
                pass  # a name or namespace remap for another node (by its original name)
            elif lhs == '__ns':
                try:
                    namespace = validate_namespace(rhs)
                except RosNameError as exc:
                    raise RosArgsError(f"'-r __ns:={rhs}': {exc}") from exc
                if not rhs.startswith('/'):
                    raise RosArgsError(f"'-r __ns:={rhs}': the namespace must be absolute")
            elif lhs in ('__node', '__name'):
                try:
                    new_name = validate_node_name(rhs)
                except RosNameError as exc:
                    raise RosArgsError(f"'-r {lhs}:={rhs}': {exc}") from exc
            elif lhs.startswith('__'):
                raise RosArgsError(f"'-r {lhs}:={rhs}': unsupported special remap '{lhs}'")
            else:
                if not rhs:
                    raise RosArgsError(f"'-r {lhs}:=': empty replacement name")
                remaps.append((target, (lhs, rhs)))
        elif arg == '--params-file':
            value = take_value(arg)
            if value is None:
                raise RosArgsError("'--params-file' needs a file name")
            path = Path(value)
            if not path.is_file():
                raise RosArgsError(f"'--params-file {value}': no such file")
            files.append(path)
        elif arg == '--log-level':
            value = take_value(arg)
            if value is None:
                raise RosArgsError("'--log-level' needs a level")
            level = value.split(':=', 1)[1] if ':=' in value else value
            if level.lower() not in LOG_LEVELS:
                raise RosArgsError(
                    f"'--log-level {value}': level must be one of {', '.join(LOG_LEVELS)}")
            log_level = level.lower()
        elif arg in _IGNORED_FLAGS:
            pass
        elif arg in _IGNORED_WITH_VALUE:
            if take_value(arg) is None:
                raise RosArgsError(f"'{arg}' needs a value")
        else:
            raise RosArgsError(
                f"unknown ROS argument '{arg}' (supported: -p/--param, -r/--remap, "
                '--params-file, --log-level, and rcl\'s logging and enclave options, '
                'which are accepted and ignored)')
        index += 1
    # Node-targeted topic remaps and parameters match the node's final name, wherever the
    # __node remap stands on the command line (as rcl does).
    final_name = new_name or node_name

    def mine(target: str | None) -> bool:
        return target is None or target == final_name

    return RosArgs(
        node_name=new_name, namespace=namespace,
        remaps=tuple(rule for target, rule in remaps if mine(target)),
        parameter_overrides=tuple(o for target, o in overrides if mine(target)),
        params_files=tuple(files), log_level=log_level, non_ros_args=tuple(others))


def remove_ros_args(argv: Sequence[str]) -> list[str]:
    """Return the arguments outside ``--ros-args`` sections (like rclpy's helper).

    Raises:
        RosArgsError: The ROS part is malformed.
    """
    return list(parse_ros_args(argv).non_ros_args)
