"""The estimator on machines it was not copied from: draws, accuracy, sensitivity, drift.

In-process runs of the plant (no middleware) for issue 11's measurements, used by
``boomstab estimator-study`` and by the tests:

* :func:`plant_draw`: a plant from the spread of a machine's constants (bulk modulus +-15 %,
  valve flow +-5 %, line resistances x0.5-2, friction x0.5-2, load 0.5-1.5), seeded;
* :func:`commissioning_data`: a run as :class:`CommissioningData` (what ``boomstab identify``
  reads from a bag), with the lockstep valve command the estimator sees;
* :func:`accuracy_table`: the estimator's accuracy block and targets per scenario;
* :func:`sensitivity_table`: RMSE against each constant's mismatch;
* :class:`Operator` / :func:`drift_run`: a seeded 10-minute operator-like sequence (the operator
  watches the boom) and the position error along it.
"""

from __future__ import annotations

import dataclasses
import math
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from boomstab_estimator.core import Estimator, EstimatorParams
from boomstab_estimator.core.accuracy import estimator_accuracy, targets_met
from boomstab_estimator.core.identify import CommissioningData, run_estimator
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.stepper import LoopStepper
from boomstab_sim.core.params import NoiseParams, PlantParams
from boomstab_sim.core.plant import Plant
from boomstab_sim.core.run_record import RunRecord
from boomstab_sim.core.scenario import Scenario, control_times

__all__ = [
    'TRANSDUCER_NOISE',
    'Operator',
    'PlantDraw',
    'accuracy_row',
    'commissioning_data',
    'drift_run',
    'plant_draw',
    'run_scenario',
    'sensitivity_table',
]

Array = npt.NDArray[np.float64]

# Work-port transducer noise: 0.25 % of a 250 bar range as one standard deviation (a typical
# industrial transducer's accuracy class, e.g. 0.25 % FS; issue 11).
TRANSDUCER_NOISE = NoiseParams(pressure_std_pa=0.0025 * 250e5)


@dataclass(frozen=True, kw_only=True)
class PlantDraw:
    """One machine from the spread: factors on the nominal plant and its load."""

    seed: int
    bulk_modulus: float
    valve_flow: float
    line_resistance_extend: float
    line_resistance_retract: float
    friction: float
    mass_scale: float

    def plant(self, base: PlantParams) -> PlantParams:
        """``base`` scaled by the draw's factors (the load goes into the scenario)."""
        changes: dict[str, Any] = {
            'bulk_modulus_pa': base.bulk_modulus_pa * self.bulk_modulus,
            'valve_max_flow_m3s': base.valve_max_flow_m3s * self.valve_flow,
            'line_resistance_extend_pa_s_m3':
                base.line_resistance_extend_pa_s_m3 * self.line_resistance_extend,
            'line_resistance_retract_pa_s_m3':
                base.line_resistance_retract_pa_s_m3 * self.line_resistance_retract,
            'coulomb_friction_n': base.coulomb_friction_n * self.friction,
            'static_friction_n': base.static_friction_n * self.friction,
            'viscous_friction_n_s_m': base.viscous_friction_n_s_m * self.friction,
        }
        return dataclasses.replace(base, **changes)


def plant_draw(seed: int) -> PlantDraw:
    """A seeded draw: uniform in the ranges, log-uniform for the factor-of-two ones."""
    rng = random.Random(seed)

    def log_uniform(low: float, high: float) -> float:
        return math.exp(rng.uniform(math.log(low), math.log(high)))

    return PlantDraw(seed=seed, bulk_modulus=rng.uniform(0.85, 1.15),
                     valve_flow=rng.uniform(0.95, 1.05),
                     line_resistance_extend=log_uniform(0.5, 2.0),
                     line_resistance_retract=log_uniform(0.5, 2.0),
                     friction=log_uniform(0.5, 2.0), mass_scale=rng.uniform(0.5, 1.5))


