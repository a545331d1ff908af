"""The shipped parameters: constraints, calibrated results and step convergence.

Every target the shipped fit meets is checked against the paper's tolerance band; every
result is also pinned to the value the fit gave (regression, 1 %) so that a change to the
model or the parameters shows up. docs/plant.md lists them with their residuals.
"""

from __future__ import annotations

import dataclasses

import pytest

from boomstab_sim.core.calibration import CalibrationResult, evaluate
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.scenario import load_scenario, scenario_dir

# Targets outside their tolerance with the shipped fit, and the values it gives (regression).
MISSED: frozenset[str] = frozenset()  # targets outside their band with the shipped fit
# The shipped fit's results (docs/plant.md), 10 sub-steps per ms.
PINNED = {
    'extend_start overshoot %': 50.06,
    'extend_start settling s': 0.351,
    'extend_stop overshoot %': 34.46,
    'extend_stop settling s': 0.835,
    'retract_start overshoot %': 59.45,
    'retract_start settling s': 0.483,
    'retract_stop overshoot %': 33.78,
    'retract_stop settling s': 0.639,
    'Table 5 wn rad/s': 98.04,
    'Table 5 zeta': 0.065,
}


@pytest.fixture(scope='module')
def shipped() -> PlantParams:
    return load_plant_params()


@pytest.fixture(scope='module')
def result(shipped: PlantParams) -> CalibrationResult:
    return evaluate(shipped)


def test_hard_constraints_hold(shipped: PlantParams, result: CalibrationResult) -> None:
    assert shipped.spool_wn_rad_s >= 150.0
    assert result.finite
    assert not result.end_stop_reached
    assert 0.002 < result.min_position_m < result.max_position_m < shipped.stroke_m - 0.002
    assert not result.cavitated
    assert result.min_pressure_abs_pa > shipped.cavitation_pressure_abs_pa


def test_targets_met_within_tolerance(result: CalibrationResult) -> None:
    targets = {t.name: t for t in result.targets()}
    assert set(targets) >= MISSED
    for name, target in targets.items():
        if name in MISSED:
            continue
        assert target.met, (
            f'{name}: {target.model:.3f} outside [{target.low:.3f}, {target.high:.3f}]')


def test_results_are_pinned(result: CalibrationResult) -> None:
    targets = {t.name: t for t in result.targets()}
    assert set(targets) == set(PINNED)
    for name, value in PINNED.items():
        assert targets[name].model == pytest.approx(value, rel=0.01), name
        assert targets[name].met == (name not in MISSED), name


def test_event_order_matches_table6(result: CalibrationResult) -> None:
    assert [(e.name, e.t_s) for e in result.events] == [
        ('extend_start', 2.0), ('extend_stop', 5.0), ('retract_start', 10.0),
        ('retract_stop', 12.0)]


def test_halving_the_substep_changes_every_metric_by_less_than_one_percent(
        shipped: PlantParams, result: CalibrationResult) -> None:
    fine = evaluate(dataclasses.replace(
        shipped, integrator_substeps=2 * shipped.integrator_substeps,
        integrator_jacobian_interval=2 * shipped.integrator_jacobian_interval))
    for coarse_target, fine_target in zip(result.targets(), fine.targets(), strict=True):
        assert coarse_target.model == pytest.approx(fine_target.model, rel=0.01), (
            coarse_target.name)


@pytest.mark.parametrize('name', ['mass_0p5', 'mass_1p5', 'half_speed', 'ramp', 'start_stop'])
def test_other_scenarios_stay_physical(shipped: PlantParams, name: str) -> None:
    scenario = load_scenario(scenario_dir() / f'{name}.yaml')
    outcome = evaluate(scenario.plant_params(shipped), scenario=scenario)
    assert outcome.finite
    assert not outcome.end_stop_reached
    assert outcome.min_pressure_abs_pa > shipped.cavitation_pressure_abs_pa
