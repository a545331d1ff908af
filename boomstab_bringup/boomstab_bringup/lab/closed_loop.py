"""In-process closed loop: plant -> estimator -> controller -> plant, chained directly.

No middleware: the cores are called in the same order the nodes call them in lockstep, so the
DDS path must reproduce these numbers. At each control instant t_k the plant is sampled, the
estimator sees the measured work-port pressures and the commands, the controller turns the
operator command into the valve command u_k, and the plant integrates [t_k, t_k+1] holding u_k.
With no controller the valve command is the operator command.
"""

from __future__ import annotations

import dataclasses
import json
import math
import operator
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from boomstab_sim.core.metrics import EventMetric, command_events, event_metrics
from boomstab_sim.core.params import PlantParams
from boomstab_sim.core.plant import Plant, PlantSample
from boomstab_sim.core.scenario import Scenario, control_times

__all__ = [
    'ControllerLike', 'EstimatorLike', 'RunRecord', 'run_closed_loop', 'run_event_metrics',
    'summary_metrics', 'write_metrics',
]

Array = npt.NDArray[np.float64]

_SAMPLE_FIELDS = tuple(f.name for f in dataclasses.fields(PlantSample) if f.name != 't')


class EstimatorLike(Protocol):
    """What the loop needs of an estimator (``boomstab_estimator.core.Estimator``)."""

    def update(self, t: float, p_work_extend: float, p_work_retract: float,
               u_operator: float, u_valve: float) -> Any:
        """Return an estimate (a dataclass with ``x_error_norm``, ``dx_error_norm``, ...)."""
        ...

    def reset(self) -> None:
        """Forget all history."""
        ...


class ControllerLike(Protocol):
    """What the loop needs of a controller (``boomstab_controller.core.Controller``)."""

    def update(self, t: float, u_operator: float, estimate: Any) -> Any:
        """Return an output dataclass with at least ``u_valve`` in [-1, 1]."""
        ...


@dataclass(frozen=True, kw_only=True)
class RunRecord:
    """Every signal of one run, sampled at the control instants t_k (SI units).

    ``signals`` holds the plant's :class:`PlantSample` fields plus ``u_operator`` and
    ``u_valve``; ``estimator`` and ``controller`` hold every numeric field of their outputs
    (empty when absent).
    """

    scenario: Scenario
    plant_params: PlantParams
    dt: float
    t: Array
    signals: dict[str, Array]
    estimator: dict[str, Array] = field(default_factory=dict)
    controller: dict[str, Array] = field(default_factory=dict)

    def __getitem__(self, name: str) -> Array:
        """A signal by name, searching plant, estimator then controller records."""
        for table in (self.signals, self.estimator, self.controller):
            if name in table:
                return table[name]
        raise KeyError(name)


class _Rows:
    """Every output of one core: its dataclass fields' names and values, one row per step.

    :meth:`table` gives what a per-step ``{name: float(value)}`` of the numeric fields would
    stack to: the columns numeric in the first output, ``float`` of each value, NaN where a
    later output has no such field, a non-numeric value there, or is not a dataclass.
    """

    def __init__(self) -> None:
        self._type: type | None = None
        self._names: tuple[str, ...] | None = None
        self._read: Callable[[Any], tuple[Any, ...]] = tuple
        self._rows: list[tuple[tuple[str, ...], tuple[Any, ...]] | None] = []

    def append(self, value: Any) -> None:
        if type(value) is not self._type:
            self._switch(value)
        names = self._names
        self._rows.append(None if names is None else (names, self._read(value)))

    def _switch(self, value: Any) -> None:
        self._type = type(value)
        if not dataclasses.is_dataclass(value) or isinstance(value, type):
            self._names = None
            return
        names = self._names = tuple(f.name for f in dataclasses.fields(value))
        getter = operator.attrgetter(*names)
        self._read = (lambda v: (getter(v),)) if len(names) == 1 else getter

    def table(self) -> dict[str, Array]:
        rows = self._rows
        if not rows or rows[0] is None:
            return {}
        names, values = rows[0]
        return {name: np.array([_as_float(row, names, i, name) for row in rows])
                for i, name in enumerate(names) if isinstance(values[i], (bool, int, float))}


def _as_float(row: tuple[tuple[str, ...], tuple[Any, ...]] | None, first_names: tuple[str, ...],
              index: int, name: str) -> float:
    if row is None:
        return math.nan
    names, values = row
    if names is not first_names:
        if name not in names:
            return math.nan
        index = names.index(name)
    data = values[index]
    return float(data) if isinstance(data, (bool, int, float)) else math.nan


