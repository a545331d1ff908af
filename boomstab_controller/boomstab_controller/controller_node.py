"""controller_node: the fuzzy gain-scheduled PD of seed Section 5 as a ROS 2 node.

``ros2 run boomstab_controller controller_node``. Subscribes ``estimate``
(boomstab_msgs/Estimate) and ``operator/command`` (boomstab_msgs/ValveCommand); publishes
``valve/command`` (ValveCommand, source CONTROLLER, FALLBACK, or OPERATOR in mode ``off``),
``controller/state`` (boomstab_msgs/ControllerState) and ``/diagnostics``, all stamped with the
time t_k of the step they answer.

Lockstep (``lockstep: true``, the default): the command for step k is computed once the
estimate and the operator command stamped t_k are both in. If the estimate of t_k has not come
within ``estimate_timeout_s`` (wall clock) of the operator command, the core is called with the
newest estimate it has (or none), and decides (stale or missing input -> fallback to the
operator's command); the node does not wait again until an estimate arrives (a late one still
becomes the newest input).

A repeated estimate of the step last answered (the plant repeats its first step until
answered) is answered again with the same messages; the core sees every step once.

``lockstep: false`` (a rig): each estimate is answered at once with the newest operator
command; an operator command with no estimate for ``estimate_timeout_s`` is answered too (the
core falls back), so the valve keeps following the joystick when the estimator stops.

Supervision (:mod:`boomstab_controller.core.supervision`): the node also subscribes to the two
work-port pressures and passes each step's readings, the estimate's age and its rejected-sample
count to :class:`~boomstab_controller.core.supervision.SupervisedController`, which falls back
to the conventional command at the step the inputs become unusable (WARN on ``/diagnostics``
for a missing or stale estimate, ERROR for a failed sensor test) and blends control back in.
Faults are injected on the way in, never by this node: under a faulty scenario the bringup
puts ``boomstab_sim.fault_injector_node`` between the estimator and this node's ``estimate``
input. A lockstep input that will not come for a step (an estimate the fault withholds, a
reading a dropout silences, the estimates of a killed estimator) arrives as a marker on
``estimate``: an Estimate stamped t_k whose ``header.frame_id`` is ``absent:`` and the input
names; the step is then answered once the rest of its inputs are in, so a faulty lockstep run
is as deterministic as a healthy one.

No maths here: the core (:class:`boomstab_controller.core.Controller`) does it all.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from boomstab_controller.conversions import (
    controller_input_from_message,
    controller_state_message,
    valve_command_message,
)
from boomstab_controller.core import Controller, ControllerInput, ControllerParams
from boomstab_controller.core.params import NODE_NAME, default_params_path
from boomstab_controller.core.supervision import SupervisedController, SupervisionParams
from boomstab_middleware import (
    DEFAULT_QOS,
    SENSOR_DATA_QOS,
    message_type,
    run_node,
    stamp_to_nanoseconds,
    stamp_to_seconds,
)
from boomstab_middleware.descriptors import ParamSpec
from boomstab_middleware.nodekit import (
    Periodic,
    StagedServer,
    StampJoin,
    absent_inputs,
    declare_node_parameters,
    diagnostic_array,
    diagnostics_publisher,
    reconfigure_on_change,
    require_positive,
    spin_server,
    warn_counted,
)
from boomstab_middleware.timeutil import NANOSECONDS_PER_SECOND, nanoseconds_to_seconds

__all__ = ['ControllerNode', 'ControllerNodeOptions', 'main']

_NS_PER_S = NANOSECONDS_PER_SECOND
_PRESSURE_QOS = {'reliable': DEFAULT_QOS, 'sensor_data': SENSOR_DATA_QOS}


@dataclass(frozen=True, kw_only=True)
class ControllerNodeOptions:
    """Node-level parameters of controller_node (the control law's are ControllerParams)."""

    lockstep: bool = True  # pair estimate and operator command by stamp
    estimate_timeout_s: float = 0.5  # s wall, reasoning: >> one healthy step, < plant's 1 s
    match_timeout_s: float = 30.0  # s wall, reasoning: Fast DDS peers announce readers at 1 Hz
    valve_command_subscribers: int = 2  # plant_node + estimator_node must match before start
    diagnostics_period_s: float = 1.0  # s of message time between /diagnostics messages
    control_period_s: float = 1e-3  # s, the plant's control period (supervision's time base)
    resume_after_s: float = 0.05  # s of good inputs before control returns (reasoning)
    resume_blend_s: float = 0.02  # s, linear blend of the correction on the return (reasoning)
    pressure_qos: str = 'reliable'  # 'reliable' (lockstep) or 'sensor_data' (best effort)

    def __post_init__(self) -> None:
        if self.pressure_qos not in _PRESSURE_QOS:
            raise ValueError(f'pressure_qos: must be one of {", ".join(_PRESSURE_QOS)}, '
                             f'got {self.pressure_qos!r}')
        require_positive(self, ('estimate_timeout_s', 'match_timeout_s', 'diagnostics_period_s',
                                'control_period_s'))
        for name in ('resume_after_s', 'resume_blend_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'{name}: must be finite and >= 0, got {value!r}')
        if self.valve_command_subscribers < 0:
            raise ValueError(f'valve_command_subscribers: must be >= 0, got '
                             f'{self.valve_command_subscribers}')


_OPTION_DESCRIPTIONS = {
    'lockstep': 'true: answer step k once estimate and operator command stamped t_k are in; '
                'false: answer each estimate with the newest operator command',
    'estimate_timeout_s': '[s] wall clock to wait for the estimate of a step before the core '
                          'decides with the newest one it has (fallback when stale)',
    'match_timeout_s': '[s] wall clock to wait for the valve-command subscribers before '
                       'subscribing to the inputs',
    'valve_command_subscribers': 'subscribers valve/command must have before this node '
                                 'subscribes (plant_node and estimator_node: 2)',
    'diagnostics_period_s': '[s] message time between /diagnostics messages',
    'control_period_s': "[s] the plant's control period: the supervision's step (max input "
                        'age, resume and blend times)',
    'resume_after_s': '[s] inputs usable this long before control returns after a fallback',
    'resume_blend_s': '[s] the correction is blended in linearly over this time on the return',
    'pressure_qos': "QoS of the work-port pressure subscriptions: 'reliable' (ROS default, "
                    "lockstep) or 'sensor_data' (best effort, matches any transducer driver)",
}


# What may change while the loop runs (``ros2 param set``, parameter clients): the gains and the
# mode; everything else is read-only. Ranges are what the parameter services accept; the
# ControllerParams checks (|kp_max| >= |kp_min|, a known mode, ...) refuse the rest with their
# message as the reason.
_GAIN_RANGE_1_M = (-1000.0, 1000.0)  # 1/m, 10x the largest shipped |Kp| (106 /m)
_GAIN_RANGE_S_M = (-100.0, 100.0)  # s/m, 10x the largest shipped |Kd| (4.75 s/m)
_RUNTIME = {
    'mode': ParamSpec(read_only=False),
    **{name: ParamSpec(unit='1/m', read_only=False, range=_GAIN_RANGE_1_M)
       for name in ('kp_min', 'kp_max', 'kp_fixed')},
    **{name: ParamSpec(unit='s/m', read_only=False, range=_GAIN_RANGE_S_M)
       for name in ('kd_min', 'kd_max', 'kd_fixed')},
}


class ControllerNode:
    """Controller core behind ROS topics: estimate + operator command in, valve command out.

    Built by :func:`boomstab_middleware.run_node` with the middleware node; a parameter value
    the core or the options reject raises ``ConfigError`` (exit 2 with one line).
    """

    def __init__(self, node: Any) -> None:
        self.node = node
        self.log = node.get_logger()
        self.params, self.options = declare_node_parameters(
            node, ControllerParams, ControllerNodeOptions, defaults_file=default_params_path(),
            section=NODE_NAME, descriptions=_OPTION_DESCRIPTIONS, runtime=_RUNTIME)
        self.core = Controller(self.params)
        self.core.warm_up()  # the compiled kernels load here, before any publisher exists
        reconfigure_on_change(node, names=_RUNTIME, current=lambda: self.params,
                              apply=self._reconfigure)
        # Lockstep: the estimate of a step may be one period old at most (fallback from the
        # second step without one). Real time: estimates arrive on their own, so the core's
        # stale_timeout_s is the limit.
        period = self.options.control_period_s
        self.supervised = SupervisedController(self.core, SupervisionParams(
            control_period_s=period, max_input_age_s=period if self.options.lockstep else max(
                period, self.params.stale_timeout_s),
            resume_after_s=self.options.resume_after_s,
            resume_blend_s=self.options.resume_blend_s))
        self._input_rejected: int | None = None  # rejected_samples of the newest estimate
        self._pressures: tuple[float | None, float | None] | None = None
        self._newest_pressures: dict[str, tuple[int, float]] = {}
        self.counters = {'commands': 0, 'estimate_timeouts': 0, 'unanswered_steps': 0,
                         'late_inputs': 0, 'repeated_answers': 0, 'absent_markers': 0}
        self.pub_valve = node.create_publisher(
            message_type('boomstab_msgs/msg/ValveCommand'), 'valve/command', DEFAULT_QOS)
        self.pub_state = node.create_publisher(
            message_type('boomstab_msgs/msg/ControllerState'), 'controller/state', DEFAULT_QOS)
        self.pub_diagnostics = diagnostics_publisher(node)
        self._diagnostics_due = Periodic(round(self.options.diagnostics_period_s * _NS_PER_S))
        self.inputs = StampJoin(('operator', 'estimate', 'extend', 'retract'))
        self._input: ControllerInput | None = None  # newest estimate, as the core's input
        self._estimate_seen = time.monotonic()
        self._estimate_missing = False
        self._newest_operator: tuple[int, float] | None = None
        self._fallback = False
        self._last_answer: tuple[int, Any, Any] | None = None  # (stamp, valve, state) last sent

    def _reconfigure(self, params: ControllerParams) -> None:
        self.params = params
        self.core.reconfigure(params)

    # -- callbacks ---------------------------------------------------------------------
    def _on_estimate(self, msg: Any) -> None:
        self._estimate_seen = time.monotonic()
        if self.options.lockstep:
            self._estimate_missing = False  # the estimator is alive: wait for it again
            stamp_ns = stamp_to_nanoseconds(msg.header.stamp)
            if (self._last_answer is not None and stamp_ns == self._last_answer[0]
                    and self._input is not None and self._input.t == stamp_to_seconds(
                        msg.header.stamp)):
                # A repeated step (plant_node repeats step 0 until answered): repeat the
                # answer; the core must not see the step twice.
                for publisher, answer in zip((self.pub_valve, self.pub_state),
                                             self._last_answer[1:], strict=True):
                    publisher.publish(answer)
                self.counters['repeated_answers'] += 1
                return
            absent = absent_inputs(str(msg.header.frame_id))
            if absent is not None:  # inputs of this step that will not come (nodekit's marker)
                self.counters['absent_markers'] += 1
                for name in absent:
                    if name in self.inputs.names:
                        self._add(name, stamp_ns, None)
                return
            late = self.inputs.late
            self._add('estimate', stamp_ns, msg)
            if self.inputs.late > late and (
                    self._input is None or stamp_to_seconds(msg.header.stamp) > self._input.t):
                self._use_estimate(msg)  # late, but the newest
        else:
            self._use_estimate(msg)
            stamp_ns = stamp_to_nanoseconds(msg.header.stamp)
            u_operator = 0.0 if self._newest_operator is None else self._newest_operator[1]
            # Real time: the readings of this estimate's stamp if both are in (they travel
            # beside the estimate, not in step with it); else this step skips the sensor tests.
            extend, retract = (self._newest_pressures.get(name) for name in ('extend', 'retract'))
            self._pressures = None
            if (extend is not None and retract is not None
                    and extend[0] == retract[0] == stamp_ns):
                self._pressures = (extend[1], retract[1])
            self._answer(stamp_ns, u_operator)

    def _use_estimate(self, msg: Any) -> None:
        self._input = controller_input_from_message(msg)
        self._input_rejected = int(msg.rejected_samples)

    def _on_pressure(self, name: str, msg: Any) -> None:
        stamp_ns = stamp_to_nanoseconds(msg.header.stamp)
        self._newest_pressures[name] = (stamp_ns, float(msg.fluid_pressure))
        if self.options.lockstep:
            self._add(name, stamp_ns, float(msg.fluid_pressure))

    def _on_operator_command(self, msg: Any) -> None:
        stamp_ns = stamp_to_nanoseconds(msg.header.stamp)
        self._newest_operator = (stamp_ns, float(msg.command))
        if self.options.lockstep:
            self._add('operator', stamp_ns, msg)
        elif time.monotonic() - self._estimate_seen > self.options.estimate_timeout_s:
            self.counters['estimate_timeouts'] += 1
            self._answer(stamp_ns, float(msg.command))

    def _add(self, name: str, stamp_ns: int, value: Any) -> None:
        late = self.inputs.late
        self.inputs.add(name, stamp_ns, value)
        self.counters['late_inputs'] += self.inputs.late - late

    # -- control -----------------------------------------------------------------------
    def process(self) -> None:
        """Answer every step that is ready (lockstep), oldest first."""
        while self.options.lockstep:
            ready = self.inputs.complete()
            if ready is not None:
                stamp_ns = ready[0]
                self._estimate_missing = False
            else:
                oldest = self.inputs.oldest()
                if oldest is None or 'operator' not in oldest[1]:
                    return
                stamp_ns = oldest[0]
                if not self._estimate_missing and (
                        oldest[2] < self.options.estimate_timeout_s):
                    return
                self._estimate_missing = True
                self.counters['estimate_timeouts'] += 1
                warn_counted(self.log, self.counters['estimate_timeouts'],
                             f'no estimate for t={nanoseconds_to_seconds(stamp_ns):.6f} s: '
                             'the controller decides with the newest one it has')
            dropped = self.inputs.dropped
            group = self.inputs.take(stamp_ns)
            self.counters['unanswered_steps'] += self.inputs.dropped - dropped
            if group.get('estimate') is not None:
                self._use_estimate(group['estimate'])
            self._pressures = (group.get('extend'), group.get('retract'))
            self._answer(stamp_ns, float(group['operator'].command))

    def _answer(self, stamp_ns: int, u_operator: float) -> None:
        output = self.supervised.update(
            nanoseconds_to_seconds(stamp_ns), u_operator, self._input,
            rejected_samples=self._input_rejected, pressures=self._pressures)
        self._last_answer = (stamp_ns,
                             valve_command_message(stamp_ns, output, mode=self.params.mode),
                             controller_state_message(stamp_ns, output))
        self.pub_valve.publish(self._last_answer[1])
        self.pub_state.publish(self._last_answer[2])
        self.counters['commands'] += 1
        if output.fallback != self._fallback:
            self._fallback = output.fallback
            if self._fallback:
                self.log.warning(f'falling back to the operator command at '
                                 f't={nanoseconds_to_seconds(stamp_ns):.6f} s '
                                 f'({output.fallback_reason})')
            else:
                self.log.info(f'control resumed at t={nanoseconds_to_seconds(stamp_ns):.6f} s')
        if self._diagnostics_due.due(stamp_ns):
            self._publish_diagnostics(stamp_ns)

    def _publish_diagnostics(self, stamp_ns: int) -> None:
        core = self.core.diagnostics()
        supervision = self.supervised.diagnostics()
        reason = self.supervised.reason
        if self._fallback and reason.startswith(('sensor_', 'rejected')):
            level = 'ERROR'
        elif self._fallback or self.counters['estimate_timeouts']:
            level = 'WARN'
        else:
            level = 'OK'
        self.pub_diagnostics.publish(diagnostic_array(
            stamp_ns, name=f'{self.node.get_fully_qualified_name()}: controller',
            hardware_id=f'mode {self.params.mode}', level=level,
            message=(f'fallback to the operator command ({reason})' if self._fallback
                     else 'controlling'),
            values={'t_s': repr(nanoseconds_to_seconds(stamp_ns)),
                    'lockstep': self.options.lockstep, 'mode': self.params.mode,
                    'updates': core.updates, 'fallbacks': core.fallback_updates,
                    'fallback_entries': core.fallback_entries,
                    **{f'fallbacks_{reason}': count for reason, count in core.by_reason.items()},
                    'operator_rejected': core.operator_rejected,
                    'operator_clipped': core.operator_clipped,
                    'reason': reason, 'unusable_steps': supervision.unusable_steps,
                    'unusable_entries': supervision.entries,
                    **{f'unusable_{name}': count
                       for name, count in supervision.by_reason.items()},
                    'max_resume_step': repr(supervision.max_resume_step),
                    **self.counters}))

    # -- run ---------------------------------------------------------------------------
    def run(self) -> int:
        """Start up in stages (:meth:`server`), then answer until shutdown."""
        return spin_server(self.node, self.server())

    def server(self) -> StagedServer:
        """The start-up in stages (docs/nodes.md) and the answering, one tick at a time.

        1. valve/command has matched plant_node and estimator_node; 2. (lockstep) the estimate
        reader has matched the estimator's writer, which the estimator creates only once all
        its own readers matched; 3. only then operator/command (and, in lockstep, the two
        work-port readings), which the plant waits for before step 0. So no answer and no
        estimate of the run can be dropped by a reader that has not yet processed its writer's
        announcement.
        """
        wait = 1 if self.options.lockstep else 0  # a rig needs no estimator to start
        return StagedServer(
            self.node, timeout_sec=self.options.match_timeout_s, process=self.process,
            on_serving=self._start_estimate_clock,
            stages=(lambda: [(self.pub_valve, self.options.valve_command_subscribers)],
                    lambda: [(self.node.create_subscription(
                        message_type('boomstab_msgs/msg/Estimate'), 'estimate',
                        self._on_estimate, DEFAULT_QOS), wait)],
                    # a rig's joystick too: its first samples must not be dropped
                    lambda: self._subscribe_operator_and_pressures(wait)))

    def _start_estimate_clock(self) -> None:
        """Real time: the wait for estimates starts when serving does.

        Not at construction: the start-up's waits for matches are no estimate timeout.
        """
        self._estimate_seen = time.monotonic()

    def _subscribe_operator_and_pressures(self, wait: int) -> list[tuple[Any, int]]:
        """operator/command (waited for: 1 publisher) and the two work-port readings.

        The readings (the supervision checks them) are waited for in lockstep, where the plant
        publishes them and none may be dropped; in real time (``wait`` 0) a rig's transducers
        stream on their own and may start after the node, so start-up does not wait for them.
        """
        fluid_pressure = message_type('sensor_msgs/msg/FluidPressure')
        return [(self.node.create_subscription(
                    message_type('boomstab_msgs/msg/ValveCommand'), 'operator/command',
                    self._on_operator_command, DEFAULT_QOS), 1),
                *[(self.node.create_subscription(
                    fluid_pressure, f'work_port/{name}/pressure',
                    lambda msg, name=name: self._on_pressure(name, msg),
                    _PRESSURE_QOS[self.options.pressure_qos]), wait)
                  for name in ('extend', 'retract')]]


def main(argv: Sequence[str] | None = None) -> int:
    """``controller_node [--ros-args ...]``: run the controller node; exit status as run_node."""
    return run_node(ControllerNode, argv, node_name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
