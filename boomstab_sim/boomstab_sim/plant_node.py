"""plant_node: the simulated hydraulic boom as a ROS 2 node (``ros2 run boomstab_sim plant_node``).

Publishes, for every control step k at t_k = k * control_period_s (every header stamp = t_k,
in whole nanoseconds): ``/clock``, ``operator/command`` (the scenario's joystick command,
source OPERATOR), the measured ``work_port/extend/pressure`` and ``work_port/retract/pressure``
and, for evaluation only, ``truth/chamber/piston/pressure``, ``truth/chamber/rod/pressure`` and
``truth/boom_state``. Subscribes ``valve/command``.

Lockstep (``lockstep: true``, the default): the plant integrates [t_k, t_k+1] only once the
valve command stamped t_k has arrived, or after ``step_timeout_s`` (wall clock) with the valve
at closed centre (the counterbalance valves hold the load; counted, ERROR on ``/diagnostics``)
until the controller answers again; the gap is logged (``fault: gap <s> s <n> steps``, and a
``controller_gap`` event, :mod:`boomstab_middleware.events`).
Before step 0 it waits until its publishers have matched their subscribers (samples written
before a match are lost).
After the last step it exits 0. With ``recorder_window_steps`` > 0 it also stays at most that
many steps ahead of the stamp a recorder reports on ``recorder/progress``.

Real time (``lockstep: false``): one step per control period of wall clock; each step
integrates the last period with the newest valve command and publishes the next sample. It
counts deadline misses (the valve command stamped t_k not received by the end of period k on
its wall-clock schedule) and command latencies (receipt minus the wall time step k's pressures
were published; :mod:`boomstab_sim.core.deadlines`), publishes them on ``/diagnostics``
(``deadline_*``, ``command_latency_*_s``) and, after waiting out the last period, prints them
as one ``deadlines: ...`` line on stderr and a ``deadlines`` event on stdout (the bringup puts
them into metrics.json).

Faults and authority: the scenario's sensor faults (:mod:`boomstab_sim.core.faults`) act on the
published work-port readings at exact steps; before a step with a scheduled ``kill`` the plant
prints ``fault: kill <node> before step <k>`` (and a ``kill_request`` event) and waits for the
bringup's SIGUSR1. Only the
valve/command writer matched at start (the controller) drives the valve: a second matched
writer, or a sample from another writer, is an ERROR on ``/diagnostics``, the valve is held at
closed centre for the rest of the run and the node exits 3 at the end.

No maths here: messages <-> core dataclasses (:mod:`boomstab_sim.conversions`), the core does
the rest (:class:`boomstab_sim.core.plant.Plant`).
"""

from __future__ import annotations

import math
import signal
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from boomstab_middleware import DEFAULT_QOS, message_type, run_node, stamp_to_nanoseconds
from boomstab_middleware.events import emit_event
from boomstab_middleware.nodekit import (
    Periodic,
    declare_node_parameters,
    diagnostic_array,
    diagnostics_publisher,
    require_positive,
    wait_for_matches,
    warn_counted,
)
from boomstab_middleware.timeutil import NANOSECONDS_PER_SECOND, nanoseconds_to_seconds
from boomstab_sim.conversions import (
    boom_state_message,
    clock_message,
    operator_command_message,
    pressure_message,
    valve_command_from_message,
)
from boomstab_sim.core.deadlines import DeadlineAccount, format_summary_line
from boomstab_sim.core.faults import SensorFaults, kill_steps
from boomstab_sim.core.params import NODE_NAME, PlantParams, default_plant_param_path
from boomstab_sim.core.plant import Plant
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

__all__ = ['PlantNode', 'PlantNodeOptions', 'main']

_NS_PER_S = NANOSECONDS_PER_SECOND
CLOSED_CENTRE = 0.0  # valve command, spool centred: the counterbalance valves hold the load
INTRUSION_STATUS = 3  # exit status after another writer than the controller was on valve/command


