"""Middleware seam for the boomstab nodes.

Node code imports only this package::

    from boomstab_middleware import DEFAULT_QOS, SENSOR_DATA_QOS, message_type, run_node

and talks to the node object through the calls listed in :mod:`boomstab_middleware.api`
(the rclpy.node.Node spelling). ``run_node`` picks the backend: rclpy where it imports and
``BOOMSTAB_MIDDLEWARE`` is not ``dds``, otherwise the ROS-free Cyclone DDS backend
(:mod:`boomstab_middleware.dds_backend`), which speaks the ROS 2 Jazzy wire format.
Importing this package imports neither rclpy nor cyclonedds.
"""

from __future__ import annotations

from boomstab_middleware.api import NodeLike
from boomstab_middleware.backend import backend_name, message_type, run_node
from boomstab_middleware.qos import (
    CLOCK_QOS,
    DEFAULT_QOS,
    SENSOR_DATA_QOS,
    Durability,
    History,
    QosProfile,
    Reliability,
)
from boomstab_middleware.timeutil import set_stamp, stamp_to_nanoseconds, stamp_to_seconds
from boomstab_middleware.waiting import publish_until, spin_until, wait_for_subscribers

__all__ = [
    'CLOCK_QOS',
    'DEFAULT_QOS',
    'SENSOR_DATA_QOS',
    'Durability',
    'History',
    'NodeLike',
    'QosProfile',
    'Reliability',
    'backend_name',
    'message_type',
    'publish_until',
    'run_node',
    'set_stamp',
    'spin_until',
    'stamp_to_nanoseconds',
    'stamp_to_seconds',
    'wait_for_subscribers',
]
