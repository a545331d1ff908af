"""ROS-free backend on Cyclone DDS (``cyclonedds`` from PyPI) speaking the ROS 2 Jazzy wire format.

What makes a ROS 2 Jazzy node (rmw_fastrtps_cpp or rmw_cyclonedds_cpp) talk to ours:

- DDS topic ``rt`` + fully qualified ROS name; DDS type ``pkg::msg::dds_::Name_``; final
  types, XCDR1 pinned on topics, readers and writers (XCDR2 makes Fast DDS 2.9 and Cyclone C
  peers drop every sample);
- the QoS of :mod:`boomstab_middleware.qos` set explicitly, as rmw_cyclonedds_cpp sets it
  (``create_readwrite_qos``: autodispose off, infinite reliable blocking time, automatic
  liveliness with infinite lease);
- ``typehash=RIHS01_<hex>;`` in each reader's and writer's USER_DATA and ``enclave=/;`` in the
  participant's;
- ``ros_discovery_info`` (rmw_dds_common/msg/ParticipantEntitiesInfo: participant GUID and,
  per node, its namespace, name and reader/writer GUIDs) published reliable, transient-local,
  keep-last 1, so ``ros2 node list`` on a ROS machine shows our nodes;
- ``ROS_DOMAIN_ID``; discovery on this host only unless ``ROS_AUTOMATIC_DISCOVERY_RANGE``
  says SUBNET (see :func:`cyclone_config`).

One :class:`DdsContext` (one DDS participant, like one rclpy context) serves every node of a
process; each :class:`DdsNode` has its own wait set and runs its callbacks in ``spin_once``.
"""

from __future__ import annotations

import ctypes
import enum
import logging
import math
import os
import sys
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from cyclonedds._clayer import ddspy_take, ddspy_write
from cyclonedds.core import (
    DDSException,
    GuardCondition,
    InstanceState,
    Policy,
    Qos,
    ReadCondition,
    SampleState,
    ViewState,
    WaitSet,
)
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter, Publisher
from cyclonedds.sub import DataReader, Subscriber
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from boomstab_middleware.api import (
    ClockLike,
    NodeLike,
    PublisherLike,
    SubscriptionLike,
    TimerLike,
)
from boomstab_middleware.args import RosArgs, parse_ros_args
from boomstab_middleware.cyclone_uri import UserConfigError, read_user_config
from boomstab_middleware.dds_types import message_class
from boomstab_middleware.descriptors import ParamSpec
from boomstab_middleware.fastcdr import decoder, encoder
from boomstab_middleware.names import (
    dds_topic_name,
    expand_topic_name,
    fully_qualified_node_name,
    validate_namespace,
    validate_node_name,
)
from boomstab_middleware.parameters import Parameter, ParameterStore
from boomstab_middleware.qos import (
    CLOCK_QOS,
    Durability,
    History,
    QosProfile,
    Reliability,
    as_qos_profile,
)
from boomstab_middleware.timeutil import split_nanoseconds, stamp_to_nanoseconds
from boomstab_middleware.typestore import type_hash
from boomstab_middleware.waiting import spin_until

__all__ = [
    'DISCOVERY_TOPIC',
    'DdsClock',
    'DdsContext',
    'DdsNode',
    'DdsPublisher',
    'DdsSubscription',
    'DdsTime',
    'DdsTimer',
    'DiscoveryRange',
    'MiddlewareError',
    'cyclone_config',
    'dds_qos',
    'default_context',
    'discovery_range_from_env',
    'domain_id_from_env',
    'shutdown_default_context',
]

DISCOVERY_TOPIC = 'ros_discovery_info'  # rmw_dds_common's graph topic (no 'rt' prefix)
DISCOVERY_TYPE = 'rmw_dds_common/msg/ParticipantEntitiesInfo'
MAX_DOMAIN_ID = 232  # rcl's limit: the RTPS port mapping overflows 16 bits above it
_WAIT_SLICE_NS = 100_000_000  # [ns] longest blocking wait, so signal handlers get to run
_TAKE_BATCH = 256  # samples taken per reader per wake-up
_ANY_SAMPLE = SampleState.Any | ViewState.Any | InstanceState.Any  # take's default mask


class MiddlewareError(RuntimeError):
    """A DDS entity could not be created or used (the message says which and why)."""


class DiscoveryRange(enum.Enum):
    """``ROS_AUTOMATIC_DISCOVERY_RANGE`` values (rmw_discovery_options_t)."""

    LOCALHOST = 'LOCALHOST'
    SUBNET = 'SUBNET'
    OFF = 'OFF'
    SYSTEM_DEFAULT = 'SYSTEM_DEFAULT'


def _matched(get: Callable[[], list[int]]) -> list[int]:
    """Handles from a cyclonedds ``get_matched_*`` call, robust to discovery racing it.

    cyclonedds 0.10 sizes its handle array with one call and fills it with a second; a match
    arriving in between makes the second return more handles than the array holds, and the
    Python list comprehension raises ``IndexError``. The match set is then re-read.
    """
    for _ in range(99):
        try:
            return get()
        except IndexError:
            continue
    return get()


