""":class:`DdsNode`: a ROS 2 node on Cyclone DDS and its executor (``spin_once``).

Part of the DDS backend (:mod:`boomstab_middleware.dds_backend`).
"""

from __future__ import annotations

import ctypes
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from cyclonedds.core import DDSException, GuardCondition, WaitSet

from boomstab_middleware.api import ClockLike, NodeLike, PublisherLike, SubscriptionLike, TimerLike
from boomstab_middleware.args import RosArgs, parse_ros_args
from boomstab_middleware.dds_clock import DdsClock
from boomstab_middleware.dds_config import MiddlewareError
from boomstab_middleware.dds_endpoints import DdsPublisher, DdsSubscription, DdsTimer
from boomstab_middleware.dds_graph import DdsContext, _delete_entity, default_context
from boomstab_middleware.dds_logger import _configure_logging, _NodeLogger
from boomstab_middleware.dds_types import message_class
from boomstab_middleware.descriptors import ParamSpec
from boomstab_middleware.names import (
    expand_topic_name,
    fully_qualified_node_name,
    validate_namespace,
    validate_node_name,
)
from boomstab_middleware.parameters import Parameter, ParameterStore
from boomstab_middleware.qos import CLOCK_QOS, QosProfile, as_qos_profile
from boomstab_middleware.timeutil import stamp_to_nanoseconds
from boomstab_middleware.waiting import spin_until

_WAIT_SLICE_NS = 100_000_000  # [ns] longest blocking wait, so signal handlers get to run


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
    _publisher: PublisherLike = DdsPublisher(_node, object, '/t', QosProfile())
    _subscription: SubscriptionLike = DdsSubscription(
        _node, object, '/t', print, QosProfile())
    _timer: TimerLike = DdsTimer(DdsClock(), 1.0, print)
    _clock: ClockLike = DdsClock()
