"""fault_injector_node: a scenario's faults on the controller's inputs, on their way in.

``python -m boomstab_sim.fault_injector_node --ros-args -r __ns:=/boom -p scenario_file:=F``,
started by the bringup when the scenario has faults that act on the controller's inputs.
Faults are injected on the way into the node under test, never by it: the plant's sensor side
injects the transducer faults (:class:`~boomstab_sim.core.faults.SensorFaults`), this node
the rest, between estimator_node and controller_node (whose ``estimate`` input is remapped to
``estimate/injected``):

- the scenario's middleware faults on ``estimate`` (delay, drop, reorder:
  :class:`~boomstab_sim.core.faults.MessageFaults`, keyed by the step of the stamp): each
  estimate from ``estimate`` is republished on ``estimate/injected`` when the fault lets it
  arrive, in arrival order;
- for a lockstep controller, which answers step k once each of its inputs of t_k is in, a
  marker for every input of a step that will not come: an Estimate stamped t_k whose
  ``header.frame_id`` is ``absent:`` and the input names (``absent:estimate``,
  ``absent:extend,estimate``), published after the estimates that arrive in that step. For an
  estimate the fault withholds (on its arrival), and for the inputs a dropout or the estimator's
  kill silence (:class:`~boomstab_sim.core.faults.DropoutSchedule`, on that step's operator
  command). So a faulty lockstep run is as deterministic as a healthy one, and no wall-clock
  timeout decides.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from boomstab_middleware import DEFAULT_QOS, message_type, run_node, stamp_to_nanoseconds
from boomstab_middleware.nodekit import (
    Periodic,
    StagedServer,
    absent_marker_frame,
    declare_dataclass,
    diagnostic_array,
    diagnostics_publisher,
    set_stamp_ns,
    spin_server,
)
from boomstab_middleware.timeutil import NANOSECONDS_PER_SECOND
from boomstab_sim.core.faults import DropoutSchedule, MessageFaults
from boomstab_sim.core.scenario import load_scenario

__all__ = ['FaultInjectorNode', 'FaultInjectorOptions', 'main']

NODE_NAME = 'fault_injector_node'


@dataclass(frozen=True, kw_only=True)
class FaultInjectorOptions:
    """Parameters of fault_injector_node."""

    scenario_file: str = ''  # the scenario whose faults are injected (required)
    control_period_s: float = 1e-3  # s, the plant's control period (the faults' step)
    match_timeout_s: float = 30.0  # s wall, reasoning: Fast DDS peers announce readers at 1 Hz
    diagnostics_period_s: float = 1.0  # s of message time between /diagnostics messages

    def __post_init__(self) -> None:
        if not self.scenario_file:
            raise ValueError('scenario_file: must name the scenario whose faults to inject')
        for name in ('control_period_s', 'match_timeout_s', 'diagnostics_period_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name}: must be finite and > 0, got {value!r}')


_DESCRIPTIONS = {
    'scenario_file': 'scenario YAML whose faults on the controller inputs are injected',
    'control_period_s': "[s] the plant's control period (the faults are keyed by step)",
    'match_timeout_s': '[s] wall clock to wait for each start-up stage to match',
    'diagnostics_period_s': '[s] message time between /diagnostics messages',
}


class FaultInjectorNode:
    """``estimate`` in, ``estimate/injected`` out, with the scenario's faults in between."""

    def __init__(self, node: Any) -> None:
        self.node = node
        self.options = declare_dataclass(node, FaultInjectorOptions, descriptions=_DESCRIPTIONS)
        faults = load_scenario(self.options.scenario_file).faults
        self.message_faults = MessageFaults(faults, self.options.control_period_s,
                                            topic='estimate')
        self.dropouts = DropoutSchedule(faults, self.options.control_period_s)
        self._dt_ns = round(self.options.control_period_s * NANOSECONDS_PER_SECOND)
        self._estimate = message_type('boomstab_msgs/msg/Estimate')
        self.pub: Any = None
        self.counters = {'forwarded': 0, 'markers': 0}
        self.pub_diagnostics = diagnostics_publisher(node)
        self._diagnostics_due = Periodic(round(self.options.diagnostics_period_s
                                               * NANOSECONDS_PER_SECOND))

    def _publish_absent(self, stamp_ns: int, names: Sequence[str]) -> None:
        if self.pub is None:  # still starting: the controller is not listening yet
            return
        marker = self._estimate()
        set_stamp_ns(marker.header.stamp, stamp_ns)
        marker.header.frame_id = absent_marker_frame(names)
        self.pub.publish(marker)
        self.counters['markers'] += 1

    def _on_estimate(self, msg: Any) -> None:
        stamp_ns = stamp_to_nanoseconds(msg.header.stamp)
        arriving = self.message_faults.deliver(stamp_ns // self._dt_ns, msg)
        for _, item in arriving:
            self.pub.publish(item)
            self.counters['forwarded'] += 1
        if all(sent * self._dt_ns != stamp_ns for sent, _ in arriving):
            self._publish_absent(stamp_ns, ('estimate',))  # withheld: answer the step now

    def _on_operator_command(self, msg: Any) -> None:
        stamp_ns = stamp_to_nanoseconds(msg.header.stamp)
        silenced = self.dropouts.silenced(stamp_ns // self._dt_ns)
        if silenced:
            self._publish_absent(stamp_ns, silenced)
        if self._diagnostics_due.due(stamp_ns):
            self.pub_diagnostics.publish(diagnostic_array(
                stamp_ns, name=f'{self.node.get_fully_qualified_name()}: fault injector',
                hardware_id=f'scenario {self.options.scenario_file}', level='OK',
                message='injecting', values={
                    't_s': repr(stamp_ns / NANOSECONDS_PER_SECOND),
                    'dropped_estimates': self.message_faults.dropped,
                    'delayed_estimates': self.message_faults.delayed, **self.counters}))

    def _create_publisher(self) -> Any:
        self.pub = self.node.create_publisher(self._estimate, 'estimate/injected', DEFAULT_QOS)
        return self.pub

    def run(self) -> int:
        """Start up in stages, then inject until shutdown."""
        return spin_server(self.node, self.server())

    def server(self) -> StagedServer:
        """The start-up in stages, then the injecting (in the callbacks).

        1. ``estimate`` and ``operator/command`` matched to their writers; 2. only then the
        ``estimate/injected`` publisher, matched to the controller (which waits for it).
        """
        valve_command = message_type('boomstab_msgs/msg/ValveCommand')
        return StagedServer(
            self.node, timeout_sec=self.options.match_timeout_s, process=lambda: None,
            stages=(lambda: [(self.node.create_subscription(
                        self._estimate, 'estimate', self._on_estimate, DEFAULT_QOS), 1),
                     (self.node.create_subscription(
                         valve_command, 'operator/command', self._on_operator_command,
                         DEFAULT_QOS), 1)],
                    lambda: [(self._create_publisher(), 1)]))


def main(argv: Sequence[str] | None = None) -> int:
    """``fault_injector_node [--ros-args ...]``: exit status as run_node."""
    return run_node(FaultInjectorNode, argv, node_name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