def domain_id_from_env() -> int:
    """``ROS_DOMAIN_ID`` (default 0).

    Raises:
        MiddlewareError: Not an integer in [0, 232].
    """
    text = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return 0
    try:
        domain_id = int(text)
    except ValueError:
        raise MiddlewareError(f"ROS_DOMAIN_ID='{text}': not an integer") from None
    if not 0 <= domain_id <= MAX_DOMAIN_ID:
        raise MiddlewareError(f'ROS_DOMAIN_ID={domain_id}: must be in [0, {MAX_DOMAIN_ID}]')
    return domain_id


def discovery_range_from_env() -> DiscoveryRange:
    """``ROS_AUTOMATIC_DISCOVERY_RANGE``; LOCALHOST when unset.

    ROS 2 Jazzy defaults to SUBNET: this backend keeps a simulation off the network unless
    asked. The deprecated
    ``ROS_LOCALHOST_ONLY=1`` also means LOCALHOST.

    Raises:
        MiddlewareError: An unknown value.
    """
    text = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip().upper()
    if not text or os.environ.get('ROS_LOCALHOST_ONLY', '').strip() == '1':
        return DiscoveryRange.LOCALHOST
    try:
        return DiscoveryRange(text)
    except ValueError:
        known = ', '.join(item.value for item in DiscoveryRange)
        raise MiddlewareError(
            f"ROS_AUTOMATIC_DISCOVERY_RANGE='{text}': expected one of {known}") from None


def static_peers_from_env() -> list[str]:
    """``ROS_STATIC_PEERS``: ';'-separated host names or addresses."""
    return [peer.strip() for peer in os.environ.get('ROS_STATIC_PEERS', '').split(';')
            if peer.strip()]


def cyclone_config(discovery_range: DiscoveryRange, static_peers: list[str] | None = None,
                   *, user_uri: str | None = None) -> str:
    """Rmw_cyclonedds_cpp's (Jazzy) configuration for a range, composed with the user's own.

    LOCALHOST: multicast off, participant index auto (at most 32 per host), localhost and
    the static peers as unicast discovery peers, and, stricter than rmw, the loopback
    interface only (nothing leaves the host). SUBNET: Cyclone's defaults (multicast
    discovery on the chosen interface) plus static peers. OFF: no multicast and a
    per-process discovery tag. The user's configuration (``user_uri``, default
    ``$CYCLONEDDS_URI``) comes after ours, as rmw appends it, and each of our settings that it
    sets itself is left out (interfaces, multicast, participant index, tag): the user's win.

    Raises:
        MiddlewareError: A ``CYCLONEDDS_URI`` source cannot be read (one line with the fix).
    """
    try:
        user = read_user_config(user_uri)
    except UserConfigError as exc:
        raise MiddlewareError(str(exc)) from None

    def ours(setting: str) -> bool:
        return user is None or not user.overrides(setting)

    peers = list(static_peers or [])
    general = ''
    discovery = ''
    index = ('<ParticipantIndex>auto</ParticipantIndex>'
             '<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>')
    if discovery_range is DiscoveryRange.LOCALHOST:
        if ours('interfaces'):
            general += '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
        if ours('multicast'):
            general += '<AllowMulticast>false</AllowMulticast>'
        peers = ['localhost', *peers]
        discovery = index if ours('participant_index') else ''
    elif discovery_range is DiscoveryRange.OFF:
        if ours('multicast'):
            general += '<AllowMulticast>false</AllowMulticast>'
        if ours('participant_index'):
            discovery += '<ParticipantIndex>none</ParticipantIndex>'
        if ours('tag'):
            discovery += f'<Tag>ros_discovery_off_{os.getpid()}</Tag>'
        peers = []
    elif discovery_range is DiscoveryRange.SUBNET:
        discovery = index if peers and ours('participant_index') else ''
    else:
        peers = []
    if peers:
        discovery += '<Peers>' + ''.join(f'<Peer address="{peer}"/>' for peer in peers) + \
            '</Peers>'
    parts = []
    if general:
        parts.append(f'<General>{general}</General>')
    if discovery:
        parts.append(f'<Discovery>{discovery}</Discovery>')
    config = f'<CycloneDDS><Domain>{"".join(parts)}</Domain></CycloneDDS>' if parts else ''
    if user is not None:
        config = f'{config},{user.uri}' if config else user.uri
    return config