@dataclass(frozen=True, kw_only=True)
class PlantNodeOptions:
    """Node-level parameters of plant_node (the physics are :class:`PlantParams`)."""

    scenario_file: str = ''  # '' = the shipped Figure 14 profile, config/scenarios/paper.yaml
    control_period_s: float = 1e-3  # s, 1 kHz control loop (seed Section 7; closed_loop's dt)
    lockstep: bool = True  # wait for each step's valve command (deterministic)
    step_timeout_s: float = 1.0  # s wall, reasoning: >> a healthy step (~1 ms here)
    first_step_resend_s: float = 0.25  # s wall, reasoning: > Fast DDS's 80 ms first-sample gap
    match_timeout_s: float = 30.0  # s wall, reasoning: Fast DDS peers announce readers at 1 Hz
    recorder_window_steps: int = 0  # steps, 0 = do not wait for a recorder
    recorder_timeout_s: float = 30.0  # s wall without recorder progress before giving up on it
    diagnostics_period_s: float = 1.0  # s of simulation time between /diagnostics messages
    publish_truth: bool = True  # publish truth/* (evaluation only)

    def __post_init__(self) -> None:
        require_positive(self, ('control_period_s', 'step_timeout_s', 'first_step_resend_s',
                                'match_timeout_s', 'recorder_timeout_s',
                                'diagnostics_period_s'))
        period_ns = self.control_period_s * _NS_PER_S
        if abs(period_ns - round(period_ns)) > 1e-6 * max(1.0, period_ns):
            raise ValueError(f'control_period_s: must be a whole number of nanoseconds, got '
                             f'{self.control_period_s!r}')
        if self.recorder_window_steps < 0:
            raise ValueError(
                f'recorder_window_steps: must be >= 0, got {self.recorder_window_steps}')


_OPTION_DESCRIPTIONS = {
    'scenario_file': 'scenario YAML (operator command profile, load, noise, plant overrides); '
                     'empty: the shipped paper.yaml (seed Figure 14)',
    'control_period_s': '[s] control period: the plant publishes a sample every period',
    'lockstep': 'true: integrate step k only after the valve command stamped t_k (or the step '
                'timeout); false: real time, one step per period of wall clock, newest command',
    'step_timeout_s': '[s] wall clock to wait for a valve command before closing the valve '
                      '(closed centre, lockstep); in real time, the oldest command still used',
    'first_step_resend_s': '[s] wall clock between resends of step 0 (operator command and '
                           'pressures) until its valve command arrives (lockstep)',
    'match_timeout_s': '[s] wall clock to wait before step 0 for the subscribers and the '
                       'valve-command publisher to match (then start anyway, with a warning)',
    'recorder_window_steps': '[steps] run at most this many steps ahead of recorder/progress; '
                             '0: do not wait for a recorder',
    'recorder_timeout_s': '[s] wall clock without recorder progress before flow control is '
                          'abandoned (error logged, counted)',
    'diagnostics_period_s': '[s] simulation time between /diagnostics messages',
    'publish_truth': 'publish truth/chamber/*/pressure and truth/boom_state (evaluation only)',
}