def run_scenario(scenario: Scenario, plant: PlantParams, *, mass_scale: float | None = None,
                 noise: NoiseParams | None = None, seed: int = 0) -> RunRecord:
    """The uncontrolled plant (valve command = operator command) over a scenario."""
    changes: dict[str, Any] = {'noise': noise, 'seed': seed}
    if mass_scale is not None:
        changes['mass_scale'] = scenario.mass_scale * mass_scale
    return run_closed_loop(dataclasses.replace(scenario, **changes), plant_params=plant)


def commissioning_data(record: RunRecord, name: str) -> CommissioningData:
    """A run as the estimator sees it (valve command of the previous step), with the truth."""
    signals = record.signals
    u_valve = np.concatenate(([0.0], signals['u_valve'][:-1]))
    return CommissioningData(
        name=name, t=np.asarray(record.t, dtype=np.float64),
        p_work_extend=signals['p_work_extend'], p_work_retract=signals['p_work_retract'],
        u_operator=signals['u_operator'], u_valve=u_valve,
        p_chamber_piston=signals['p_chamber_piston'], p_chamber_rod=signals['p_chamber_rod'],
        position=signals['position'])


def accuracy_row(params: EstimatorParams, data: CommissioningData) -> dict[str, Any]:
    """The estimator block, the pressure limit and the targets met, for one run."""
    estimate = run_estimator(params, data)
    block = estimator_accuracy(
        p_chamber_piston_estimate=estimate['p_chamber_piston'],
        p_chamber_piston_true=data.p_chamber_piston,
        p_chamber_rod_estimate=estimate['p_chamber_rod'], p_chamber_rod_true=data.p_chamber_rod,
        position_estimate=estimate['x_hat'], position_true=data.position)
    met = targets_met(block, p_chamber_max_pa=data.p_chamber_max)
    return {**block, 'p_chamber_max_abs_pa': data.p_chamber_max,
            'pressure_limit_pa': 0.05 * data.p_chamber_max, 'targets_met': met,
            'all_met': all(met.values())}


def sensitivity_table(params: EstimatorParams, data: CommissioningData,
                      factors: Mapping[str, Sequence[float]]) -> list[dict[str, Any]]:
    """RMSE of P1, P2 and x with one constant scaled at a time (the plant unchanged).

    Args:
        params: The estimator's (matched or identified) constants.
        data: The run to score on.
        factors: constant -> factors to try (e.g. 0.97, 1.03, 0.9, 1.1, the spread).
    """
    rows = [{'name': 'none', 'factor': 1.0, **accuracy_row(params, data)}]
    for name, values in factors.items():
        for factor in values:
            changed = dataclasses.replace(params, **{name: getattr(params, name) * factor})
            rows.append({'name': name, 'factor': factor, **accuracy_row(changed, data)})
    return rows