def dds_qos(profile: QosProfile, *, user_data: bytes) -> Qos:
    """Reader/writer QoS for a profile.

    As rmw_cyclonedds_cpp's create_readwrite_qos sets it, with XCDR1 pinned.
    """
    if profile.history is History.KEEP_ALL:
        history = Policy.History.KeepAll
    else:
        history = Policy.History.KeepLast(depth=profile.depth)
    policies: list[Any] = [
        Policy.WriterDataLifecycle(autodispose=False),
        history,
        (Policy.Reliability.Reliable(max_blocking_time=duration(infinite=True))
         if profile.reliability is Reliability.RELIABLE else Policy.Reliability.BestEffort),
        Policy.Liveliness.Automatic(lease_duration=duration(infinite=True)),
        Policy.DataRepresentation(use_cdrv0_representation=True),
        Policy.Userdata(data=user_data),
    ]
    if profile.durability is Durability.TRANSIENT_LOCAL:
        policies.append(Policy.Durability.TransientLocal)
        policies.append(Policy.DurabilityService(
            cleanup_delay=0, history=history, max_samples=-1, max_instances=-1,
            max_samples_per_instance=-1))
    else:
        policies.append(Policy.Durability.Volatile)
    return Qos(*policies)


def _typehash_user_data(ros_type: str) -> bytes:
    return f'typehash={type_hash(ros_type)};'.encode('ascii')


def _delete_entity(entity: Any) -> None:
    """Delete a DDS entity now (cyclonedds 11 has no public delete; its __del__ is idempotent)."""
    entity.__del__()


def _gid(entity: Any) -> list[int]:
    """The rmw gid of a DDS entity: its 16-byte GUID (rmw_cyclonedds_cpp convert_guid_to_gid)."""
    return list(entity.guid.bytes)


class DdsContext:
    """One DDS participant per process, shared by its nodes (like an rclpy context).

    Args:
        domain_id: DDS domain; default ``$ROS_DOMAIN_ID`` or 0.
        discovery_range: Default from ``$ROS_AUTOMATIC_DISCOVERY_RANGE`` (LOCALHOST if unset).
        static_peers: Default from ``$ROS_STATIC_PEERS``.
        enclave: Written as ``enclave=<enclave>;`` in the participant's USER_DATA.

    Raises:
        MiddlewareError: Bad environment or the participant cannot be created.
    """

    def __init__(
        self,
        *,
        domain_id: int | None = None,
        discovery_range: DiscoveryRange | None = None,
        static_peers: list[str] | None = None,
        enclave: str = '/',
    ) -> None:
        self.domain_id = domain_id_from_env() if domain_id is None else domain_id
        if not 0 <= self.domain_id <= MAX_DOMAIN_ID:
            raise MiddlewareError(f'domain_id={self.domain_id}: must be in [0, {MAX_DOMAIN_ID}]')
        self.discovery_range = discovery_range or discovery_range_from_env()
        peers = static_peers_from_env() if static_peers is None else static_peers
        self.config = cyclone_config(self.discovery_range, peers)
        self._lock = threading.RLock()
        try:
            self._domain = Domain(self.domain_id, self.config) if self.config else None
            self.participant = DomainParticipant(
                self.domain_id,
                qos=Qos(Policy.Userdata(data=f'enclave={enclave};'.encode())))
            self.publisher = Publisher(self.participant)
            self.subscriber = Subscriber(self.participant)
        except Exception as exc:  # cyclonedds raises DDSException with a return code
            hint = ''
            if os.environ.get('CYCLONEDDS_URI', '').strip():
                hint = ('; CYCLONEDDS_URI is set and composed with the backend\'s '
                        f'{self.discovery_range.value} settings: check it, or set '
                        'ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT to use it alone')
            raise MiddlewareError(
                f'cannot create a DDS participant in domain {self.domain_id} '
                f'({self.discovery_range.value}): {exc}{hint}') from exc
        self.gid = _gid(self.participant)
        self._topics: dict[str, tuple[Topic[Any], type[Any]]] = {}
        self._nodes: list[DdsNode] = []
        self._closed = False
        discovery_profile = QosProfile(
            reliability=Reliability.RELIABLE, durability=Durability.TRANSIENT_LOCAL, depth=1)
        self._discovery_type = message_class(DISCOVERY_TYPE)
        self._discovery_writer = DataWriter(
            self.publisher, self.topic(DISCOVERY_TOPIC, self._discovery_type),
            qos=dds_qos(discovery_profile, user_data=_typehash_user_data(DISCOVERY_TYPE)))
        # rmw's graph reader: reliable, transient-local, keep all (rmw_cyclonedds_cpp)
        self._discovery_reader = DataReader(
            self.subscriber, self.topic(DISCOVERY_TOPIC, self._discovery_type),
            qos=dds_qos(QosProfile(reliability=Reliability.RELIABLE,
                                   durability=Durability.TRANSIENT_LOCAL,
                                   history=History.KEEP_ALL),
                        user_data=_typehash_user_data(DISCOVERY_TYPE)))
        self._graph: dict[bytes, list[tuple[str, str]]] = {}
        self.publish_discovery_info()

    def topic(self, dds_name: str, msg_type: type[Any]) -> Topic[Any]:
        """The DDS topic of this participant for a name and type (created once).

        Raises:
            MiddlewareError: The name is already used with another type.
        """
        with self._lock:
            if dds_name in self._topics:
                topic, existing = self._topics[dds_name]
                if existing is not msg_type:
                    raise MiddlewareError(
                        f"topic '{dds_name}' already has type {existing.__msgtype__}, "
                        f'not {getattr(msg_type, "__msgtype__", msg_type)}')
                return topic
            topic = Topic(self.participant, dds_name, msg_type, qos=Qos(
                Policy.DataRepresentation(use_cdrv0_representation=True)))
            self._topics[dds_name] = (topic, msg_type)
            return topic

    def add_node(self, node: DdsNode) -> None:
        """Register a node in the graph information."""
        with self._lock:
            self._nodes.append(node)
        self.publish_discovery_info()

    def remove_node(self, node: DdsNode) -> None:
        """Remove a node from the graph information."""
        with self._lock:
            if node in self._nodes:
                self._nodes.remove(node)
        if not self._closed:
            self.publish_discovery_info()

    def discovery_info(self) -> Any:
        """The rmw_dds_common/msg/ParticipantEntitiesInfo describing this participant's nodes."""
        node_info_type = message_class('rmw_dds_common/msg/NodeEntitiesInfo')
        gid_type = message_class('rmw_dds_common/msg/Gid')
        with self._lock:
            infos = [
                node_info_type(
                    node_namespace=node.get_namespace(), node_name=node.get_name(),
                    reader_gid_seq=[gid_type(data=gid) for gid in node.reader_gids()],
                    writer_gid_seq=[gid_type(data=gid) for gid in node.writer_gids()])
                for node in self._nodes]
        return self._discovery_type(gid=gid_type(data=self.gid), node_entities_info_seq=infos)

    def graph_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        """(name, namespace) of every node in the domain, sorted by namespace and name.

        Ours, and those other participants (any rmw) announce on ros_discovery_info, for the
        participants still present (their discovery writer still matched).
        """
        with self._lock:
            for sample in self._discovery_reader.take(N=1024):
                if isinstance(sample, self._discovery_type):
                    self._graph[bytes(sample.gid.data)] = [
                        (info.node_name, info.node_namespace)
                        for info in sample.node_entities_info_seq]
            alive = set()
            for handle in _matched(self._discovery_reader.get_matched_publications):
                endpoint = self._discovery_reader.get_matched_publication_data(handle)
                if endpoint is not None:
                    alive.add(endpoint.participant_key.bytes)
            own = bytes(self.gid)
            names = [(node.get_name(), node.get_namespace()) for node in self._nodes]
            for gid, nodes in self._graph.items():
                if gid != own and gid in alive:
                    names.extend(nodes)
        return sorted(names, key=lambda item: (item[1], item[0]))

    def publish_discovery_info(self) -> None:
        """Publish :meth:`discovery_info` (rmw republishes on every graph change too)."""
        if not self._closed:
            self._discovery_writer.write(self.discovery_info())

    def close(self) -> None:
        """Delete the participant and everything in it."""
        with self._lock:
            if self._closed:
                return
            for node in list(self._nodes):
                node.destroy_node()
            self._closed = True
            self._topics.clear()
            # Deleting the participant deletes its children; the Python objects go with it.
            _delete_entity(self.participant)
            self._domain = None


