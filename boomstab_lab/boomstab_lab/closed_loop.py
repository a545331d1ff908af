"""In-process closed loop: plant -> estimator -> controller -> plant, chained directly.

No middleware: the cores are called in the same order the nodes call them in lockstep
(:class:`~boomstab_lab.stepper.LoopStepper`), so the DDS path must reproduce these numbers.
At each control instant t_k the plant is sampled, the estimator sees the measured work-port
pressures and the commands, the controller turns the operator command into the valve command
u_k, and the plant integrates [t_k, t_k+1] holding u_k.
With no controller the valve command is the operator command.
"""

from __future__ import annotations

import dataclasses
import math
import operator
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from boomstab_lab.stepper import LoopStepper
from boomstab_sim.core.params import PlantParams
from boomstab_sim.core.plant import Plant, PlantSample
from boomstab_sim.core.run_record import RunRecord
from boomstab_sim.core.scenario import Scenario, control_times

__all__ = ['ControllerLike', 'EstimatorLike', 'run_closed_loop']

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
    params = scenario.plant_params(plant_params)
    plant = Plant(params, mass_scale=scenario.mass_scale, noise=scenario.noise,
                  seed=scenario.seed)
    stepper = LoopStepper(plant, dt=dt, estimator=estimator, controller=controller)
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
    for k, t_k in enumerate(t.tolist()):
        u_operator = scenario.operator_command(t_k)
        result = stepper.step(u_operator, advance=k < n_steps)
        if estimator is not None:
            est_rows.append(result.estimate)
        if controller is not None:
            ctl_rows.append(result.output)
        rows.append(read_sample(result.sample))
        commands.append((u_operator, result.u_valve))
    sample_columns = np.array(rows, dtype=np.float64).reshape(len(rows), len(_SAMPLE_FIELDS))
    command_columns = np.array(commands, dtype=np.float64).reshape(len(commands), 2)
    signals = {name: np.ascontiguousarray(sample_columns[:, i])
               for i, name in enumerate(_SAMPLE_FIELDS)}
    signals['u_operator'] = np.ascontiguousarray(command_columns[:, 0])
    signals['u_valve'] = np.ascontiguousarray(command_columns[:, 1])
    return RunRecord(scenario=scenario, plant_params=params, dt=dt, t=t, signals=signals,
                     estimator=est_rows.table(), controller=ctl_rows.table())
