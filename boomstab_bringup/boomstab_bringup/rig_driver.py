"""rig_driver: stands in for a machine's drivers (two pressure transducers and a joystick).

``python -m boomstab_bringup.rig_driver --ros-args -r __ns:=/boom -p source:=<bag|scenario>``.
Publishes, every ``period_s`` of wall clock, the two work-port pressures
(``work_port/{extend,retract}/pressure``, sensor_msgs/FluidPressure in Pa, sensor-data QoS as
a transducer driver publishes them) and the operator command (``operator/command``,
boomstab_msgs/ValveCommand, source OPERATOR), all three stamped with the wall-clock time the
sample is taken (system time, ROS time without sim time). The samples come from ``source``:
a recorded bag (its work-port pressures and operator commands, step by step) or a scenario
(its operator profile through the plant model with the valve following the operator: the
machine without control, computed before the first sample).

It subscribes ``valve/command`` and pairs each command with the sample of its stamp: the
latency is the wall time from the sample's stamp to the command's arrival here (the
controller's publication plus one hop back, so an upper bound on stamp-to-publication); a
period is missed when its command has not arrived within one period of its stamp. After the
last sample it waits ``answer_timeout_s`` for the last answers, then prints one JSON line
``rig: {...}`` (samples, answered, missed, latency percentiles) on stdout and exits 0.

``paced: true`` publishes the next sample only once the previous one was answered (sending it
again every ``RESEND_S`` until then, for at most ``answer_timeout_s``), still at most one per
period: every sample's answer is awaited, so the count of answers does not depend on the load
(the test of the rig case).
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from boomstab_middleware import DEFAULT_QOS, SENSOR_DATA_QOS, message_type, run_node
from boomstab_middleware.nodekit import declare_dataclass, set_stamp_ns, wait_for_matches
from boomstab_middleware.paramfile import ConfigError
from boomstab_middleware.timeutil import stamp_to_nanoseconds
from boomstab_sim.core.plant import Plant
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

__all__ = ['RigDriver', 'RigDriverOptions', 'RigSamples', 'load_samples', 'main',
           'rig_summary']

NODE_NAME = 'rig_driver'
_NS_PER_S = 1_000_000_000  # [ns/s] definition
_OPERATOR_SOURCE = 0  # boomstab_msgs/ValveCommand OPERATOR
RESEND_S = 0.05  # [s] wall, paced: an unanswered sample is sent again this often


@dataclass(frozen=True, kw_only=True)
class RigDriverOptions:
    """Parameters of rig_driver."""

    source: str = ''  # recorded bag folder or scenario YAML ('' = the paper scenario)
    period_s: float = 1e-3  # s wall between samples (seed Section 7: 1 kHz)
    duration_s: float = 0.0  # s of samples to publish; 0: all of the source
    paced: bool = False  # wait for each sample's answer before the next (the test)
    answer_timeout_s: float = 1.0  # s wall to wait for an answer (paced) / the last answers
    match_timeout_s: float = 30.0  # s wall to wait for the estimator and controller

    def __post_init__(self) -> None:
        for name in ('period_s', 'answer_timeout_s', 'match_timeout_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name}: must be finite and > 0, got {value!r}')
        if not (math.isfinite(self.duration_s) and self.duration_s >= 0):
            raise ValueError(f'duration_s: must be finite and >= 0, got {self.duration_s!r}')


_DESCRIPTIONS = {
    'source': 'recorded bag folder or scenario YAML the samples come from (empty: the paper '
              'scenario)',
    'period_s': '[s] wall clock between samples (1 kHz: 0.001)',
    'duration_s': '[s] of samples to publish (0: the whole source)',
    'paced': 'true: publish the next sample only once the previous one was answered',
    'answer_timeout_s': '[s] wall clock to wait for an answer (paced) and for the last answers',
    'match_timeout_s': '[s] wall clock to wait for the estimator and controller to match',
}


@dataclass(frozen=True)
class RigSamples:
    """What the driver publishes, one row per sample: Pa, Pa and the operator command [1]."""

    p_work_extend: np.ndarray
    p_work_retract: np.ndarray
    u_operator: np.ndarray


def load_samples(source: str, *, period_s: float, duration_s: float) -> RigSamples:
    """The samples of a recorded bag (a folder) or a scenario (a YAML file).

    Raises:
        ConfigError: The source cannot be read.
    """
    path = Path(source) if source else None
    if path is not None and path.is_dir():
        from boomstab_bringup.recording.loopbag import read_loop_bag  # noqa: PLC0415 - rosbags

        try:
            loop = read_loop_bag(path, namespace='/boom')
        except Exception as exc:  # a bag that is not one of the loop's
            raise ConfigError(str(path), 'source', f'not a readable loop bag ({exc})') from exc
        try:
            samples = RigSamples(*(np.asarray(loop.signals[name], dtype=float) for name in (
                'p_work_extend', 'p_work_retract', 'u_operator')))
        except KeyError as exc:
            raise ConfigError(str(path), 'source', f'the bag has no {exc} topic') from exc
    else:
        samples = _scenario_samples(path, period_s=period_s)
    if duration_s > 0:
        count = min(samples.u_operator.size, round(duration_s / period_s) + 1)
        samples = RigSamples(samples.p_work_extend[:count], samples.p_work_retract[:count],
                             samples.u_operator[:count])
    return samples


def _scenario_samples(path: Path | None, *, period_s: float) -> RigSamples:
    """The scenario's operator profile through the plant, valve = operator (no control)."""
    from boomstab_sim.core.params import load_plant_params  # noqa: PLC0415 - numba, on demand

    scenario = load_scenario(path if path is not None else paper_scenario_path())
    plant = Plant(scenario.plant_params(load_plant_params()), mass_scale=scenario.mass_scale,
                  noise=scenario.noise, seed=scenario.seed)
    steps = round(scenario.duration_s / period_s) + 1
    extend, retract, operator = np.empty(steps), np.empty(steps), np.empty(steps)
    for k in range(steps):
        sample = plant.sample()
        u = scenario.operator_command(k * period_s)
        extend[k], retract[k], operator[k] = sample.p_work_extend, sample.p_work_retract, u
        if k + 1 < steps:
            plant.advance(u, period_s)
    return RigSamples(extend, retract, operator)


