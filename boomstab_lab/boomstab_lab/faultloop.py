"""The in-process lockstep chain with a scenario's faults, ordered exactly as the nodes are.

Step k at t_k = k dt_ns / 1e9 (the stamp time), on :class:`~boomstab_lab.stepper.LoopStepper`:

1. the plant is sampled; the scenario's sensor faults turn the true transducer readings into
   what is published (``None``: a dropout, nothing published);
2. the estimator, unless killed or missing a pressure of step k (it then skips the step, as
   estimator_node's stamp join does), updates with both readings, the operator command of t_k
   and the valve command of step k-1;
3. the middleware faults on ``estimate`` decide which estimates reach the controller during
   step k; the controller's input is the newest delivered (by stamp);
4. the supervised controller (unless killed) answers; a killed controller leaves the plant
   without a command, and the plant's valve goes to closed centre (u = 0), as plant_node does;
5. the plant integrates [t_k, t_k+1] with that command.

:func:`fault_case_metrics` runs one scenario with ``off`` and ``fuzzy_pd`` and compares the
Table 6 events, the measure of "no worse than the machine without the stabiliser".
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from boomstab_controller.core import (
    Controller,
    ControllerInput,
    ControllerParams,
    load_controller_params,
)
from boomstab_controller.core.supervision import SupervisedController, SupervisionParams
from boomstab_estimator.core import Estimator, EstimatorParams, load_estimator_params
from boomstab_lab.stepper import LoopStepper, Readings
from boomstab_sim.core.faults import MessageFaults, SensorFaults, kill_steps
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.plant import Plant, PlantSample
from boomstab_sim.core.run_record import RunRecord, run_event_metrics
from boomstab_sim.core.scenario import Scenario, control_times, load_scenario

__all__ = ['FaultRun', 'fault_case_metrics', 'run_faulty_chain', 'shipped_cores']

_SAMPLE_FIELDS = ('p_work_extend', 'p_work_retract', 'p_work_extend_true', 'p_work_retract_true',
                  'p_chamber_piston', 'p_chamber_rod', 'position', 'velocity', 'spool_position',
                  'p_pump')


@dataclass(frozen=True, kw_only=True)
class FaultRun:
    """One run: the record (for the Table 6 metrics) and what the supervision saw."""

    record: RunRecord
    fallback: np.ndarray  # bool per step: the valve got the conventional command
    reasons: list[str]  # per step: fallback reason ('' while controlling)
    u_valve: np.ndarray
    closed_centre: np.ndarray  # bool per step: no controller, valve at closed centre
    published: np.ndarray  # (n, 2) readings as published (NaN where dropped)


def shipped_cores() -> tuple[PlantParams, EstimatorParams, ControllerParams]:
    """The shipped parameter files' plant, estimator and controller (the machine as it runs)."""
    return load_plant_params(), load_estimator_params(), load_controller_params()


class _FaultStepper(LoopStepper):
    """The stepper with a scenario's sensor and message faults, kills and supervision."""

    def __init__(self, plant: Plant, *, dt: float, estimator: Estimator,
                 supervised: SupervisedController, scenario: Scenario) -> None:
        super().__init__(plant, dt=dt, estimator=estimator)
        self.supervised = supervised
        self.sensors = SensorFaults(scenario.faults, dt)
        self.messages = MessageFaults(scenario.faults, dt, topic='estimate')
        self.kills = kill_steps(scenario.faults, dt)
        self.dead: set[str] = set()
        self.newest: Any = None  # the newest estimate delivered (by stamp)

    def readings(self, k: int, sample: PlantSample) -> Readings:
        self.dead.update(self.kills.get(k, ()))
        readings = self.sensors.apply(k, sample.p_work_extend, sample.p_work_retract)
        return readings[0], readings[1]

    def estimate(self, k: int, t: float, readings: Readings, u_operator: float) -> Any:
        p_we, p_wr = readings
        estimator = self.estimator
        if estimator is None or 'estimator_node' in self.dead or p_we is None or p_wr is None:
            return None
        return estimator.update(t, float(p_we), float(p_wr), u_operator, self.u_valve)

    def control(self, k: int, t: float, u_operator: float, estimate: Any,
                readings: Readings) -> tuple[float, Any]:
        for _, delivered in self.messages.deliver(k, estimate):
            if self.newest is None or delivered.t > self.newest.t:
                self.newest = delivered
        if 'controller_node' in self.dead:
            return 0.0, None  # no command: the valve goes to closed centre
        newest = self.newest
        output = self.supervised.update(
            t, u_operator, None if newest is None else ControllerInput.from_estimate(newest),
            rejected_samples=None if newest is None else int(newest.rejected_samples),
            pressures=readings)
        return float(output.u_valve), output


