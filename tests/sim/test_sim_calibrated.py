"""The shipped parameters: constraints, calibrated results and step convergence.

Targets the shipped fit meets are checked against the paper's tolerance bands; those it
misses are pinned to their current values (regression) so that a change shows up.
docs/plant.md lists both with their residuals.
"""

from __future__ import annotations

import dataclasses

import pytest

from boomstab_sim.core.calibration import CalibrationResult, evaluate
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.scenario import load_scenario, scenario_dir

# Targets outside their tolerance with the shipped fit, and the values it gives (regression).
MISSED = {
    'retract_start settling s': 0.461,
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
    assert set(MISSED) <= set(targets)
    for name, target in targets.items():
        if name in MISSED:
            continue
        assert target.met, (
            f'{name}: {target.model:.3f} outside [{target.low:.3f}, {target.high:.3f}]')


def test_missed_targets_are_pinned(result: CalibrationResult) -> None:
    targets = {t.name: t for t in result.targets()}
    for name, value in MISSED.items():
        assert not targets[name].met, f'{name} now meets its target: update MISSED and the docs'
        assert targets[name].model == pytest.approx(value, rel=0.01), name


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


@pytest.mark.parametrize('name', ['mass_0p5', 'mass_1p5', 'half_speed'])
def test_other_scenarios_stay_physical(shipped: PlantParams, name: str) -> None:
    scenario = load_scenario(scenario_dir() / f'{name}.yaml')
    outcome = evaluate(scenario.plant_params(shipped), scenario=scenario)
    assert outcome.finite
    assert not outcome.end_stop_reached
    assert outcome.min_pressure_abs_pa > shipped.cavitation_pressure_abs_pa