_default_context: DdsContext | None = None
_default_lock = threading.Lock()


def default_context() -> DdsContext:
    """The process-wide context, created on first use from the environment."""
    global _default_context  # noqa: PLW0603 - one participant per process, as rmw
    with _default_lock:
        if _default_context is None or _default_context._closed:
            _default_context = DdsContext()
        return _default_context


def shutdown_default_context() -> None:
    """Close the process-wide context, if any."""
    global _default_context  # noqa: PLW0603
    with _default_lock:
        if _default_context is not None:
            _default_context.close()
            _default_context = None


class DdsTime:
    """A point in ROS time (rclpy.time.Time subset)."""

    __slots__ = ('nanoseconds',)

    def __init__(self, nanoseconds: int) -> None:
        self.nanoseconds = int(nanoseconds)

    def seconds_nanoseconds(self) -> tuple[int, int]:
        """(sec, nanosec) as in builtin_interfaces/Time."""
        return split_nanoseconds(self.nanoseconds)

    def to_msg(self) -> Any:
        """As builtin_interfaces/msg/Time."""
        sec, nanosec = self.seconds_nanoseconds()
        return message_class('builtin_interfaces/msg/Time')(sec=sec, nanosec=nanosec)

    def __repr__(self) -> str:
        return f'DdsTime(nanoseconds={self.nanoseconds})'