class Operator:
    """A seeded operator who watches the boom: a random mix of speeds, stops and directions.

    Each move picks a target inside the stroke (``margin_m`` off the stops) and a command level
    from {0.25, 0.5, 0.75, 1.0}, holds it until the boom (the true position: the operator sees
    it) passes the target, then stops for 0.5-3 s. With ``end_stop_share`` > 0 that share of
    the moves goes to an end stop instead (the farther one, as an operator folds the boom in or
    lifts it all the way): the command is held until the boom is within 1 mm of the stop and
    0.3-1 s longer against it.
    """

    def __init__(self, *, seed: int, stroke_m: float, margin_m: float = 0.03,
                 end_stop_share: float = 0.0) -> None:
        if not 0.0 <= end_stop_share <= 1.0:
            raise ValueError(f'end_stop_share: must lie in [0, 1], got {end_stop_share!r}')
        self._rng = random.Random(seed)
        self._stroke = stroke_m
        self._margin = margin_m
        self._end_stop_share = end_stop_share
        self._command = 0.0
        self._target = 0.0
        self._to_end_stop = False
        self._press_until: float | None = None
        self._until = self._rng.uniform(0.5, 2.0)
        self.moves = 0
        self.end_stop_moves = 0

    def command(self, t: float, x: float) -> float:
        """The operator's command at ``t`` with the boom at ``x``."""
        if self._command != 0.0:
            if self._to_end_stop:
                self._press(t, x)
            elif (self._command > 0.0) == (x >= self._target):
                self._stop(t)
        elif t >= self._until:
            self._to_end_stop = (self._end_stop_share > 0.0
                                 and self._rng.random() < self._end_stop_share)
            if self._to_end_stop:
                self._target = self._stroke if x < 0.5 * self._stroke else 0.0
                self._press_until = None
            else:
                self._target = self._rng.uniform(self._margin, self._stroke - self._margin)
            level = self._rng.choice((0.25, 0.5, 0.75, 1.0))
            if abs(self._target - x) > 0.005:
                self._command = level if self._target > x else -level
                self.moves += 1
                self.end_stop_moves += self._to_end_stop
        return self._command

    def _press(self, t: float, x: float) -> None:
        if self._press_until is None:
            if abs(self._target - x) <= 1e-3:
                self._press_until = t + self._rng.uniform(0.3, 1.0)
        elif t >= self._press_until:
            self._stop(t)

    def _stop(self, t: float) -> None:
        self._command = 0.0
        self._to_end_stop = False
        self._until = t + self._rng.uniform(0.5, 3.0)


def drift_run(params: EstimatorParams, plant: PlantParams, *, seed: int = 7,
              duration_s: float = 600.0, noise: NoiseParams | None = TRANSDUCER_NOISE,
              dt: float = 1e-3, end_stop_share: float = 0.0) -> dict[str, Any]:
    """The position error along a seeded operator-like sequence of ``duration_s``.

    The uncontrolled plant (valve command = operator command) and the estimator on the lab's
    stepper (:class:`~boomstab_lab.stepper.LoopStepper`, the lockstep order and time base);
    ``end_stop_share`` of the operator's moves go to an end stop (:class:`Operator`).

    Returns:
        ``t``, ``x_true``, ``x_hat`` (m), the errors at the end of every stop (``stop_t``,
        ``stop_error``), the least-squares drift rate of those errors (m/s), ``moves``,
        ``end_stop_moves`` and how often the estimator re-referenced on an end stop.
    """
    estimator = Estimator(params)
    operator = Operator(seed=seed, stroke_m=plant.stroke_m, end_stop_share=end_stop_share)
    stepper = LoopStepper(Plant(plant, noise=noise, seed=seed), dt=dt, estimator=estimator,
                          operator=lambda t, sample: operator.command(t, sample.position))
    n = round(duration_s / dt)
    t = control_times(duration_s, dt)
    x_true = np.empty(n + 1)
    x_hat = np.empty(n + 1)
    commands = np.empty(n + 1)
    for k in range(n + 1):
        result = stepper.step(advance=k < n)
        x_true[k], x_hat[k], commands[k] = (result.sample.position, result.estimate.x_hat,
                                            result.u_operator)
    error = x_hat - x_true
    moving = commands != 0.0
    ends = np.flatnonzero(~moving[:-1] & moving[1:])  # last sample of each stop
    stop_t = t[ends]
    stop_error = error[ends]
    rate = float(np.polyfit(stop_t, stop_error, 1)[0]) if len(stop_t) >= 2 else math.nan
    return {'t': t, 'x_true': x_true, 'x_hat': x_hat, 'stop_t': stop_t,
            'stop_error': stop_error, 'drift_rate_m_s': rate, 'moves': operator.moves,
            'end_stop_moves': operator.end_stop_moves,
            'end_stops_recognised': estimator.end_stops_recognised,
            'max_abs_error_m': float(np.max(np.abs(error))), 'final_error_m': float(error[-1])}