class PlantNode:
    """The plant core behind ROS topics; see the module docstring.

    Args:
        node: The middleware node (``boomstab_middleware.api.NodeLike``).

    Raises:
        ConfigError: A bad parameter value or scenario file.
    """

    def __init__(self, node: Any) -> None:
        self.node = node
        self.log = node.get_logger()
        self.params, self.options = declare_node_parameters(
            node, PlantParams, PlantNodeOptions, defaults_file=default_plant_param_path(),
            section=NODE_NAME, descriptions=_OPTION_DESCRIPTIONS)
        options = self.options
        self.scenario = load_scenario(options.scenario_file or paper_scenario_path())
        self.plant = Plant(self.scenario.plant_params(self.params),
                           mass_scale=self.scenario.mass_scale, noise=self.scenario.noise,
                           seed=self.scenario.seed)
        self.dt = options.control_period_s
        self.dt_ns = round(options.control_period_s * _NS_PER_S)
        self.n_steps = round(self.scenario.duration_s / self.dt)
        self.counters = {'steps': 0, 'step_timeouts': 0, 'rejected_valve_commands': 0,
                         'late_valve_commands': 0, 'first_step_resends': 0,
                         'recorder_waits': 0, 'recorder_timeouts': 0, 'closed_centre_steps': 0,
                         'foreign_valve_commands': 0, 'valve_writers_max': 0,
                         'recorder_lead_max_steps': 0}
        # Deterministic fault injection (the scenario's faults list, boomstab_sim.core.faults).
        self.sensor_faults = SensorFaults(self.scenario.faults, self.dt)
        self.kills = kill_steps(self.scenario.faults, self.dt)
        self._kill_done = False
        # Valve authority: only the writer matched at start (the controller) drives the valve.
        self._authorised_writer: int | None = None  # writer of the first command received
        self._one_writer = False  # exactly one valve/command writer matched at start
        self._intrusion = ''  # why the valve is held at closed centre for the rest of the run
        self._controller_lost = False  # a step timed out: closed centre until a command comes
        self._lost_since = 0.0  # wall time the controller was last heard of (monotonic s)
        self._lost_steps = 0  # steps without a command since then
        self._lockstep_inputs: list[tuple[Any, Any]] = []
        # Real time: deadline misses and command latencies (wall clock, time.monotonic).
        self.deadlines = DeadlineAccount(period_s=self.dt)  # used only when not lockstep
        self._inputs_published_s = 0.0  # wall time step k's pressures were published
        # Before any publisher exists (peers start serving after it), in lockstep too: loading
        # the compiled integrator at the first advance would stall the loop inside a step.
        self._warm_up()
        fluid_pressure = message_type('sensor_msgs/msg/FluidPressure')
        valve_command = message_type('boomstab_msgs/msg/ValveCommand')
        clock = message_type('rosgraph_msgs/msg/Clock')
        self.pub_clock = node.create_publisher(clock, '/clock', DEFAULT_QOS)
        self.pub_operator = node.create_publisher(valve_command, 'operator/command', DEFAULT_QOS)
        self.pub_extend = node.create_publisher(fluid_pressure, 'work_port/extend/pressure',
                                                DEFAULT_QOS)
        self.pub_retract = node.create_publisher(fluid_pressure, 'work_port/retract/pressure',
                                                 DEFAULT_QOS)
        self.pub_truth: list[Any] = []
        if options.publish_truth:
            self.pub_truth = [
                node.create_publisher(fluid_pressure, 'truth/chamber/piston/pressure',
                                      DEFAULT_QOS),
                node.create_publisher(fluid_pressure, 'truth/chamber/rod/pressure', DEFAULT_QOS),
                node.create_publisher(message_type('boomstab_msgs/msg/BoomState'),
                                      'truth/boom_state', DEFAULT_QOS)]
        self.pub_diagnostics = diagnostics_publisher(node)
        self._diagnostics_due = Periodic(round(options.diagnostics_period_s * _NS_PER_S))
        self._valve: tuple[int, float] | None = None  # newest usable (stamp ns, command)
        self._waiting_ns = -1  # stamp of the step whose valve command the plant waits for
        self.sub_valve = node.create_subscription(valve_command, 'valve/command',
                                                  self._on_valve_command, DEFAULT_QOS)
        self._recorded_ns: int | None = None  # newest stamp the recorder reports written
        self._recorder_seen = time.monotonic()
        self._recorder_active = options.recorder_window_steps > 0
        if self._recorder_active:
            self.sub_progress = node.create_subscription(
                clock, 'recorder/progress', self._on_recorder_progress, DEFAULT_QOS)
        self.log.info(
            f"scenario '{self.scenario.name}': {self.n_steps} steps of {self.dt} s, "
            f"{'lockstep' if options.lockstep else 'real time'}")

    # -- callbacks ---------------------------------------------------------------------
    def _on_valve_command(self, msg: Any) -> None:
        received_s = time.monotonic()
        writer = _writer_of(msg)
        if writer is not None and self._authorised_writer is None and self._one_writer:
            self._authorised_writer = writer  # the only writer matched at start: the controller
        if (writer is not None and self._authorised_writer is not None
                and writer != self._authorised_writer):
            self.counters['foreign_valve_commands'] += 1
            self._raise_intrusion(f'valve command from an unexpected writer ({writer})')
            return
        parsed = valve_command_from_message(msg)
        if parsed is None:
            self.counters['rejected_valve_commands'] += 1
            warn_counted(self.log, self.counters['rejected_valve_commands'],
                         f'valve command {msg.command!r} not finite or outside [-1, 1]: ignored')
            return
        if not self.options.lockstep:
            step, off_grid = divmod(parsed[0], self.dt_ns)
            self.deadlines.command_received(-1 if off_grid else step, received_s=received_s)
        if parsed[0] < self._waiting_ns or (self._valve is not None
                                            and parsed[0] < self._valve[0]):
            self.counters['late_valve_commands'] += 1
            return
        self._valve = parsed
        if self._controller_lost:
            self._controller_lost = False
            gap_s = time.monotonic() - self._lost_since
            self.log.warning(f'controller back at t={nanoseconds_to_seconds(parsed[0]):.6f} s '
                             f'after a gap of {gap_s:.3f} s wall ({self._lost_steps} steps at '
                             'closed centre)')
            print(f'fault: gap {gap_s:.6f} s {self._lost_steps} steps', file=sys.stderr,
                  flush=True)
            emit_event('controller_gap', gap_s=gap_s, closed_centre_steps=self._lost_steps)

    # -- valve authority ---------------------------------------------------------------
    def _matched_writers(self) -> list[int] | None:
        """Handles of the writers matched on valve/command (None where the backend hides them)."""
        reader = getattr(self.sub_valve, '_reader', None)
        if reader is None:
            return None
        try:
            return [int(handle) for handle in reader.get_matched_publications()]
        except Exception:  # a backend without the call: count only
            return None

    def _check_valve_writers(self) -> None:
        """A second writer on valve/command, or a different one, is an intrusion."""
        writers = self._matched_writers()
        count = len(writers) if writers is not None else self.node.count_publishers(
            'valve/command')
        self.counters['valve_writers_max'] = max(self.counters['valve_writers_max'], count)
        if count > 1:
            self._raise_intrusion(f'{count} writers matched on valve/command (expected 1: '
                                  f'the controller)')

    def _raise_intrusion(self, why: str) -> None:
        if self._intrusion:
            return
        self._intrusion = why
        self.log.error(f'{why}: valve at closed centre for the rest of the run')
        self._publish_diagnostics(max(0, self.counters['steps'] - 1) * self.dt_ns)

    def _await_kill(self, k: int) -> None:
        """A scheduled kill: ask the bringup to kill the named nodes, wait until it has."""
        victims = self.kills.get(k)
        if not victims or not self.node.ok():
            return
        self._kill_done = False
        previous = signal.signal(signal.SIGUSR1, self._on_kill_done)
        try:
            for victim in victims:
                print(f'fault: kill {victim} before step {k}', file=sys.stderr, flush=True)
                emit_event('kill_request', node=victim, before_step=k)
            deadline = time.monotonic() + self.options.match_timeout_s
            while not self._kill_done and self.node.ok() and time.monotonic() < deadline:
                self.node.spin_once(0.01)
            if not self._kill_done:
                self.log.warning(f'fault kill before step {k}: no bringup confirmed it within '
                                 f'{self.options.match_timeout_s} s; running on')
        finally:
            signal.signal(signal.SIGUSR1, previous)

    def _on_kill_done(self, signum: int, frame: Any) -> None:
        self._kill_done = True

    def _on_recorder_progress(self, msg: Any) -> None:
        self._recorded_ns = stamp_to_nanoseconds(msg.clock)
        self._recorder_seen = time.monotonic()

    # -- one step ----------------------------------------------------------------------
    def _publish_step(self, k: int) -> float:
        """Publish the clock, operator command, pressures and truth of step k."""
        t_ns = k * self.dt_ns
        sample = self.plant.sample()
        u_operator = self.scenario.operator_command(nanoseconds_to_seconds(t_ns))
        self.pub_clock.publish(clock_message(t_ns))
        readings = self.sensor_faults.apply(k, sample.p_work_extend, sample.p_work_retract)
        self._lockstep_inputs = [
            (self.pub_operator, operator_command_message(t_ns, u_operator))]
        self._lockstep_inputs += [
            (publisher, pressure_message(t_ns, reading))
            for publisher, reading in zip((self.pub_extend, self.pub_retract), readings,
                                          strict=True)
            if reading is not None]  # None: a sensor dropout, nothing published
        for publisher, msg in self._lockstep_inputs:
            publisher.publish(msg)
        self._inputs_published_s = time.monotonic()
        if self.pub_truth:
            self.pub_truth[0].publish(pressure_message(t_ns, sample.p_chamber_piston))
            self.pub_truth[1].publish(pressure_message(t_ns, sample.p_chamber_rod))
            self.pub_truth[2].publish(boom_state_message(t_ns, sample))
        self.counters['steps'] = k + 1
        if self._diagnostics_due.due(t_ns):
            self._publish_diagnostics(t_ns)
        return u_operator

    def _await_valve_command(self, k: int, u_operator: float) -> float:
        """The valve command stamped t_k, or after the step timeout closed centre.

        Step 0's operator command and pressures are sent again every ``first_step_resend_s``
        (at most a quarter of ``step_timeout_s``)
        until its answer comes: a reader that has not yet processed the writer's announcement
        drops what arrives (docs/middleware.md); the estimator and controller answer a repeated
        step by repeating their answer, without running their cores again.
        """
        t_ns = k * self.dt_ns
        self._waiting_ns = t_ns
        now = time.monotonic()
        deadline = now + self.options.step_timeout_s
        # Resent at least 4 times within the step timeout: the one link the start-up cannot
        # confirm (the controller's operator/command reader) may drop the first send.
        resend_s = min(self.options.first_step_resend_s, self.options.step_timeout_s / 4)
        resend_at = now + resend_s if k == 0 else math.inf
        while True:
            if self._valve is not None and self._valve[0] == t_ns:
                return self._valve[1]
            now = time.monotonic()
            if now >= resend_at:
                for publisher, msg in self._lockstep_inputs:
                    publisher.publish(msg)
                self.counters['first_step_resends'] += 1
                resend_at = now + resend_s
            if deadline - now <= 0 or not self.node.ok():
                break
            self.node.spin_once(min(min(deadline, resend_at) - now, 0.1))
        if self.node.ok():
            self.counters['step_timeouts'] += 1
            if not self._controller_lost:
                self.log.error(f'no valve command for t={nanoseconds_to_seconds(t_ns):.6f} s '
                               f'within {self.options.step_timeout_s} s: valve at closed centre '
                               'until the controller answers again')
                self._lost_since = time.monotonic() - self.options.step_timeout_s
                self._lost_steps = 0
            self._controller_lost = True
            self._lost_steps += 1
        return CLOSED_CENTRE

    def _await_recorder(self, k: int) -> None:
        """Stay at most recorder_window_steps ahead of the recorder's progress."""
        window = self.options.recorder_window_steps
        while self._recorder_active and self.node.ok():
            recorded_k = -1 if self._recorded_ns is None else self._recorded_ns // self.dt_ns
            if k - recorded_k <= window:
                self.counters['recorder_lead_max_steps'] = max(
                    self.counters['recorder_lead_max_steps'], k - recorded_k)
                return
            if time.monotonic() - self._recorder_seen > self.options.recorder_timeout_s:
                self.counters['recorder_timeouts'] += 1
                self._recorder_active = False
                self.log.error(f'no recorder progress for {self.options.recorder_timeout_s} s '
                               f'(recorded up to step {recorded_k}): flow control abandoned')
                return
            self.counters['recorder_waits'] += 1
            self.node.spin_once(0.05)

    def _advance(self, u_valve: float) -> None:
        self._check_valve_writers()
        if self._intrusion or self._controller_lost:
            u_valve = CLOSED_CENTRE
            self.counters['closed_centre_steps'] += 1
        self.plant.advance(u_valve, self.dt)

    def _publish_diagnostics(self, t_ns: int) -> None:
        problems = (self.counters['step_timeouts'] + self.counters['rejected_valve_commands']
                    + self.counters['recorder_timeouts'])
        if self._intrusion:
            level, message = 'ERROR', f'{self._intrusion}: valve at closed centre'
        elif self.counters['closed_centre_steps']:
            level, message = 'ERROR', 'no valve command from the controller: closed centre'
        elif problems:
            level, message = 'WARN', 'step timeouts or rejected commands'
        else:
            level, message = 'OK', 'running'
        deadlines: dict[str, Any] = {}
        if not self.options.lockstep:
            summary = self.deadlines.summary(now_s=time.monotonic())
            deadlines = {'deadline_periods': summary.periods,
                         'deadline_misses': summary.misses,
                         'deadline_miss_fraction': repr(summary.miss_fraction),
                         'deadline_unanswered': summary.unanswered,
                         'deadline_slipped_periods': summary.slipped_periods,
                         'command_latency_p50_s': repr(summary.latency_p50_s),
                         'command_latency_p99_s': repr(summary.latency_p99_s),
                         'command_latency_max_s': repr(summary.latency_max_s)}
            if summary.misses and level == 'OK':
                level, message = 'WARN', 'deadline misses'
        self.pub_diagnostics.publish(diagnostic_array(
            t_ns, name=f'{self.node.get_fully_qualified_name()}: plant',
            hardware_id=f'scenario {self.scenario.name}', level=level, message=message,
            values={'t_s': repr(nanoseconds_to_seconds(t_ns)), 'lockstep': self.options.lockstep,
                    'n_steps': self.n_steps, 'intrusion': self._intrusion, **self.counters,
                    **deadlines}))

    # -- runs --------------------------------------------------------------------------
    def _wait_for_peers(self) -> None:
        extra = 1 if self._recorder_active else 0
        # estimator_node and controller_node (whose supervision checks the readings)
        subscribers = [(self.pub_extend, 2 + extra), (self.pub_retract, 2 + extra),
                       (self.pub_operator, 2 + extra)]
        # this node's readers matched (their side: rclpy's count_publishers is the graph's)
        publishers = [(self.sub_valve, 1)]
        if self._recorder_active:
            subscribers += [(pub, 1) for pub in (self.pub_clock, self.pub_diagnostics,
                                                 *self.pub_truth)]
            publishers.append((self.sub_progress, 1))
        short = wait_for_matches(self.node, subscribers=subscribers, subscriptions=publishers,
                                 timeout_sec=self.options.match_timeout_s)
        if short:
            self.log.warning(f'starting without a full match after '
                             f'{self.options.match_timeout_s} s: {", ".join(short)}')
        self._one_writer = self.node.count_publishers('valve/command') == 1
        self._check_valve_writers()

    def run(self) -> int:
        """Run the scenario to its end; 0 at the end (or on SIGINT/SIGTERM), 1 on a plant error."""
        self._wait_for_peers()
        started = time.monotonic()
        try:
            if self.options.lockstep:
                self._run_lockstep()
            else:
                self._run_realtime()
        except FloatingPointError as exc:
            print(f'{self.node.get_name()}: error: {exc}', file=sys.stderr)
            return 1
        elapsed = time.monotonic() - started
        last_ns = max(0, self.counters["steps"] - 1) * self.dt_ns
        self._publish_diagnostics(last_ns)
        if self.counters['steps'] < self.n_steps + 1:
            self.log.info(f'interrupted after {self.counters["steps"]} steps')
            return INTRUSION_STATUS if self._intrusion else 0
        self._await_recorder(self.n_steps + self.options.recorder_window_steps)
        self.log.info(f'{self.counters["steps"]} steps in {elapsed:.3f} s '
                      f'({self.counters["steps"] / max(elapsed, 1e-9):.0f} steps/s), '
                      f'{self.counters["step_timeouts"]} step timeouts')
        if self._intrusion:
            print(f'{self.node.get_name()}: error: {self._intrusion}; the valve was held at '
                  f'closed centre for {self.counters["closed_centre_steps"]} steps',
                  file=sys.stderr)
            return INTRUSION_STATUS
        return 0

    def _run_lockstep(self) -> None:
        # A line per second of plant time, so a node run alone shows how far it is (its
        # answers come from other processes; waiting for them is otherwise silent).
        report_every = max(1, round(1.0 / self.dt))
        for k in range(self.n_steps + 1):
            if k and k % report_every == 0:
                self.log.info(f'progress: plant time {k * self.dt:.3f} of '
                              f'{self.n_steps * self.dt:.3f} s (step {k} of {self.n_steps}), '
                              f'{self.counters["step_timeouts"]} step timeouts')
            self._await_recorder(k)
            self._await_kill(k)
            if not self.node.ok():
                return
            u_operator = self._publish_step(k)
            u_valve = self._await_valve_command(k, u_operator)
            if k < self.n_steps and self.node.ok():
                self._advance(u_valve)

    def _run_realtime(self) -> None:
        """One step per control period of wall clock; callbacks run while it waits.

        A loop rather than a timer so that waiting for the recorder never spins the node from
        inside a callback (rclpy does not allow that). A period that is missed is skipped (the
        next step is due one period after it was taken), as rclpy's timers do. Each period is
        accounted from its due time; after the last step the plant waits out its period, so
        every step published is a period counted, then prints the ``deadlines:`` line.
        """
        due = time.monotonic()
        try:
            for k in range(self.n_steps + 1):
                while self.node.ok() and (remaining := due - time.monotonic()) > 0:
                    self.node.spin_once(remaining)
                self._await_recorder(k)
                if not self.node.ok():
                    return
                if k > 0:
                    self._advance(self._newest_valve_command(k - 1))
                self._publish_step(k)
                self.deadlines.start_period(k, due_s=due,
                                            published_s=max(due, self._inputs_published_s))
                due = max(due + self.dt, time.monotonic())
            while self.node.ok() and (remaining := due - time.monotonic()) > 0:
                self.node.spin_once(remaining)  # the last period's command
        finally:
            summary = self.deadlines.summary(now_s=time.monotonic())
            print(format_summary_line(summary), file=sys.stderr, flush=True)
            emit_event('deadlines', **summary.as_dict())

    def _warm_up(self) -> None:
        """One step of a throwaway plant before the node creates its publishers.

        The first ``advance`` of a process loads the compiled integrator (2.1 s of CPU in the
        profile of a 2 s run, docs/nodes.md); inside period 0 that stalled the loop and made
        the first commands seconds late. Done before any publisher exists, so that peers,
        which wait for those publishers, start serving only after it. The node's own plant is
        not touched.
        """
        Plant(self.scenario.plant_params(self.params), mass_scale=self.scenario.mass_scale,
              noise=self.scenario.noise, seed=self.scenario.seed).advance(CLOSED_CENTRE, self.dt)

    def _newest_valve_command(self, k: int) -> float:
        """Real time: the newest valve command, or closed centre if it is too old (timeout)."""
        t_ns = k * self.dt_ns
        oldest_ns = t_ns - round(self.options.step_timeout_s * _NS_PER_S)
        if self._valve is not None and self._valve[0] >= oldest_ns:
            return self._valve[1]
        self.counters['step_timeouts'] += 1
        return CLOSED_CENTRE


def _writer_of(msg: Any) -> int | None:
    """The DDS instance handle of the writer of a received sample (None if unknown)."""
    info = getattr(msg, 'sample_info', None)
    handle = getattr(info, 'publication_handle', None)
    return None if handle is None else int(handle)


def main(argv: Sequence[str] | None = None) -> int:
    """``plant_node [--ros-args ...]``: run the plant node; exit status as run_node."""
    return run_node(PlantNode, argv, node_name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
