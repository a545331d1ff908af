"""rclpy backend: a plain ``rclpy.node.Node`` with four conveniences.

Exercised by the rclpy tests against ROS 2 Jazzy from the PyPI wheels (``make test`` builds
that environment, .venv-ros); kept short so it can be read in full.

The subclass only (1) accepts :class:`boomstab_middleware.qos.QosProfile` where rclpy wants a
``QoSProfile``, (2) takes ``declare_parameter(name, value, description)`` with a plain
description string or a :class:`boomstab_middleware.descriptors.ParamSpec` (made a
``ParameterDescriptor``: description, read-only, range, the unit in additional_constraints),
(3) offers ``on_parameter_change`` (the standard parameter services call it; a reason string
rejects the change with that reason) and (4) ``spin_once``/``ok`` as methods like the DDS node.
Message classes are the rosidl-generated ones (``sensor_msgs.msg.FluidPressure``).
"""

from __future__ import annotations

import contextlib
import importlib
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
import rclpy.node
from rcl_interfaces.msg import (  # type: ignore[import-not-found]
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from boomstab_middleware.descriptors import ParamSpec
from boomstab_middleware.names import normalize_type_name
from boomstab_middleware.qos import Durability, History, QosProfile, Reliability, as_qos_profile
from boomstab_middleware.rclpy_waitset import LeanSpinner, lean_spin_enabled

__all__ = ['RclpyNode', 'create_composed_nodes', 'create_node', 'descriptor_of', 'message_type',
           'shutdown', 'to_rclpy_qos']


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
    """rclpy Node accepting the seam's QoS profiles and description strings.

    ``spin_once``/``spin`` run on an executor of the node's own, to which it is added once:
    ``rclpy.spin_once(node)`` adds the node to the global executor and removes it again on every
    call, which rebuilds the executor's wait set each time and drops the callbacks a single wait
    found ready but the call did not run (measured by bench/bench_lockstep.py --profile).
    ``spin_once`` waits on a :class:`~boomstab_middleware.rclpy_waitset.LeanSpinner` of that
    executor (one wait set, subscriptions taken directly) unless ``BOOMSTAB_RCLPY_SPIN`` is
    ``executor``; nodes composed into one process share one executor and one spinner.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._own_executor = SingleThreadedExecutor(context=self.context)
        self._own_executor.add_node(self)
        self._spinner: LeanSpinner | None = (
            LeanSpinner([self], self._own_executor) if lean_spin_enabled() else None)

    def share_executor(self, executor: Any, spinner: LeanSpinner | None) -> None:
        """Spin on ``executor`` (and ``spinner``) shared with other nodes of this process."""
        self._own_executor.remove_node(self)
        self._own_executor.shutdown(timeout_sec=0)
        self._own_executor = executor
        executor.add_node(self)
        self._spinner = spinner

    def _executor(self) -> Any:
        """The node's executor (added back if another executor took the node meanwhile)."""
        if self.executor is not self._own_executor:
            self._own_executor.add_node(self)
        return self._own_executor

    def create_publisher(self, msg_type: Any, topic: str, qos: Any, **kwargs: Any) -> Any:
        """rclpy's, with a seam QoS profile."""
        return super().create_publisher(msg_type, topic, to_rclpy_qos(qos), **kwargs)

    def create_subscription(self, msg_type: Any, topic: str, callback: Callable[[Any], None],
                            qos: Any, **kwargs: Any) -> Any:
        """rclpy's, with a seam QoS profile."""
        return super().create_subscription(msg_type, topic, callback, to_rclpy_qos(qos), **kwargs)

    def declare_parameter(self, name: str, value: Any = None, description: Any = '',
                          **kwargs: Any) -> Any:
        """rclpy's, with the description as a plain string or a ParamSpec."""
        if isinstance(description, ParamSpec):
            descriptor = descriptor_of(description, value)
        elif isinstance(description, str):
            descriptor = ParameterDescriptor(description=description)
        else:
            descriptor = description
        return super().declare_parameter(name, value, descriptor, **kwargs)

    def on_parameter_change(self, callback: Callable[[dict[str, Any]], str | None]) -> bool:
        """Call ``callback({name: value})`` before a change (parameter services, set_parameters).

        A returned string rejects the whole change with it as the reason (the
        ``SetParametersResult`` a ``ros2 param set`` user sees); None accepts it.
        """
        def on_set(parameters: list[Any]) -> Any:
            reason = callback({parameter.name: parameter.value for parameter in parameters})
            return SetParametersResult(successful=reason is None, reason=reason or '')

        self.add_on_set_parameters_callback(on_set)
        return True

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """One callback, or wait up to ``timeout_sec`` (returns quietly once shut down)."""
        with contextlib.suppress(ExternalShutdownException):
            if self._spinner is None:
                self._executor().spin_once(timeout_sec=timeout_sec)
            elif self.ok():
                self._executor()
                self._spinner.spin_once(timeout_sec)

    def ok(self) -> bool:
        """rclpy.ok for this node's context."""
        return bool(rclpy.ok(context=self.context))

    def shutdown(self) -> None:
        """Shut the node's context down."""
        rclpy.shutdown(context=self.context)

    def spin(self) -> None:
        """Spin until the context shuts down (SIGINT/SIGTERM)."""
        with contextlib.suppress(ExternalShutdownException):
            self._executor().spin()

    def destroy_node(self) -> None:
        """rclpy's, after leaving the node's executor (shut down once its last node left)."""
        self._own_executor.remove_node(self)
        if not self._own_executor.get_nodes():
            self._own_executor.shutdown(timeout_sec=0)
        super().destroy_node()


def descriptor_of(spec: ParamSpec, value: Any) -> Any:
    """A ParamSpec as rcl_interfaces/msg/ParameterDescriptor for a parameter of ``value``."""
    descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only,
                                     additional_constraints=f'unit: {spec.unit}' if spec.unit
                                     else '')
    if spec.range is not None:
        low, high = spec.range
        if isinstance(value, float):
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
        elif isinstance(value, int) and not isinstance(value, bool):
            descriptor.integer_range = [
                IntegerRange(from_value=int(low), to_value=int(high), step=1)]
    return descriptor


def create_node(argv: Sequence[str], node_name: str) -> RclpyNode:
    """rclpy.init with the command line (rcl parses --ros-args), then the node."""
    rclpy.init(args=['boomstab', *argv])
    return RclpyNode(node_name)


def create_composed_nodes(
    nodes: Sequence[tuple[Sequence[str], str]],
) -> tuple[list[RclpyNode], Callable[[float | None], None]]:
    """rclpy.init once, then one node per ``(ros arguments, name)`` on one executor.

    Each node parses only its own arguments (``use_global_arguments=False``), as a process
    of its own would. Returns the nodes and the shared spin (the lean one unless
    ``BOOMSTAB_RCLPY_SPIN=executor``).
    """
    rclpy.init(args=['boomstab'])
    created = [RclpyNode(name, cli_args=list(argv), use_global_arguments=False)
               for argv, name in nodes]
    executor = SingleThreadedExecutor(context=created[0].context)
    spinner = LeanSpinner(created, executor) if lean_spin_enabled() else None
    for node in created:
        node.share_executor(executor, spinner)

    def spin(timeout_sec: float | None) -> None:
        with contextlib.suppress(ExternalShutdownException):
            if not rclpy.ok(context=executor.context):
                return
            if spinner is None:
                executor.spin_once(timeout_sec=timeout_sec)
            else:
                spinner.spin_once(timeout_sec)

    return created, spin


def shutdown() -> None:
    """rclpy.try_shutdown."""
    rclpy.try_shutdown()