class DdsClock:
    """ROS time: the system clock, or the last /clock message when ``use_sim_time`` is true.

    Sim time is zero until the first /clock message arrives, as in rclpy.
    """

    def __init__(self) -> None:
        self.use_sim_time = False
        self._sim_nanoseconds = 0

    def now(self) -> DdsTime:
        """The current ROS time."""
        if self.use_sim_time:
            return DdsTime(self._sim_nanoseconds)
        return DdsTime(time.time_ns())

    def set_sim_time(self, nanoseconds: int) -> None:
        """Called for every /clock message."""
        self._sim_nanoseconds = int(nanoseconds)


def _endpoint(kind: Any, context: DdsContext, msg_type: type[Any], topic: str,
              qos: QosProfile) -> Any:
    """A DataWriter or DataReader on ``rt<topic>`` with the ROS QoS and the type hash."""
    parent = context.publisher if kind is DataWriter else context.subscriber
    try:
        return kind(parent, context.topic(dds_topic_name(topic), msg_type),
                    qos=dds_qos(qos, user_data=_typehash_user_data(msg_type.__msgtype__)))
    except MiddlewareError:
        raise
    except Exception as exc:  # cyclonedds raises DDSException with a return code
        raise MiddlewareError(f"cannot create a {kind.__name__} on '{topic}': {exc}") from exc


class DdsPublisher:
    """A ROS publisher: one DDS writer on ``rt/<topic>``."""

    def __init__(self, node: DdsNode, msg_type: type[Any], topic: str, qos: QosProfile) -> None:
        self.msg_type = msg_type
        self.topic_name = topic
        self.qos = qos
        self._writer = _endpoint(DataWriter, node.context, msg_type, topic, qos)
        self._writer_ref = self._writer._ref
        self._encode = encoder(msg_type.__msgtype__)  # None: cyclonedds' own serializer
        self.gid = _gid(self._writer)

    def publish(self, msg: Any) -> None:
        """Send one message.

        Raises:
            TypeError: ``msg`` is not of the publisher's type.
            ValueError: A field cannot be encoded (wrong type, integer out of range); nothing
                is sent.
        """
        if not isinstance(msg, self.msg_type):
            raise TypeError(
                f"publisher on '{self.topic_name}' sends {self.msg_type.__msgtype__}, "
                f'got {type(msg).__name__}')
        data = None
        if self._encode is not None:
            try:
                data = self._encode(msg)  # the bytes DataWriter.write would send (fastcdr)
            except Exception:  # cyclonedds' serializer says which field (below)
                data = None
        if data is None:
            try:
                self._writer.write(msg)
            except Exception as exc:  # cyclonedds raises a bare Exception for unencodable fields
                raise ValueError(
                    f"cannot publish {self.msg_type.__msgtype__} on '{self.topic_name}': {exc}"
                ) from exc
            return
        status = ddspy_write(self._writer_ref, data)
        if status < 0:
            raise MiddlewareError(f"cannot publish on '{self.topic_name}': "
                                  f'{DDSException(status, "write")}')

    def get_subscription_count(self) -> int:
        """Matched readers (any vendor) right now."""
        return len(_matched(self._writer.get_matched_subscriptions))


class DdsSubscription:
    """A ROS subscription: one DDS reader on ``rt/<topic>``; callbacks run from spin."""

    def __init__(
        self, node: DdsNode, msg_type: type[Any], topic: str,
        callback: Callable[[Any], None], qos: QosProfile, *, raw: bool = False,
    ) -> None:
        self.msg_type = msg_type
        self.topic_name = topic
        self.qos = qos
        self.callback = callback
        self.raw = raw
        self._reader = _endpoint(DataReader, node.context, msg_type, topic, qos)
        self._reader_ref = self._reader._ref
        self._decode = decoder(msg_type.__msgtype__)  # None: cyclonedds' own deserializer
        self.condition = ReadCondition(
            self._reader, SampleState.NotRead | ViewState.Any | InstanceState.Any)
        self.gid = _gid(self._reader)

    def get_publisher_count(self) -> int:
        """Matched writers (any vendor) right now."""
        return len(_matched(self._reader.get_matched_publications))

    def take(self) -> list[Any]:
        """Take every valid sample waiting (without calling the callback).

        Decoded with :mod:`boomstab_middleware.fastcdr` where the type allows (else cyclonedds'
        ``DataReader.take``), each with its ``sample_info`` as cyclonedds sets it; with
        ``raw`` the serialized samples as ``bytes`` (CDR with its encapsulation header, as
        rclpy's ``raw=True`` gives them).
        """
        samples: list[Any] = []
        decode = self._decode
        while True:
            if decode is None and not self.raw:
                batch = self._reader.take(N=_TAKE_BATCH)
                samples.extend(s for s in batch if isinstance(s, self.msg_type))
                if len(batch) < _TAKE_BATCH:
                    return samples
                continue
            taken = ddspy_take(self._reader_ref, _ANY_SAMPLE, _TAKE_BATCH)
            if isinstance(taken, int):
                raise MiddlewareError(f"cannot take from '{self.topic_name}': "
                                      f'{DDSException(taken, "take")}')
            for data, info in taken:
                if not info.valid_data:
                    continue  # a dispose or unregister: no sample (cyclonedds' InvalidSample)
                if self.raw or decode is None:
                    samples.append(data)
                    continue
                sample = decode(data)
                sample.sample_info = info
                samples.append(sample)
            if len(taken) < _TAKE_BATCH:
                return samples

    def dispatch(self) -> int:
        """Call the callback for each waiting sample, in arrival order; returns how many."""
        samples = self.take()
        for sample in samples:
            self.callback(sample)
        return len(samples)


