"""rclpy backend: a plain ``rclpy.node.Node`` with three conveniences.

NOT exercised here (no ROS 2 install on the development machine); kept short so it can be
read in full.

The subclass only (1) accepts :class:`boomstab_middleware.qos.QosProfile` where rclpy wants a
``QoSProfile``, (2) takes ``declare_parameter(name, value, description)`` with a plain
description string, and (3) offers ``spin_once``/``ok`` as methods like the DDS node.
Message classes are the rosidl-generated ones (``sensor_msgs.msg.FluidPressure``).
"""

from __future__ import annotations

import contextlib
import importlib
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
import rclpy.node
from rcl_interfaces.msg import ParameterDescriptor  # type: ignore[import-not-found]
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from boomstab_middleware.names import normalize_type_name
from boomstab_middleware.qos import Durability, History, QosProfile, Reliability, as_qos_profile

__all__ = ['RclpyNode', 'create_node', 'message_type', 'shutdown', 'to_rclpy_qos']


def to_rclpy_qos(qos: QosProfile | int | QoSProfile) -> QoSProfile:
    """Our profile as an rclpy QoSProfile (rclpy's own, e.g. from rclpy internals, pass)."""
    if isinstance(qos, QoSProfile):
        return qos
    profile = as_qos_profile(qos)
    return QoSProfile(
        reliability=(ReliabilityPolicy.RELIABLE if profile.reliability is Reliability.RELIABLE
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.VOLATILE if profile.durability is Durability.VOLATILE
                    else DurabilityPolicy.TRANSIENT_LOCAL),
        history=(HistoryPolicy.KEEP_LAST if profile.history is History.KEEP_LAST
                 else HistoryPolicy.KEEP_ALL),
        depth=profile.depth)


def message_type(name: str) -> type[Any]:
    """The rosidl-generated class for ``pkg/msg/Name``."""
    package, _, cls = normalize_type_name(name).split('/')
    return getattr(importlib.import_module(f'{package}.msg'), cls)  # type: ignore[no-any-return]


class RclpyNode(rclpy.node.Node):  # type: ignore[misc]
    """rclpy Node accepting the seam's QoS profiles and description strings."""

    def create_publisher(self, msg_type: Any, topic: str, qos: Any, **kwargs: Any) -> Any:
        """rclpy's, with a seam QoS profile."""
        return super().create_publisher(msg_type, topic, to_rclpy_qos(qos), **kwargs)

    def create_subscription(self, msg_type: Any, topic: str, callback: Callable[[Any], None],
                            qos: Any, **kwargs: Any) -> Any:
        """rclpy's, with a seam QoS profile."""
        return super().create_subscription(msg_type, topic, callback, to_rclpy_qos(qos), **kwargs)

    def declare_parameter(self, name: str, value: Any = None, description: Any = '',
                          **kwargs: Any) -> Any:
        """rclpy's, with the description as a plain string."""
        descriptor = (ParameterDescriptor(description=description)
                      if isinstance(description, str) else description)
        return super().declare_parameter(name, value, descriptor, **kwargs)

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """rclpy.spin_once on this node (returns quietly once the context shut down)."""
        with contextlib.suppress(ExternalShutdownException):
            rclpy.spin_once(self, timeout_sec=timeout_sec)

    def ok(self) -> bool:
        """rclpy.ok for this node's context."""
        return bool(rclpy.ok(context=self.context))

    def shutdown(self) -> None:
        """Shut the node's context down."""
        rclpy.shutdown(context=self.context)

    def spin(self) -> None:
        """rclpy.spin until the context shuts down (SIGINT/SIGTERM)."""
        with contextlib.suppress(ExternalShutdownException):
            rclpy.spin(self)


def create_node(argv: Sequence[str], node_name: str) -> RclpyNode:
    """rclpy.init with the command line (rcl parses --ros-args), then the node."""
    rclpy.init(args=['boomstab', *argv])
    return RclpyNode(node_name)


def shutdown() -> None:
    """rclpy.try_shutdown."""
    rclpy.try_shutdown()