def rig_summary(stamps_ns: Sequence[int], answers_ns: dict[int, int], *,
                period_s: float) -> dict[str, Any]:
    """Samples, answers, missed periods and latency percentiles (s) of a rig run."""
    latencies = np.array([(answers_ns[s] - s) / _NS_PER_S for s in stamps_ns if s in answers_ns])
    missed = sum(1 for s in stamps_ns
                 if s not in answers_ns or answers_ns[s] - s > period_s * _NS_PER_S)
    summary: dict[str, Any] = {'samples': len(stamps_ns), 'answered': int(latencies.size),
                               'missed': missed,
                               'missed_fraction': missed / len(stamps_ns) if stamps_ns else 0.0}
    for name, q in (('p50', 50), ('p99', 99), ('max', 100)):
        summary[f'latency_{name}_s'] = float(np.percentile(latencies, q)) if latencies.size \
            else None
    return summary


class RigDriver:
    """The driver stand-in: samples out at a fixed wall-clock rate, valve commands counted."""

    def __init__(self, node: Any) -> None:
        self.node = node
        self.options = declare_dataclass(node, RigDriverOptions, descriptions=_DESCRIPTIONS)
        self.samples = load_samples(self.options.source, period_s=self.options.period_s,
                                    duration_s=self.options.duration_s)
        self.fluid_pressure = message_type('sensor_msgs/msg/FluidPressure')
        self.valve_command = message_type('boomstab_msgs/msg/ValveCommand')
        self.pub_extend = node.create_publisher(self.fluid_pressure, 'work_port/extend/pressure',
                                                SENSOR_DATA_QOS)
        self.pub_retract = node.create_publisher(
            self.fluid_pressure, 'work_port/retract/pressure', SENSOR_DATA_QOS)
        self.pub_operator = node.create_publisher(self.valve_command, 'operator/command',
                                                  DEFAULT_QOS)
        self.answers_ns: dict[int, int] = {}  # sample stamp -> arrival of its valve command
        self.sub_valve = node.create_subscription(self.valve_command, 'valve/command',
                                                  self._on_valve_command, DEFAULT_QOS)

    def _on_valve_command(self, msg: Any) -> None:
        self.answers_ns.setdefault(stamp_to_nanoseconds(msg.header.stamp), time.time_ns())

    def _publish(self, k: int, stamp_ns: int) -> None:
        for publisher, value in ((self.pub_extend, self.samples.p_work_extend[k]),
                                 (self.pub_retract, self.samples.p_work_retract[k])):
            msg = self.fluid_pressure()
            set_stamp_ns(msg.header.stamp, stamp_ns)
            msg.fluid_pressure = float(value)
            publisher.publish(msg)
        command = self.valve_command()
        set_stamp_ns(command.header.stamp, stamp_ns)
        command.command = float(self.samples.u_operator[k])
        command.source = _OPERATOR_SOURCE
        self.pub_operator.publish(command)

    def run(self) -> int:
        """Wait for the nodes, publish every sample on time, wait for the last answers."""
        short = wait_for_matches(
            self.node, subscribers=[(self.pub_extend, 2), (self.pub_retract, 2),
                                    (self.pub_operator, 2)],
            subscriptions=[(self.sub_valve, 1)], timeout_sec=self.options.match_timeout_s)
        if short:
            self.node.get_logger().warning(f'starting without a full match: {", ".join(short)}')
        period_ns = round(self.options.period_s * _NS_PER_S)
        stamps: list[int] = []
        due = time.monotonic_ns()
        for k in range(self.samples.u_operator.size):
            while self.node.ok() and (wait := due - time.monotonic_ns()) > 0:
                self.node.spin_once(wait / _NS_PER_S)
            if not self.node.ok():
                break
            stamp_ns = time.time_ns()
            self._publish(k, stamp_ns)
            stamps.append(stamp_ns)
            due += period_ns
            if self.options.paced:
                self._await(lambda s=stamp_ns: s in self.answers_ns,
                            resend=lambda k=k, s=stamp_ns: self._publish(k, s))
                due = max(due, time.monotonic_ns())
            elif due < time.monotonic_ns() - period_ns:  # a skipped period: next one on time
                due = time.monotonic_ns()
        self._await(lambda: all(s in self.answers_ns for s in stamps))
        summary = rig_summary(stamps, self.answers_ns, period_s=self.options.period_s)
        print(f'rig: {json.dumps(summary)}', flush=True)
        return 0

    def _await(self, done: Any, *, resend: Any = None) -> None:
        """Spin until ``done()`` or ``answer_timeout_s``; ``resend()`` every ``RESEND_S``.

        Paced, a sample is sent again until answered: a reader that has not yet processed the
        driver's announcement drops what arrives (the first samples of a run), and the same
        stamp sent again is new to it.
        """
        now = time.monotonic()
        deadline = now + self.options.answer_timeout_s
        resend_at = now + RESEND_S
        while self.node.ok() and not done() and (now := time.monotonic()) < deadline:
            if resend is not None and now >= resend_at:
                resend()
                resend_at = now + RESEND_S
            self.node.spin_once(0.001)


def main(argv: Sequence[str] | None = None) -> int:
    """``rig_driver [--ros-args ...]``: run the driver stand-in; exit status as run_node."""
    return run_node(RigDriver, argv, node_name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
