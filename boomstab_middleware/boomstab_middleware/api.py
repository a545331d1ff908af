"""The seam node code is written against: the few calls of ``rclpy.node.Node`` it uses.

Both backends satisfy these Protocols: the rclpy backend with a thin ``rclpy.node.Node``
subclass, the DDS backend with :class:`boomstab_middleware.dds_backend.DdsNode`. Node code
must use nothing else (no ``rclpy`` import, no ``cyclonedds`` import), and gets its message
classes from ``boomstab_middleware.message_type('pkg/msg/Name')``.

Example::

    from boomstab_middleware import DEFAULT_QOS, message_type, run_node

    FluidPressure = message_type('sensor_msgs/msg/FluidPressure')

    class Echo:
        def __init__(self, node):
            self.node = node
            self.gain = node.declare_parameter('gain', 1.0, 'output per input [1]').value
            self.pub = node.create_publisher(FluidPressure, 'out', DEFAULT_QOS)
            node.create_subscription(FluidPressure, 'in', self.on_in, DEFAULT_QOS)

        def on_in(self, msg):
            msg.fluid_pressure *= self.gain
            self.pub.publish(msg)

    def main(argv=None):
        return run_node(Echo, argv, node_name='echo')
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

from boomstab_middleware.qos import QosProfile

__all__ = [
    'ClockLike',
    'LoggerLike',
    'NodeLike',
    'ParameterLike',
    'PublisherLike',
    'SubscriptionLike',
    'TimeLike',
    'TimerLike',
]


class ParameterLike(Protocol):
    """What ``declare_parameter`` / ``get_parameter`` return."""

    @property
    def name(self) -> str:
        """Parameter name."""

    @property
    def value(self) -> Any:
        """Current value."""


class LoggerLike(Protocol):
    """rclpy's RcutilsLogger subset."""

    def debug(self, message: str) -> Any:
        """Log at DEBUG."""

    def info(self, message: str) -> Any:
        """Log at INFO."""

    def warning(self, message: str) -> Any:
        """Log at WARN."""

    def error(self, message: str) -> Any:
        """Log at ERROR."""

    def fatal(self, message: str) -> Any:
        """Log at FATAL."""


class PublisherLike(Protocol):
    """A typed publisher on one topic."""

    @property
    def topic_name(self) -> str:
        """Fully qualified ROS topic name."""

    def publish(self, msg: Any) -> None:
        """Send one message (of the publisher's type)."""

    def get_subscription_count(self) -> int:
        """Number of matched subscriptions (readers) right now."""


class SubscriptionLike(Protocol):
    """A subscription; its callback runs inside ``spin``/``spin_once``."""

    @property
    def topic_name(self) -> str:
        """Fully qualified ROS topic name."""


class TimerLike(Protocol):
    """A periodic timer; its callback runs inside ``spin``/``spin_once``."""

    def cancel(self) -> None:
        """Stop the timer."""


class TimeLike(Protocol):
    """rclpy.time.Time subset."""

    @property
    def nanoseconds(self) -> int:
        """Time since the epoch (or since sim start) in integer nanoseconds."""

    def to_msg(self) -> Any:
        """As builtin_interfaces/msg/Time."""


class ClockLike(Protocol):
    """A node clock: ROS time, following /clock when ``use_sim_time`` is true."""

    def now(self) -> TimeLike:
        """The current time."""


@runtime_checkable
class NodeLike(Protocol):
    """The node calls the boomstab nodes use (rclpy.node.Node spelling)."""

    def get_name(self) -> str:
        """Node name."""

    def get_namespace(self) -> str:
        """Node namespace ('/' for the root)."""

    def get_fully_qualified_name(self) -> str:
        """Namespace + '/' + name."""

    def get_logger(self) -> LoggerLike:
        """The node's logger."""

    def get_clock(self) -> ClockLike:
        """The node's clock."""

    def declare_parameter(self, name: str, value: Any, description: str = '') -> ParameterLike:
        """Declare a parameter; file and ``-p`` overrides replace ``value``."""

    def get_parameter(self, name: str) -> ParameterLike:
        """A declared parameter (``.value``)."""

    def create_publisher(
        self, msg_type: type[Any], topic: str, qos: QosProfile | int,
    ) -> PublisherLike:
        """A publisher; relative topic names resolve against the namespace."""

    def create_subscription(
        self, msg_type: type[Any], topic: str, callback: Callable[[Any], None],
        qos: QosProfile | int, *, raw: bool = False,
    ) -> SubscriptionLike:
        """A subscription calling ``callback(msg)`` from spin (``raw``: the CDR bytes)."""

    def create_timer(self, timer_period_sec: float, callback: Callable[[], None]) -> TimerLike:
        """A periodic timer on the node clock."""

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Run the callbacks that are ready, waiting at most ``timeout_sec`` for one."""

    def ok(self) -> bool:
        """False once shutdown was requested (SIGINT, SIGTERM, ``shutdown``)."""

    def destroy_node(self) -> None:
        """Release the node's entities."""
