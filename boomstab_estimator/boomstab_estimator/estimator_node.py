"""estimator_node: the pressure-only estimator of seed Section 4 as a ROS 2 node.

``ros2 run boomstab_estimator estimator_node``. Subscribes ``work_port/extend/pressure`` and
``work_port/retract/pressure`` (sensor_msgs/FluidPressure, Pa absolute), ``operator/command``
and ``valve/command`` (boomstab_msgs/ValveCommand); publishes ``estimate``
(boomstab_msgs/Estimate, stamped with the pressures' sample time) and ``/diagnostics``.

Lockstep (``lockstep: true``, the default): step k is estimated once both pressures and the
operator command stamped t_k have arrived, with u_valve = the valve command stamped t_{k-1},
i.e. the command the valve held over [t_{k-1}, t_k] (0, valve neutral, before the first step,
as the in-process loop). If that command has not arrived within ``valve_command_timeout_s``
(wall clock) the plant has held the valve at closed centre over step k-1, so 0 is used
(counted; the node does not wait again until a valve command arrives).

A step the plant sends again (its first, until answered) is answered again with the estimate
already sent; the core sees every step once.

``lockstep: false`` (a rig): step k is estimated once both pressures stamped t_k have arrived
(one acquisition), with the newest operator and valve commands (0 before the first).

No maths here: the core (:class:`boomstab_estimator.core.Estimator`) does it all.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from boomstab_estimator.conversions import estimate_message
from boomstab_estimator.core import Estimator, EstimatorParams, default_estimator_param_path
from boomstab_middleware import (
    DEFAULT_QOS,
    SENSOR_DATA_QOS,
    message_type,
    run_node,
    stamp_to_nanoseconds,
)
from boomstab_middleware.nodekit import (
    Periodic,
    StagedServer,
    StampJoin,
    declare_node_parameters,
    diagnostic_array,
    diagnostics_publisher,
    require_positive,
    spin_server,
    warn_counted,
)
from boomstab_middleware.timeutil import NANOSECONDS_PER_SECOND, nanoseconds_to_seconds

__all__ = ['NODE_NAME', 'EstimatorNode', 'EstimatorNodeOptions', 'main']

NODE_NAME = 'estimator_node'
_NS_PER_S = NANOSECONDS_PER_SECOND
_PRESSURE_QOS = {'reliable': DEFAULT_QOS, 'sensor_data': SENSOR_DATA_QOS}


@dataclass(frozen=True, kw_only=True)
class EstimatorNodeOptions:
    """Node-level parameters of estimator_node (the estimator's are :class:`EstimatorParams`)."""

    lockstep: bool = True  # pair inputs by stamp, u_valve = command of the previous step
    valve_command_timeout_s: float = 0.5  # s wall, reasoning: >> one healthy step (~1 ms)
    match_timeout_s: float = 30.0  # s wall, reasoning: Fast DDS peers announce readers at 1 Hz
    pressure_qos: str = 'reliable'  # 'reliable' (lockstep) or 'sensor_data' (best effort)
    diagnostics_period_s: float = 1.0  # s of message time between /diagnostics messages

    def __post_init__(self) -> None:
        require_positive(self, ('valve_command_timeout_s', 'match_timeout_s',
                                'diagnostics_period_s'))
        if self.pressure_qos not in _PRESSURE_QOS:
            raise ValueError(f'pressure_qos: must be one of {", ".join(_PRESSURE_QOS)}, '
                             f'got {self.pressure_qos!r}')


_OPTION_DESCRIPTIONS = {
    'lockstep': 'true: estimate step k from inputs stamped t_k with the valve command stamped '
                't_k-1; false: newest commands with each pair of pressures',
    'valve_command_timeout_s': '[s] wall clock to wait for the previous step\'s valve command '
                               '(lockstep) before using closed centre (what the plant then '
                               'integrates)',
    'match_timeout_s': '[s] wall clock to wait for the estimate subscriber before subscribing '
                       'to the inputs',
    'pressure_qos': "QoS of the pressure subscriptions: 'reliable' (ROS default, lockstep) or "
                    "'sensor_data' (best effort, matches any transducer driver)",
    'diagnostics_period_s': '[s] message time between /diagnostics messages',
}


class EstimatorNode:
    """Estimator core behind ROS topics: work-port pressures + commands in, estimate out.

    ``node`` is the middleware node (either backend). Raises ``ConfigError`` for parameter
    values that :class:`EstimatorParams` or the options reject.
    """

    def __init__(self, node: Any) -> None:
        self.node = node
        self.log = node.get_logger()
        self.params, self.options = declare_node_parameters(
            node, EstimatorParams, EstimatorNodeOptions,
            defaults_file=default_estimator_param_path(), section=NODE_NAME,
            descriptions=_OPTION_DESCRIPTIONS)
        self.core = Estimator(self.params)
        self.core.warm_up()  # the compiled kernel loads here, before any publisher exists
        self.counters = {'estimates': 0, 'valve_command_timeouts': 0, 'incomplete_steps': 0,
                         'late_inputs': 0, 'repeated_estimates': 0, 'rejected_samples': 0}
        self.pub_estimate: Any = None  # created in run(), once every input has matched
        self.pub_diagnostics = diagnostics_publisher(node)
        self._diagnostics_due = Periodic(round(self.options.diagnostics_period_s * _NS_PER_S))
        names = ('extend', 'retract', 'operator') if self.options.lockstep else (
            'extend', 'retract')
        self.inputs = StampJoin(names)
        self._valve_by_stamp: dict[int, float] = {}
        self._newest_valve = 0.0  # [1] valve neutral until a command arrives
        self._newest_operator = 0.0  # [1] joystick neutral until a command arrives
        self._previous: tuple[int, float] | None = None  # (stamp, u_operator) of the last step
        self._valve_missing = False
        self._last_estimate: Any = None
        self._last_message: tuple[int, Any] | None = None  # (stamp, estimate message) last sent
        self._degraded = False
        # valve/command first: the controller waits for this subscription before subscribing.
        self.sub_valve = node.create_subscription(
            message_type('boomstab_msgs/msg/ValveCommand'), 'valve/command',
            self._on_valve_command, DEFAULT_QOS)

    # -- callbacks ---------------------------------------------------------------------
    def _on_valve_command(self, msg: Any) -> None:
        self._valve_missing = False  # the controller is alive: wait for its commands again
        self._newest_valve = float(msg.command)
        self._valve_by_stamp[stamp_to_nanoseconds(msg.header.stamp)] = float(msg.command)

    def _on_input(self, name: str, stamp: Any, value: float) -> None:
        stamp_ns = stamp_to_nanoseconds(stamp)
        if (name == 'extend' and self._last_message is not None
                and stamp_ns == self._last_message[0]):
            # The plant repeats a step whose answer it has not seen (step 0, see plant_node):
            # repeat the estimate; the core must not see the step twice.
            self.pub_estimate.publish(self._last_message[1])
            self.counters['repeated_estimates'] += 1
            return
        late = self.inputs.late
        self.inputs.add(name, stamp_ns, value)
        self.counters['late_inputs'] += self.inputs.late - late

    def _on_operator_command(self, msg: Any) -> None:
        self._newest_operator = float(msg.command)
        if self.options.lockstep:
            self._on_input('operator', msg.header.stamp, float(msg.command))

    # -- estimation --------------------------------------------------------------------
    def _valve_for(self, stamp_ns: int) -> float | None:
        """u_valve for the step stamped ``stamp_ns``; None: keep waiting for it."""
        if not self.options.lockstep:
            return self._newest_valve
        if self._previous is None:
            return 0.0  # valve neutral before the first step, as the in-process loop
        previous_ns, _previous_operator = self._previous
        skipped = [s for s in self._valve_by_stamp if previous_ns < s < stamp_ns]
        if skipped:
            # Steps went unestimated (a sensor dropout): the valve held the command of the step
            # just before this one, not that of the last step estimated.
            self._valve_missing = False
            return self._valve_by_stamp[max(skipped)]
        if previous_ns in self._valve_by_stamp:
            self._valve_missing = False
            return self._valve_by_stamp[previous_ns]
        if not self._valve_missing and (
                self.inputs.age(stamp_ns) < self.options.valve_command_timeout_s):
            return None
        self._valve_missing = True
        self.counters['valve_command_timeouts'] += 1
        warn_counted(self.log, self.counters['valve_command_timeouts'],
                     f'no valve command for t={nanoseconds_to_seconds(previous_ns):.6f} s: '
                     'using closed centre, 0 (what the plant integrates then)')
        return 0.0

    def process(self) -> None:
        """Estimate every step whose inputs are complete, oldest first."""
        while True:
            ready = self.inputs.complete()
            if ready is None:
                return
            stamp_ns = ready[0]
            u_valve = self._valve_for(stamp_ns)
            if u_valve is None:
                return
            dropped = self.inputs.dropped
            group = self.inputs.take(stamp_ns)
            self.counters['incomplete_steps'] += self.inputs.dropped - dropped
            u_operator = group['operator'] if self.options.lockstep else self._newest_operator
            if self.pub_estimate is None:  # driven without run() (tests feed callbacks)
                self._create_estimate_publisher()
            estimate = self.core.update(nanoseconds_to_seconds(stamp_ns), group['extend'],
                                        group['retract'], u_operator, u_valve)
            message = estimate_message(stamp_ns, estimate)
            self.pub_estimate.publish(message)
            self._last_message = (stamp_ns, message)
            self.counters['estimates'] += 1
            self.counters['rejected_samples'] = int(estimate.rejected_samples)
            if estimate.degraded != self._degraded:
                self._degraded = bool(estimate.degraded)
                (self.log.warning if self._degraded else self.log.info)(
                    f'estimate {"degraded" if self._degraded else "valid again"} at '
                    f't={nanoseconds_to_seconds(stamp_ns):.6f} s')
            self._last_estimate = estimate
            self._previous = (stamp_ns, u_operator)
            for old in [s for s in self._valve_by_stamp if s < stamp_ns]:
                del self._valve_by_stamp[old]
            if self._diagnostics_due.due(stamp_ns):
                self._publish_diagnostics(stamp_ns)

    def _publish_diagnostics(self, stamp_ns: int) -> None:
        problems = self.counters['valve_command_timeouts'] + self.counters['rejected_samples']
        level = 'ERROR' if self._degraded else ('WARN' if problems else 'OK')
        mode = self._last_estimate.mode.name if self._last_estimate is not None else 'none'
        self.pub_diagnostics.publish(diagnostic_array(
            stamp_ns, name=f'{self.node.get_fully_qualified_name()}: estimator',
            hardware_id='work-port pressure transducers', level=level,
            message='degraded' if self._degraded else f'mode {mode}',
            values={'t_s': repr(nanoseconds_to_seconds(stamp_ns)),
                    'lockstep': self.options.lockstep, 'degraded': self._degraded,
                    **self.counters}))

    # -- run ---------------------------------------------------------------------------
    def _subscribe_inputs(self) -> list[Any]:
        fluid_pressure = message_type('sensor_msgs/msg/FluidPressure')
        qos = _PRESSURE_QOS[self.options.pressure_qos]
        return [
            self.node.create_subscription(
                fluid_pressure, 'work_port/extend/pressure',
                lambda msg: self._on_input('extend', msg.header.stamp, float(msg.fluid_pressure)),
                qos),
            self.node.create_subscription(
                fluid_pressure, 'work_port/retract/pressure',
                lambda msg: self._on_input('retract', msg.header.stamp,
                                           float(msg.fluid_pressure)),
                qos),
            self.node.create_subscription(message_type('boomstab_msgs/msg/ValveCommand'),
                                          'operator/command', self._on_operator_command,
                                          DEFAULT_QOS)]

    def _create_estimate_publisher(self) -> Any:
        self.pub_estimate = self.node.create_publisher(
            message_type('boomstab_msgs/msg/Estimate'), 'estimate', DEFAULT_QOS)
        return self.pub_estimate

    def run(self) -> int:
        """Start up in stages (:meth:`server`), then estimate until shutdown."""
        return spin_server(self.node, self.server())

    def server(self) -> StagedServer:
        """The start-up in stages (docs/nodes.md) and the estimating, one tick at a time.

        1. this node's valve/command reader has matched the controller's writer; 2. its input
        readers have matched the plant's writers (inputs that arrive are kept); 3. only then
        the estimate publisher, matched to the controller. The controller subscribes to
        operator/command (which the plant waits for) only after its estimate reader has
        matched this publisher, so before step 0 every reader of the loop knows its writer.
        """
        wait = 1 if self.options.lockstep else 0  # a rig's estimator starts on its own
        return StagedServer(
            self.node, timeout_sec=self.options.match_timeout_s, process=self.process,
            stages=(lambda: [(self.sub_valve, wait)],
                    lambda: [(sub, wait) for sub in self._subscribe_inputs()],
                    lambda: [(self._create_estimate_publisher(), 1)]))

def main(argv: Sequence[str] | None = None) -> int:
    """``estimator_node [--ros-args ...]``: run the estimator node; exit status as run_node."""
    return run_node(EstimatorNode, argv, node_name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