def run_faulty_chain(scenario: Scenario, *, mode: str, dt: float = 1e-3,
                     supervision: SupervisionParams | None = None,
                     cores: tuple[PlantParams, EstimatorParams, ControllerParams] | None = None,
                     ) -> FaultRun:
    """Run a scenario with its faults through the shipped cores in lockstep order."""
    plant_params, estimator_params, controller_params = cores or shipped_cores()
    params = scenario.plant_params(plant_params)
    plant = Plant(params, mass_scale=scenario.mass_scale, noise=scenario.noise,
                  seed=scenario.seed)
    supervised = SupervisedController(Controller(replace(controller_params, mode=mode)),
                                      supervision or SupervisionParams(control_period_s=dt))
    stepper = _FaultStepper(plant, dt=dt, estimator=Estimator(estimator_params),
                            supervised=supervised, scenario=scenario)
    n_steps = round(scenario.duration_s / dt)
    t = control_times(scenario.duration_s, dt)
    signals = {name: np.empty(n_steps + 1) for name in (*_SAMPLE_FIELDS, 'u_operator', 'u_valve')}
    fallback = np.zeros(n_steps + 1, dtype=bool)
    closed = np.zeros(n_steps + 1, dtype=bool)
    published = np.full((n_steps + 1, 2), math.nan)
    reasons: list[str] = []
    for k in range(n_steps + 1):
        result = stepper.step(scenario.operator_command(stepper.t), advance=k < n_steps)
        published[k] = [math.nan if r is None else r for r in result.readings]
        output = result.output
        if output is None:  # controller killed
            closed[k] = True
            fallback[k] = True
            reasons.append('no_controller')
        else:
            fallback[k] = output.fallback
            reasons.append(output.fallback_reason if output.fallback else '')
        for name in _SAMPLE_FIELDS:
            signals[name][k] = getattr(result.sample, name)
        signals['u_operator'][k] = result.u_operator
        signals['u_valve'][k] = result.u_valve
    record = RunRecord(scenario=scenario, plant_params=params, dt=dt, t=t, signals=signals)
    return FaultRun(record=record, fallback=fallback, reasons=reasons, u_valve=signals['u_valve'],
                    closed_centre=closed, published=published)


def healthy_runs(paths: Iterable[Path], *, supervision: SupervisionParams,
                 modes: tuple[str, ...] = ('off', 'fuzzy_pd'),
                 ) -> Iterator[tuple[Path, Scenario, str, FaultRun]]:
    """Each scenario file run in each mode through the shipped cores (the measuring scripts).

    Yields:
        ``(path, scenario, mode, run)`` per scenario and mode, in that order.
    """
    cores = shipped_cores()
    for path in paths:
        scenario = load_scenario(path)
        for mode in modes:
            yield path, scenario, mode, run_faulty_chain(scenario, mode=mode,
                                                         supervision=supervision, cores=cores)


def detection_time_s(run: FaultRun, *, start_s: float, dt: float = 1e-3) -> float:
    """Seconds from ``start_s`` to the first fallback step at or after it (NaN if none)."""
    start = round(start_s / dt)
    hits = np.flatnonzero(run.fallback[start:])
    return float(hits[0] * dt) if hits.size else math.nan


def rest_test_start_s(run: FaultRun, *, start_s: float, dt: float = 1e-3) -> float:
    """First time at or after ``start_s`` at which the supervision's rest test is armed.

    That is the step after the valve command has stayed within ``rest_valve_max`` for
    ``rest_settle_s`` (the shipped :class:`SupervisionParams`); NaN if it never is.
    """
    params = SupervisionParams(control_period_s=dt)
    closed = np.abs(run.u_valve) <= params.rest_valve_max
    needed = params.steps(params.rest_settle_s) + 1
    run_length = 0
    for k in range(len(closed)):
        run_length = run_length + 1 if closed[k] else 0
        if run_length > needed and k * dt >= start_s:
            return float(k * dt)
    return math.nan


def fault_case_metrics(scenario: Scenario, *, dt: float = 1e-3,
                       off_run: FaultRun | None = None) -> dict[str, Any]:
    """Table 6 events of ``off`` and ``fuzzy_pd`` on one faulty scenario, and the worst ratio.

    ``worst_overshoot_ratio`` and ``worst_settling_ratio``: max over the events of
    fuzzy_pd / off (the target is <= 1.05: no event more than 5 % worse than no control).
    ``off_run``: the ``off`` run to compare with, if already made (``off`` ignores the
    estimator, so sensor and middleware faults do not change it; a test holds that).
    ``fuzzy_run``: the fuzzy PD :class:`FaultRun` itself (for checks on what it saw).
    """
    cores = shipped_cores()
    runs = {'off': off_run or run_faulty_chain(scenario, mode='off', dt=dt, cores=cores),
            'fuzzy_pd': run_faulty_chain(scenario, mode='fuzzy_pd', dt=dt, cores=cores)}
    events = {mode: run_event_metrics(run.record) for mode, run in runs.items()}
    rows: list[dict[str, Any]] = []
    for off, fuzzy in zip(events['off'], events['fuzzy_pd'], strict=True):
        rows.append({'name': off.name, 't_s': off.t_s,
                     'overshoot_pct': {'off': off.overshoot_pct, 'fuzzy_pd': fuzzy.overshoot_pct},
                     'settling_time_s': {'off': off.settling_time_s,
                                         'fuzzy_pd': fuzzy.settling_time_s}})
    faults = [f for f in scenario.faults if f.kind != 'kill'] or list(scenario.faults)
    start_s = min((f.t for f in faults), default=0.0)
    fuzzy_run = runs['fuzzy_pd']
    start = round(start_s / dt)
    reasons = sorted({r for r in fuzzy_run.reasons[start:] if r})
    return {
        'scenario': scenario.name,
        'events': rows,
        'worst_overshoot_ratio': max(r['overshoot_pct']['fuzzy_pd'] / r['overshoot_pct']['off']
                                     for r in rows),
        'worst_settling_ratio': max(r['settling_time_s']['fuzzy_pd']
                                    / r['settling_time_s']['off'] for r in rows),
        'max_abs_valve_command': float(np.max(np.abs(fuzzy_run.u_valve))),
        'detection_time_s': detection_time_s(fuzzy_run, start_s=start_s, dt=dt),
        'rest_test_start_s': rest_test_start_s(fuzzy_run, start_s=start_s, dt=dt),
        'fallback_steps': int(fuzzy_run.fallback[start:].sum()),
        'reasons': reasons,
        'final_position_m': {m: float(r.record['position'][-1]) for m, r in runs.items()},
        'fuzzy_run': fuzzy_run,
    }