class DdsTimer:
    """A periodic timer on the node clock (sim time when ``use_sim_time``)."""

    def __init__(self, clock: DdsClock, period_sec: float, callback: Callable[[], None]) -> None:
        if not (math.isfinite(period_sec) and period_sec > 0):
            raise ValueError(f'timer_period_sec: must be > 0, got {period_sec!r}')
        self.period_ns = max(1, round(period_sec * 1e9))
        self.callback = callback
        self._clock = clock
        self._monotonic = not clock.use_sim_time
        self.next_ns = self._now() + self.period_ns
        self.canceled = False

    def _now(self) -> int:
        return time.monotonic_ns() if self._monotonic else self._clock.now().nanoseconds

    def time_until_due_ns(self) -> int | None:
        """Wall nanoseconds until due (None for sim-time timers, which wait for /clock)."""
        if self.canceled or not self._monotonic:
            return None
        return max(0, self.next_ns - time.monotonic_ns())

    def fire_if_due(self) -> bool:
        """Run the callback if due; skips missed periods like rclpy."""
        if self.canceled:
            return False
        now = self._now()
        if now < self.next_ns:
            return False
        missed = (now - self.next_ns) // self.period_ns
        self.next_ns += (missed + 1) * self.period_ns
        self.callback()
        return True

    def cancel(self) -> None:
        """Stop the timer."""
        self.canceled = True

    def is_canceled(self) -> bool:
        """Whether :meth:`cancel` was called."""
        return self.canceled


class _NodeLogger:
    """rclpy-style logger (debug/info/warning/warn/error/fatal) over stdlib logging."""

    def __init__(self, name: str) -> None:
        self._logger = logging.getLogger(name)
        self.name = name

    def set_level(self, level: str) -> None:
        self._logger.setLevel({'warn': 'WARNING', 'fatal': 'CRITICAL'}.get(level, level.upper()))

    def debug(self, message: str) -> None:
        self._logger.debug(message)

    def info(self, message: str) -> None:
        self._logger.info(message)

    def warning(self, message: str) -> None:
        self._logger.warning(message)

    warn = warning

    def error(self, message: str) -> None:
        self._logger.error(message)

    def fatal(self, message: str) -> None:
        self._logger.critical(message)


def _configure_logging() -> None:
    root = logging.getLogger('boomstab')
    if not root.handlers and not logging.getLogger().handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter('[%(levelname)s] [%(created).6f] [%(name)s]: '
                                               '%(message)s'))
        root.addHandler(handler)
        root.setLevel(logging.INFO)


