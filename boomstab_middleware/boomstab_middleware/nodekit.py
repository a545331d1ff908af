"""What the three boomstab nodes share, written once against the seam (both backends).

- :func:`declare_dataclass`: declare every field of a frozen parameter dataclass as a ROS
  parameter (default from the shipped YAML file, description from that file's comment on the
  key), then build the dataclass from the declared values with
  :func:`boomstab_middleware.paramfile.dataclass_from_parameters`, so validation errors read
  the same in both backends.
- :func:`reconfigure_on_change`: the parameters a node lets change at run time (rclpy's
  parameter services), validated by rebuilding the frozen dataclass; a rejected value comes
  back with the dataclass's message as the ``SetParametersResult`` reason.
- :class:`StampJoin`: inputs of one control step collected by header stamp (lockstep).
- :func:`wait_for_matches`: wait until publishers have their subscribers and subscriptions
  their publishers.
- :class:`StagedServer` (spun by :func:`serve_in_stages` for a node alone): a lockstep node's
  start-up (create, wait for both sides of each match, create the next), then its processing.
- :func:`diagnostic_array`: a ``diagnostic_msgs/DiagnosticArray`` of counters.
- :func:`set_stamp_ns`: an exact integer-nanosecond stamp.

No maths here and no backend import: message classes come from
:func:`boomstab_middleware.message_type`.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
import typing
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from boomstab_middleware.backend import message_type
from boomstab_middleware.descriptors import ParamSpec
from boomstab_middleware.paramfile import (
    ConfigError,
    dataclass_from_parameters,
    load_ros_parameters,
)
from boomstab_middleware.qos import DEFAULT_QOS
from boomstab_middleware.timeutil import split_nanoseconds

__all__ = [
    'ABSENT_PREFIX',
    'Periodic',
    'StagedServer',
    'StampJoin',
    'absent_inputs',
    'absent_marker_frame',
    'declare_dataclass',
    'declare_node_parameters',
    'diagnostic_array',
    'diagnostics_publisher',
    'reconfigure_on_change',
    'require_positive',
    'serve_after_match',
    'serve_in_stages',
    'set_stamp_ns',
    'spin_server',
    'wait_for_matches',
    'warn_counted',
    'yaml_value_comments',
]

T = TypeVar('T')
U = TypeVar('U')

_KEY_COMMENT = re.compile(
    r'''^\s+([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(?:'[^']*'|"[^"]*"|[^#\s'"][^#]*?)\s+#\s*(.+?)\s*$''')


def yaml_value_comments(path: str | Path) -> dict[str, str]:
    """The comment written beside each ``key: value`` line of a parameter file.

    The shipped files carry each value's unit and source in that comment; it becomes the
    parameter's description. Lines without a comment are skipped; an unreadable file gives {}.
    """
    try:
        lines = Path(path).read_text(encoding='utf-8').splitlines()
    except OSError:
        return {}
    comments: dict[str, str] = {}
    for line in lines:
        match = _KEY_COMMENT.match(line)
        if match:
            comments.setdefault(match.group(1), match.group(2))
    return comments


def _declared_default(value: Any, annotation: Any) -> Any:
    """A default with the ROS parameter type the field needs (float fields stay doubles)."""
    if annotation is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, tuple):
        return list(value)
    return value


def declare_dataclass(
    node: Any,
    cls: type[T],
    *,
    defaults_file: str | Path | None = None,
    section: str | None = None,
    descriptions: Mapping[str, str] | None = None,
    runtime: Mapping[str, ParamSpec] | None = None,
) -> T:
    """Declare one parameter per dataclass field and build the dataclass from their values.

    Every parameter gets a descriptor (:class:`ParamSpec`): those named in ``runtime`` with
    their unit and range and changeable at run time, every other one read-only (changing it
    mid-run is unsafe: one machine, one parameter set).

    Args:
        node: The node (``declare_parameter(name, default, description)``).
        cls: A frozen parameter dataclass whose ``__post_init__`` validates.
        defaults_file: Shipped ROS parameter file whose values replace the dataclass
            defaults (and whose comments describe the parameters); None: dataclass defaults.
        section: Node section in ``defaults_file`` (default the node's name).
        descriptions: Descriptions by field name (win over the file's comments).
        runtime: The fields that may change at run time, with unit and range (their
            description, if empty, comes from the file's comment).

    Returns:
        The dataclass built from the declared values (file and ``-p`` overrides applied).

    Raises:
        ConfigError: The shipped file is unusable, or a value the dataclass rejects (the
            message names the key and the node).
    """
    shipped: dict[str, Any] = {}
    comments: dict[str, str] = {}
    if defaults_file is not None:
        shipped = load_ros_parameters(defaults_file, section or node.get_name())
        dataclass_from_parameters(cls, shipped, path=defaults_file)  # the shipped file is valid
        comments = yaml_value_comments(defaults_file)
    comments.update(descriptions or {})
    hints = typing.get_type_hints(cls)
    values: dict[str, Any] = {}
    for field in dataclasses.fields(cls):  # type: ignore[arg-type]
        if not field.init:
            continue
        if field.name in shipped:
            default = shipped[field.name]
        elif field.default is not dataclasses.MISSING:
            default = field.default
        elif field.default_factory is not dataclasses.MISSING:
            default = field.default_factory()
        else:
            raise ConfigError(defaults_file, field.name, 'no default to declare it with')
        default = _declared_default(default, hints[field.name])
        description = comments.get(field.name, f'{field.name} ({hints[field.name]})')
        spec = (runtime or {}).get(field.name)
        spec = (ParamSpec(description=description) if spec is None else dataclasses.replace(
            spec, description=spec.description or description))
        values[field.name] = node.declare_parameter(field.name, default, spec).value
    return dataclass_from_parameters(
        cls, values, path=f'{node.get_fully_qualified_name()} parameters')


def declare_node_parameters(
    node: Any,
    core_cls: type[T],
    options_cls: type[U],
    *,
    defaults_file: str | Path,
    section: str,
    descriptions: Mapping[str, str],
    runtime: Mapping[str, ParamSpec] | None = None,
) -> tuple[T, U]:
    """A node's two parameter sets: its core's (shipped file) and its own options.

    Args:
        node: The node.
        core_cls: The core's parameter dataclass, defaults from ``defaults_file``.
        options_cls: The node-level options dataclass, defaults from its fields.
        defaults_file: The shipped parameter file of the core.
        section: Node section in that file.
        descriptions: Descriptions of the options.
        runtime: The core fields changeable at run time (see :func:`declare_dataclass`).

    Raises:
        ConfigError: As :func:`declare_dataclass`.
    """
    core = declare_dataclass(node, core_cls, defaults_file=defaults_file, section=section,
                             runtime=runtime)
    options = declare_dataclass(node, options_cls, descriptions=descriptions)
    return core, options


def require_positive(options: Any, names: Iterable[str]) -> None:
    """For ``__post_init__``: each named attribute must be a finite number > 0.

    Raises:
        ValueError: ``'<name>: must be finite and > 0, got ...'``.
    """
    for name in names:
        value = getattr(options, name)
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f'{name}: must be finite and > 0, got {value!r}')


def diagnostics_publisher(node: Any) -> Any:
    """The node's ``/diagnostics`` publisher (DiagnosticArray, ROS default QoS)."""
    return node.create_publisher(message_type('diagnostic_msgs/msg/DiagnosticArray'),
                                 '/diagnostics', DEFAULT_QOS)


ABSENT_PREFIX = 'absent:'
"""``header.frame_id`` of a lockstep marker: ``absent:<input>[,<input>...]`` at stamp t_k says
those inputs of step k will not come (a fault injector sends it on the way into a node)."""


def absent_marker_frame(names: Iterable[str]) -> str:
    """The ``header.frame_id`` of a marker for ``names``."""
    return ABSENT_PREFIX + ','.join(sorted(names))


def absent_inputs(frame_id: str) -> list[str] | None:
    """The inputs a marker names, or None for a message that is no marker."""
    if not frame_id.startswith(ABSENT_PREFIX):
        return None
    return [name for name in frame_id[len(ABSENT_PREFIX):].split(',') if name]


def set_stamp_ns(stamp: Any, nanoseconds: int) -> None:
    """Write integer nanoseconds into a builtin_interfaces/Time (exact, no float round trip)."""
    stamp.sec, stamp.nanosec = split_nanoseconds(int(nanoseconds))


def diagnostic_array(
    stamp_ns: int,
    *,
    name: str,
    hardware_id: str,
    level: str,
    message: str,
    values: Mapping[str, Any],
) -> Any:
    """A ``diagnostic_msgs/DiagnosticArray`` with one status.

    Args:
        stamp_ns: Header stamp (ns).
        name: Status name, e.g. ``/boom/plant_node: lockstep``.
        hardware_id: What the status is about.
        level: ``'OK'``, ``'WARN'``, ``'ERROR'`` or ``'STALE'`` (the message constants, which
            have each backend's type for the ``byte`` field).
        message: Summary text.
        values: Counters and values (written with ``str``).
    """
    array_type = message_type('diagnostic_msgs/msg/DiagnosticArray')
    status_type = message_type('diagnostic_msgs/msg/DiagnosticStatus')
    key_value_type = message_type('diagnostic_msgs/msg/KeyValue')
    array = array_type()
    set_stamp_ns(array.header.stamp, stamp_ns)
    status = status_type()
    status.level = getattr(status_type, level)
    status.name = name
    status.message = message
    status.hardware_id = hardware_id
    entries = []
    for key, value in values.items():
        entry = key_value_type()
        entry.key = key
        entry.value = str(value)
        entries.append(entry)
    status.values = entries
    array.status = [status]
    return array


class StampJoin:
    """Messages of several inputs grouped by header stamp; complete groups come out in order.

    Lockstep: every input of step k carries the stamp t_k. A group is complete once every
    named input has arrived for its stamp. Taking a complete group drops the incomplete groups
    older than it (counted in :attr:`dropped`); a message older than the last group taken is
    counted in :attr:`late` and ignored.

    Args:
        names: The inputs that make a group complete.
        max_pending: Groups kept waiting at most (the oldest is dropped beyond it).
    """

    def __init__(self, names: Iterable[str], *, max_pending: int = 1000) -> None:
        self.names = frozenset(names)
        self.max_pending = max_pending
        self._groups: dict[int, dict[str, Any]] = {}
        self._first_seen: dict[int, float] = {}
        self.last_taken_ns: int | None = None
        self.dropped = 0
        self.late = 0

    def add(self, name: str, stamp_ns: int, value: Any) -> None:
        """Store one input (a repeated input for the same stamp replaces the earlier one)."""
        if name not in self.names:
            raise KeyError(f"input '{name}' is not one of {sorted(self.names)}")
        if self.last_taken_ns is not None and stamp_ns <= self.last_taken_ns:
            self.late += 1
            return
        group = self._groups.setdefault(stamp_ns, {})
        self._first_seen.setdefault(stamp_ns, time.monotonic())
        group[name] = value
        while len(self._groups) > self.max_pending:
            self._discard(min(self._groups))
            self.dropped += 1

    def _discard(self, stamp_ns: int) -> dict[str, Any]:
        self._first_seen.pop(stamp_ns, None)
        return self._groups.pop(stamp_ns)

    def oldest(self) -> tuple[int, dict[str, Any], float] | None:
        """(stamp, inputs so far, wall seconds since its first input) of the oldest group."""
        if not self._groups:
            return None
        stamp_ns = min(self._groups)
        return stamp_ns, self._groups[stamp_ns], time.monotonic() - self._first_seen[stamp_ns]

    def age(self, stamp_ns: int) -> float:
        """Wall seconds since the first input of the group ``stamp_ns`` arrived (0 if none)."""
        first = self._first_seen.get(stamp_ns)
        return 0.0 if first is None else time.monotonic() - first

    def complete(self) -> tuple[int, dict[str, Any]] | None:
        """The oldest complete group, without taking it."""
        done = [stamp for stamp, group in self._groups.items() if self.names <= group.keys()]
        if not done:
            return None
        stamp_ns = min(done)
        return stamp_ns, self._groups[stamp_ns]

    def take(self, stamp_ns: int) -> dict[str, Any]:
        """Remove and return the group of ``stamp_ns`` (complete or not) and every older one."""
        for older in [stamp for stamp in self._groups if stamp < stamp_ns]:
            self._discard(older)
            self.dropped += 1
        self.last_taken_ns = stamp_ns
        return self._discard(stamp_ns)

    def __len__(self) -> int:
        """Groups waiting."""
        return len(self._groups)


def _missing(node: Any, *, subscribers: Sequence[tuple[Any, int]],
             publishers: Sequence[tuple[str, int]],
             subscriptions: Sequence[tuple[Any, int]]) -> list[str]:
    """The matches still short (see :func:`wait_for_matches`), as readable text."""
    short = [f'{pub.topic_name} ({pub.get_subscription_count()}/{count} subscribers)'
             for pub, count in subscribers if pub.get_subscription_count() < count]
    short += [f'{topic} ({node.count_publishers(topic)}/{count} publishers)'
              for topic, count in publishers if node.count_publishers(topic) < count]
    short += [f'{sub.topic_name} ({sub.get_publisher_count()}/{count} matched publishers)'
              for sub, count in subscriptions if sub.get_publisher_count() < count]
    return short


def wait_for_matches(
    node: Any,
    *,
    subscribers: Iterable[tuple[Any, int]] = (),
    publishers: Iterable[tuple[str, int]] = (),
    subscriptions: Iterable[tuple[Any, int]] = (),
    timeout_sec: float,
) -> list[str]:
    """Spin until each publisher has its subscribers and each topic its publishers.

    Samples written before a reader has matched are lost, so a lockstep loop waits first. A
    match has two sides: the writer's (``publisher.get_subscription_count()``) and the
    reader's (``subscription.get_publisher_count()``); each side learns of the other from the
    other's announcement, so one side can be matched while the other still drops what arrives.

    Args:
        node: The node (spun meanwhile).
        subscribers: ``(publisher, at least this many matched subscriptions)`` pairs (the
            writer's side).
        publishers: ``(topic, at least this many publishers)`` pairs, counted with
            ``node.count_publishers`` (on rclpy every publisher in the graph, on the DDS
            backend the writers matched to this node's readers).
        subscriptions: ``(subscription, at least this many matched publishers)`` pairs (the
            reader's side, ``get_publisher_count``, on both backends).
        timeout_sec: Wall seconds to wait at most.

    Returns:
        The topics still short of matches (empty when all matched).
    """
    wanted = {'subscribers': list(subscribers), 'publishers': list(publishers),
              'subscriptions': list(subscriptions)}

    def missing() -> list[str]:
        return _missing(node, **wanted)

    deadline = time.monotonic() + timeout_sec
    while missing() and node.ok():
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            break
        node.spin_once(min(0.01, remaining))
    return missing()


class Periodic:
    """Due once per period of message time (e.g. diagnostics at 1 Hz of simulation time).

    Args:
        period_ns: The period (ns), > 0.
    """

    def __init__(self, period_ns: int) -> None:
        if period_ns <= 0:
            raise ValueError(f'period_ns: must be > 0, got {period_ns}')
        self.period_ns = int(period_ns)
        self._next_ns: int | None = None

    def due(self, stamp_ns: int) -> bool:
        """True at the first stamp and then at the first stamp of each later period."""
        if self._next_ns is not None and stamp_ns < self._next_ns:
            return False
        self._next_ns = (stamp_ns // self.period_ns + 1) * self.period_ns
        return True


def warn_counted(logger: Any, count: int, message: str) -> None:
    """Log ``message`` at the 1st, 10th, 100th, ... occurrence of one kind of problem."""
    if count >= 1 and str(count).rstrip('0') == '1':
        logger.warning(f'{message} (occurrence {count})')


def serve_after_match(
    node: Any,
    *,
    subscribers: Iterable[tuple[Any, int]],
    timeout_sec: float,
    subscribe: Callable[[], None],
    process: Callable[[], None],
) -> int:
    """Wait for the publishers' subscribers, then subscribe, then spin and process until shutdown.

    Subscribing only after the own outputs have matched means that once an upstream node sees
    these subscriptions, nothing this node answers can be lost (lockstep start-up). On a
    timeout it warns and subscribes anyway.

    Args:
        node: The node.
        subscribers: As :func:`wait_for_matches`.
        timeout_sec: Wall seconds to wait for them.
        subscribe: Creates the input subscriptions.
        process: Called after every ``spin_once`` (at least every 10 ms): handles what is
            ready, including wall-clock timeouts.

    Returns:
        0 (after SIGINT/SIGTERM or shutdown).
    """
    short = wait_for_matches(node, subscribers=subscribers, timeout_sec=timeout_sec)
    if short:
        node.get_logger().warning(
            f'subscribing without a full match after {timeout_sec} s: {", ".join(short)}')
    subscribe()
    while node.ok():
        node.spin_once(0.01)
        process()
    return 0


def _is_subscription(entity: Any) -> bool:
    return callable(getattr(entity, 'get_publisher_count', None))


class StagedServer:
    """A lockstep node's start-up in stages, then its processing, one non-blocking tick at a time.

    Each stage creates publishers or subscriptions and returns ``(entity, count)`` pairs; the
    next stage starts once each publisher has ``count`` matched subscriptions and each
    subscription ``count`` matched publishers (its own, reader side). Creating an entity only
    after the previous ones have matched on this node's side is how a node tells its peers
    "ready": a peer that waits for that entity knows the earlier ones cannot drop a sample.
    Callbacks run meanwhile (inputs that arrive are kept for ``process``). A stage that does
    not match within ``timeout_sec`` is warned about and the start-up carries on.

    :meth:`tick` never spins: a node alone spins and ticks in :func:`serve_in_stages`; nodes
    composed into one process (:mod:`boomstab_middleware.compose`) share one spin and tick
    every server after it.

    Args:
        node: The node.
        stages: Callables run in order, each returning what to wait for.
        timeout_sec: Wall seconds to wait per stage.
        process: Called on every tick once started.
        on_serving: Called once, when the start-up is done and serving begins.
    """

    def __init__(
        self,
        node: Any,
        *,
        stages: Sequence[Callable[[], Iterable[tuple[Any, int]]]],
        timeout_sec: float,
        process: Callable[[], None],
        on_serving: Callable[[], None] | None = None,
    ) -> None:
        self.node = node
        self.stages = list(stages)
        self.timeout_sec = timeout_sec
        self.process = process
        self.on_serving = on_serving
        self.serving = False
        self._wanted: list[tuple[Any, int]] | None = None
        self._deadline = 0.0

    def tick(self) -> None:
        """Advance the start-up as far as the matches allow, or process once serving."""
        while not self.serving:
            if self._wanted is None:
                if not self.stages:
                    self.node.get_logger().info('start-up done: every stage matched, serving')
                    self.serving = True
                    if self.on_serving is not None:
                        self.on_serving()
                    break
                self._wanted = list(self.stages.pop(0)())
                self._deadline = time.monotonic() + self.timeout_sec
            short = _missing(
                self.node, subscribers=[p for p in self._wanted if not _is_subscription(p[0])],
                publishers=[],
                subscriptions=[p for p in self._wanted if _is_subscription(p[0])])
            if short and time.monotonic() < self._deadline:
                return
            if short:
                self.node.get_logger().warning(
                    f'carrying on without a full match after {self.timeout_sec} s: '
                    f'{", ".join(short)}')
            self._wanted = None
        self.process()


def serve_in_stages(node: Any, **options: Any) -> int:
    """A node alone: a :class:`StagedServer` (``options`` are its own) spun and ticked.

    Returns:
        0 (after SIGINT/SIGTERM or shutdown).
    """
    return spin_server(node, StagedServer(node, **options))


def spin_server(node: Any, server: Any) -> int:
    """Spin ``node`` (at least every 10 ms) and tick ``server`` after each spin, until shutdown.

    Returns:
        0 (after SIGINT/SIGTERM or shutdown).
    """
    while node.ok():
        node.spin_once(0.01)
        server.tick()
    return 0


def reconfigure_on_change(
    node: Any,
    *,
    names: Iterable[str],
    current: Callable[[], T],
    apply: Callable[[T], None],
) -> bool:
    """Let ``names`` of a frozen parameter dataclass change at run time.

    A change (``ros2 param set``, an rclpy parameter client, ``set_parameters``) is validated
    by rebuilding the dataclass from ``current()`` with the new values: what its
    ``__post_init__`` rejects is refused with that message as the reason and nothing changes;
    what it accepts is handed to ``apply`` before the next callback runs (the same thread as
    the node's processing, so a step never sees half a change). Changes of other parameters
    are left to the descriptors (read-only ones are refused by rclpy).

    Returns:
        True where the backend offers run-time changes (rclpy), False on the DDS backend.
    """
    wanted = frozenset(names)

    def on_change(changes: dict[str, Any]) -> str | None:
        mine = {name: value for name, value in changes.items() if name in wanted}
        if not mine:
            return None
        try:
            updated = dataclasses.replace(current(), **mine)  # type: ignore[type-var]
        except (ValueError, TypeError) as exc:
            return str(exc)
        apply(updated)
        node.get_logger().info('parameters changed at run time: ' + ', '.join(
            f'{name}={value!r}' for name, value in sorted(mine.items())))
        return None

    return bool(node.on_parameter_change(on_change))
