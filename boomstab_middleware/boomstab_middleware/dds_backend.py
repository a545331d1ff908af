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
process; each :class:`DdsNode` has its own wait set and runs its callbacks in ``spin_once

The backend in modules of one job each: :mod:`~boomstab_middleware.dds_config` (environment,
Cyclone XML, errors), :mod:`~boomstab_middleware.dds_qos`, :mod:`~boomstab_middleware.dds_graph`
(participant, discovery info), :mod:`~boomstab_middleware.dds_clock`,
:mod:`~boomstab_middleware.dds_endpoints` (publishers, subscriptions, timers),
:mod:`~boomstab_middleware.dds_logger` and :mod:`~boomstab_middleware.dds_node` (the node and
its executor); this module gathers their public names.
"""

from __future__ import annotations

from boomstab_middleware.dds_clock import DdsClock, DdsTime
from boomstab_middleware.dds_config import (
    DISCOVERY_TOPIC,
    DiscoveryRange,
    MiddlewareError,
    cyclone_config,
    discovery_range_from_env,
    domain_id_from_env,
)
from boomstab_middleware.dds_endpoints import DdsPublisher, DdsSubscription, DdsTimer
from boomstab_middleware.dds_graph import DdsContext, default_context, shutdown_default_context
from boomstab_middleware.dds_node import DdsNode
from boomstab_middleware.dds_qos import dds_qos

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