def run_closed_loop(
    scenario: Scenario,
    *,
    plant_params: PlantParams,
    estimator: EstimatorLike | None = None,
    controller: ControllerLike | None = None,
    dt: float = 1e-3,
) -> RunRecord:
    """Run one scenario in this process and record every signal.

    Args:
        scenario: The experiment; its plant overrides are applied to ``plant_params``.
        plant_params: The plant's parameters (e.g. from ``load_plant_params()``).
        estimator: Optional estimator core; fed the measured work-port pressures.
        controller: Optional controller core; without one, u_valve = u_operator.
        dt: Control period (s).

    Raises:
        ValueError: dt not positive, or a controller output outside [-1, 1] or non-finite.
    """
    if not math.isfinite(dt) or dt <= 0:
        raise ValueError(f'dt: must be finite and > 0, got {dt!r}')
    params = scenario.plant_params(plant_params)
    plant = Plant(params, mass_scale=scenario.mass_scale, noise=scenario.noise,
                  seed=scenario.seed)
    n_steps = round(scenario.duration_s / dt)
    t: Array = control_times(scenario.duration_s, dt)  # the lockstep stamps' grid
    # Per step: the sample's fields and the two commands; stacked into arrays at the end.
    read_sample = operator.attrgetter(*_SAMPLE_FIELDS)
    rows: list[tuple[float, ...]] = []
    commands: list[tuple[float, float]] = []
    est_rows = _Rows()
    ctl_rows = _Rows()
    if estimator is not None:
        estimator.reset()
    u_valve = 0.0
    for k, t_k in enumerate(t.tolist()):
        sample = plant.sample()
        u_operator = scenario.operator_command(t_k)
        estimate = None
        if estimator is not None:
            estimate = estimator.update(t_k, sample.p_work_extend, sample.p_work_retract,
                                        u_operator, u_valve)
            est_rows.append(estimate)
        if controller is not None:
            output = controller.update(t_k, u_operator, estimate)
            ctl_rows.append(output)
            u_valve = float(output.u_valve)
            if not math.isfinite(u_valve) or abs(u_valve) > 1.0 + 1e-12:
                raise ValueError(f'u_valve: controller returned {u_valve!r} at t={t_k:.3f} s')
        else:
            u_valve = u_operator
        rows.append(read_sample(sample))
        commands.append((u_operator, u_valve))
        if k < n_steps:
            plant.advance(u_valve, dt)
    sample_columns = np.array(rows, dtype=np.float64).reshape(len(rows), len(_SAMPLE_FIELDS))
    command_columns = np.array(commands, dtype=np.float64).reshape(len(commands), 2)
    signals = {name: np.ascontiguousarray(sample_columns[:, i])
               for i, name in enumerate(_SAMPLE_FIELDS)}
    signals['u_operator'] = np.ascontiguousarray(command_columns[:, 0])
    signals['u_valve'] = np.ascontiguousarray(command_columns[:, 1])
    return RunRecord(scenario=scenario, plant_params=params, dt=dt, t=t, signals=signals,
                     estimator=est_rows.table(), controller=ctl_rows.table())


def run_event_metrics(record: RunRecord) -> list[EventMetric]:
    """Table 6 metrics of a run: P1 (gauge) after each change of the operator command."""
    scenario = record.scenario
    events = command_events([step.t for step in scenario.command],
                            [step.u for step in scenario.command])
    p_atm = record.plant_params.atmospheric_pressure_abs_pa
    return event_metrics(record.t, record['p_chamber_piston'] - p_atm, events,
                         signal_name='p_chamber_piston', end_time_s=float(record.t[-1]))


def summary_metrics(record: RunRecord, *, controller: str) -> dict[str, Any]:
    """The metrics.json content of a run, as a dict that later code may extend.

    Fields: scenario, controller, events [{name, t_s, signal, overshoot_pct,
    settling_time_s, p_final_pa, p_before_pa, overshoot_step_pct, overshoot_level_pct}]
    (``overshoot_pct`` is the Table 6 reading of ``core.metrics``; the step-relative and the
    level readings are extras), final_position_m, max_abs_valve_command, min/max position,
    min chamber pressure.
    """
    events = run_event_metrics(record)
    return {
        'scenario': record.scenario.name,
        'controller': controller,
        'events': [{'name': e.name, 't_s': e.t_s, 'signal': e.signal,
                    'overshoot_pct': e.overshoot_pct, 'settling_time_s': e.settling_time_s,
                    'p_final_pa': e.p_final_pa, 'p_before_pa': e.p_before_pa,
                    'overshoot_step_pct': e.overshoot_step_pct,
                    'overshoot_level_pct': e.overshoot_level_pct} for e in events],
        'final_position_m': float(record['position'][-1]),
        'max_abs_valve_command': float(np.max(np.abs(record['u_valve']))),
        'min_position_m': float(np.min(record['position'])),
        'max_position_m': float(np.max(record['position'])),
        'min_chamber_pressure_abs_pa': float(min(np.min(record['p_chamber_piston']),
                                                 np.min(record['p_chamber_rod']))),
    }


def write_metrics(path: str | Path, metrics: dict[str, Any]) -> Path:
    """Write a metrics dict as indented JSON (non-finite numbers as null)."""
    def clean(value: Any) -> Any:
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        return value

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(clean(metrics), indent=2) + '\n', encoding='utf-8')
    return out
