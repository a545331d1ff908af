"""The DDS participant of a process (:class:`DdsContext`) and the ROS graph it announces.

Part of the DDS backend (:mod:`boomstab_middleware.dds_backend`). Nodes are typed ``Any`` here:
:mod:`~boomstab_middleware.dds_node` imports this module, not the other way round.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from typing import Any

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter, Publisher
from cyclonedds.sub import DataReader, Subscriber
from cyclonedds.topic import Topic

from boomstab_middleware.dds_config import (
    DISCOVERY_TOPIC,
    DISCOVERY_TYPE,
    MAX_DOMAIN_ID,
    DiscoveryRange,
    MiddlewareError,
    cyclone_config,
    discovery_range_from_env,
    domain_id_from_env,
    static_peers_from_env,
)
from boomstab_middleware.dds_qos import _typehash_user_data, dds_qos
from boomstab_middleware.dds_types import message_class
from boomstab_middleware.qos import Durability, History, QosProfile, Reliability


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
        self._nodes: list[Any] = []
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

    def add_node(self, node: Any) -> None:
        """Register a node in the graph information."""
        with self._lock:
            self._nodes.append(node)
        self.publish_discovery_info()

    def remove_node(self, node: Any) -> None:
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