class DdsNode:
    """A ROS 2 node on the DDS backend (the :class:`boomstab_middleware.api.NodeLike` calls).

    Args:
        node_name: Default name; ``-r __node:=`` in ``argv`` overrides it.
        argv: Command line (``--ros-args ...``) without the program name; None: no arguments.
        namespace: Default namespace; ``-r __ns:=`` overrides it.
        context: The participant to use; default :func:`default_context`.
        ros_args: Already parsed arguments (instead of ``argv``).

    Raises:
        RosArgsError: Malformed command line.
        ConfigError: Unusable parameter file.
        RosNameError: Invalid node name or namespace.
        MiddlewareError: DDS failure.
    """

    def __init__(
        self,
        node_name: str,
        argv: list[str] | None = None,
        *,
        namespace: str = '/',
        context: DdsContext | None = None,
        ros_args: RosArgs | None = None,
    ) -> None:
        self.ros_args = ros_args if ros_args is not None else parse_ros_args(
            argv or [], node_name=node_name)
        self._name = validate_node_name(self.ros_args.node_name or node_name)
        self._namespace = validate_namespace(self.ros_args.namespace or namespace)
        self.context = context if context is not None else default_context()
        _configure_logging()
        fqn = fully_qualified_node_name(self._namespace, self._name)
        self._logger = _NodeLogger('boomstab' + fqn.replace('/', '.'))
        if self.ros_args.log_level:
            self._logger.set_level(self.ros_args.log_level)
        self._parameters = ParameterStore(
            fqn, self.ros_args.parameters_for(self._name, self._namespace))
        self._remaps = {
            self._expand(src): self._expand(dst) for src, dst in self.ros_args.remaps}
        self._publishers: list[DdsPublisher] = []
        self._subscriptions: list[DdsSubscription] = []
        self._timers: list[DdsTimer] = []
        self._clock = DdsClock()
        self._waitset = WaitSet(self.context.participant)
        self._wakeup = GuardCondition(self.context.participant)
        self._waitset.attach(self._wakeup)
        # The waitset reports which conditions triggered by their attach values (addresses
        # cyclonedds' WaitSet.attach chose): subscription by attach value, and the array the
        # wait fills (rebuilt when a subscription is added).
        self._by_attach: dict[int, DdsSubscription] = {}
        self._triggered = (ctypes.c_void_p * 1)()
        self._shutdown = False
        self._destroyed = False
        use_sim_time = self.declare_parameter(
            'use_sim_time', False, 'follow /clock (rosgraph_msgs/Clock) instead of the system '
            'clock').value
        self.context.add_node(self)
        if use_sim_time:
            self._clock.use_sim_time = True
            self.create_subscription(
                message_class('rosgraph_msgs/msg/Clock'), '/clock',
                lambda msg: self._clock.set_sim_time(stamp_to_nanoseconds(msg.clock)),
                CLOCK_QOS)

    # -- names -------------------------------------------------------------------------
    def _expand(self, topic: str) -> str:
        return expand_topic_name(topic, namespace=self._namespace, node_name=self._name)

    def resolve_topic_name(self, topic: str) -> str:
        """Expanded and remapped fully qualified topic name."""
        expanded = self._expand(topic)
        return self._remaps.get(expanded, expanded)

    def get_name(self) -> str:
        """Node name."""
        return self._name

    def get_namespace(self) -> str:
        """Node namespace ('/' for the root)."""
        return self._namespace

    def get_fully_qualified_name(self) -> str:
        """Namespace + '/' + name."""
        return fully_qualified_node_name(self._namespace, self._name)

    def get_logger(self) -> _NodeLogger:
        """The node's logger."""
        return self._logger

    def get_clock(self) -> DdsClock:
        """The node's clock."""
        return self._clock

    # -- parameters --------------------------------------------------------------------
    def declare_parameter(self, name: str, value: Any,
                          description: str | ParamSpec = '') -> Parameter:
        """Declare a parameter (type fixed by ``value``); overrides replace the default.

        ``description`` may be a :class:`ParamSpec` (its text is kept; read-only and range
        matter only where parameters can be set at run time, i.e. rclpy's services).

        Raises:
            ParameterError: Duplicate declaration or an override of another type.
        """
        text = description.text() if isinstance(description, ParamSpec) else description
        return self._parameters.declare(name, value, text)

    def on_parameter_change(self, callback: Callable[[dict[str, Any]], str | None]) -> bool:
        """No run-time parameter changes here (the DDS backend has no parameter services).

        Returns:
            False: the callback is not registered.
        """
        return False

    def get_parameter(self, name: str) -> Parameter:
        """A declared parameter.

        Raises:
            ParameterError: Not declared.
        """
        return self._parameters.get(name)

    def has_parameter(self, name: str) -> bool:
        """Whether the parameter is declared."""
        return self._parameters.has(name)

    # -- entities ----------------------------------------------------------------------
    def create_publisher(
        self, msg_type: type[Any], topic: str, qos: QosProfile | int,
    ) -> DdsPublisher:
        """A publisher on the resolved topic.

        Raises:
            TypeError: ``msg_type`` is not a DDS-backend message class.
        """
        self._check_type(msg_type)
        publisher = DdsPublisher(self, msg_type, self.resolve_topic_name(topic),
                                 as_qos_profile(qos))
        self._publishers.append(publisher)
        self.context.publish_discovery_info()
        return publisher

    def create_subscription(
        self, msg_type: type[Any], topic: str, callback: Callable[[Any], None],
        qos: QosProfile | int, *, raw: bool = False,
    ) -> DdsSubscription:
        """A subscription whose callback runs from :meth:`spin_once`.

        ``raw``: the callback gets the serialized message (``bytes``, CDR with its 4-byte
        encapsulation header) instead of a decoded one, as with rclpy's ``raw=True``.

        Raises:
            TypeError: ``msg_type`` is not a DDS-backend message class.
        """
        self._check_type(msg_type)
        subscription = DdsSubscription(self, msg_type, self.resolve_topic_name(topic), callback,
                                       as_qos_profile(qos), raw=raw)
        self._subscriptions.append(subscription)
        self._waitset.attach(subscription.condition)
        for entity, value in self._waitset.attached:
            if entity is subscription.condition:
                self._by_attach[ctypes.addressof(value)] = subscription
        self._triggered = (ctypes.c_void_p * len(self._waitset.attached))()
        self.context.publish_discovery_info()
        return subscription

    def create_timer(self, timer_period_sec: float, callback: Callable[[], None]) -> DdsTimer:
        """A periodic timer on the node clock."""
        timer = DdsTimer(self._clock, timer_period_sec, callback)
        self._timers.append(timer)
        return timer

    @staticmethod
    def _check_type(msg_type: Any) -> None:
        if not isinstance(msg_type, type) or not hasattr(msg_type, '__msgtype__'):
            raise TypeError(
                f'{msg_type!r} is not a message class of the DDS backend; get it from '
                "boomstab_middleware.message_type('pkg/msg/Name')")

    def reader_gids(self) -> list[list[int]]:
        """GUIDs of this node's readers (for ros_discovery_info)."""
        return [sub.gid for sub in self._subscriptions]

    def writer_gids(self) -> list[list[int]]:
        """GUIDs of this node's writers (for ros_discovery_info)."""
        return [pub.gid for pub in self._publishers]

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        """(name, namespace) of the nodes in the ROS graph, as rclpy's call of that name."""
        return self.context.graph_node_names_and_namespaces()

    def get_node_names(self) -> list[str]:
        """Names of the nodes in the ROS graph."""
        return [name for name, _ in self.get_node_names_and_namespaces()]

    def count_publishers(self, topic: str) -> int:
        """Writers matched to this node's subscriptions on ``topic`` (0 if it has none)."""
        name = self.resolve_topic_name(topic)
        return max((s.get_publisher_count() for s in self._subscriptions
                    if s.topic_name == name), default=0)

    def count_subscribers(self, topic: str) -> int:
        """Readers matched to this node's publishers on ``topic`` (0 if it has none)."""
        name = self.resolve_topic_name(topic)
        return max((p.get_subscription_count() for p in self._publishers
                    if p.topic_name == name), default=0)

    # -- execution ---------------------------------------------------------------------
    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Run every ready callback (all of them, unlike rclpy's one).

        Waits up to ``timeout_sec`` (None: until something happens) for data, a due timer
        or shutdown.
        """
        if self._destroyed:
            return
        deadline = None if timeout_sec is None else time.monotonic_ns() + int(
            max(0.0, timeout_sec) * 1e9)
        while True:
            wait_ns = _WAIT_SLICE_NS
            for timer in self._timers:
                due = timer.time_until_due_ns()
                if due is not None:
                    wait_ns = min(wait_ns, due)
            if deadline is not None:
                wait_ns = min(wait_ns, max(0, deadline - time.monotonic_ns()))
            ran = 0
            if wait_ns > 0:
                # Only the readers that have data are taken from (in creation order).
                for subscription in self._wait(wait_ns):
                    ran += subscription.dispatch()
            else:
                for subscription in list(self._subscriptions):
                    ran += subscription.dispatch()
            for timer in list(self._timers):
                ran += timer.fire_if_due()
            if self._shutdown:
                self._wakeup.set(False)
                return
            if ran or (deadline is not None and time.monotonic_ns() >= deadline):
                return

    def _wait(self, wait_ns: int) -> list[DdsSubscription]:
        """Wait up to ``wait_ns``; the subscriptions whose reader has unread samples."""
        triggered = self._triggered
        waitset = self._waitset
        count = waitset._waitset_wait(waitset._ref, triggered, len(triggered), wait_ns)
        if count < 0:
            raise MiddlewareError(f'waitset wait failed: {DDSException(count, "wait")}')
        if count == 0:
            return []
        ready = {self._by_attach.get(triggered[i] or 0) for i in range(min(count,
                                                                         len(triggered)))}
        return [sub for sub in self._subscriptions if sub in ready]

    def spin(self) -> None:
        """Run callbacks until :meth:`shutdown` (or a signal through ``run_node``)."""
        while not self._shutdown and not self._destroyed:
            self.spin_once(0.1)

    def spin_until(self, predicate: Callable[[], bool], *, timeout_sec: float) -> bool:
        """Spin until ``predicate()`` is true; False on timeout or shutdown."""
        return spin_until(self, predicate, timeout_sec=timeout_sec)

    def ok(self) -> bool:
        """False once shutdown was requested."""
        return not self._shutdown and not self._destroyed

    def shutdown(self) -> None:
        """Ask :meth:`spin` to return (thread- and signal-safe)."""
        self._shutdown = True
        self._wakeup.set(True)

    def destroy_node(self) -> None:
        """Delete the node's readers and writers and drop it from the graph."""
        if self._destroyed:
            return
        self._destroyed = True
        for subscription in self._subscriptions:
            self._waitset.detach(subscription.condition)
            _delete_entity(subscription._reader)
        for publisher in self._publishers:
            _delete_entity(publisher._writer)
        self._subscriptions.clear()
        self._publishers.clear()
        self._timers.clear()
        self.context.remove_node(self)


if TYPE_CHECKING:  # mypy checks that the DDS node satisfies the seam's Protocols
    _node: NodeLike = DdsNode('node')
    _publisher: PublisherLike = DdsPublisher(_node, object, '/t', QosProfile())  # type: ignore[arg-type]
    _subscription: SubscriptionLike = DdsSubscription(
        _node, object, '/t', print, QosProfile())  # type: ignore[arg-type]
    _timer: TimerLike = DdsTimer(DdsClock(), 1.0, print)
    _clock: ClockLike = DdsClock()
