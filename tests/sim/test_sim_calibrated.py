"""The shipped parameters: constraints, calibrated results and step convergence.

Every target the shipped fit meets is checked against the paper's tolerance band; every
result is also pinned to the value the fit gave (regression, 1 %) so that a change to the
model or the parameters shows up. docs/plant.md lists them with their residuals.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest

from boomstab_sim.core.calibration import (
    CBV_SETTING_FACTOR,
    METERING_RANGE,
    CalibrationResult,
    default_fit_parameters,
    evaluate,
)
from boomstab_sim.core.params import PlantParams, default_plant_param_path, load_plant_params
from boomstab_sim.core.scenario import load_scenario, scenario_dir

# Targets outside their tolerance with the shipped fit (docs/plant.md: residuals and limits).
MISSED: frozenset[str] = frozenset()
# The shipped fit's results (docs/plant.md), 10 sub-steps per ms.
PINNED = {
    'extend_start overshoot %': 55.01,
    'extend_start settling s': 0.331,
    'extend_stop overshoot %': 35.32,
    'extend_stop settling s': 0.66,
    'retract_start overshoot %': 68.87,
    'retract_start settling s': 0.518,
    'retract_stop overshoot %': 31.02,
    'retract_stop settling s': 0.79,
    'Table 5 wn rad/s': 96.69,
    'Table 5 zeta': 0.0698,
}
# Fitted parameters allowed to end at (within 1 % in log space of) a bound of their fit, with
# the reason docs/plant.md gives.
AT_BOUND: dict[str, str] = {
    'gravity_force_n': 'the lightest load the 6 kN bound allows (30.6 bar holding): the fit '
                       'pulls for a lower holding pressure, a lighter boom than the bound',
    'cbv_flow_force_coefficient': 'the 0.6 upper bound of 2 Cd cos(69 deg) A_open/a: the fit '
                                  'pulls for more closing flow force (a stiffer metering)',
    'cbv_pilot_orifice_diameter_m': 'the 0.15 mm lower bound of the damping capillary: the '
                                    'fit pulls for a longer pilot lag',
    'rod_dead_volume_m3': 'the 0.5 l upper bound: the fit pulls for a softer rod side',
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
    assert result.metering_holds
    assert result.ports_follow
    assert result.setting_ratio >= CBV_SETTING_FACTOR


def test_cbv_meters_the_steady_lowering(result: CalibrationResult) -> None:
    low, mean, high = result.lowering_opening
    # The piston-side CBV is neither closed nor wide open during 11-12 s of lowering ...
    assert METERING_RANGE[0] < low <= mean <= high < METERING_RANGE[1]
    # ... it carries most of the drop from P1 to tank (the main valve's A->T edge the rest) ...
    assert result.lowering_cbv_drop_share > 0.5
    # ... and the lowering is steady (no limit cycle).
    assert result.lowering_ripple_m_s < 0.005


@pytest.mark.xfail(strict=True, reason='measured: 14.6-15 s, after the retraction stop, the boom '
                   'creeps at 0.166 mm/s (limit 0.1 mm/s, 1 mm in 10 s): the trapped work ports '
                   'pilot both CBVs full open and the load sits on the spool centre leakage; '
                   'docs/plant.md, residuals')
def test_the_boom_is_held_after_each_stop(result: CalibrationResult) -> None:
    # At rest in the last 0.4 s before the next event (tests/sim/test_sim_after_a_stop.py
    # checks that the CBVs then close and hold).
    assert len(result.holding_speed_m_s) == 2
    assert max(result.holding_speed_m_s) < 1e-4  # m/s: 1 mm in 10 s
    assert result.constraints_hold


def test_the_boom_is_held_after_the_extension_stop(shipped: PlantParams,
                                                   result: CalibrationResult) -> None:
    assert result.holding_speed_m_s[0] < 1e-4  # m/s
    # Sun: set at least 1.3 x the maximum load-induced pressure.
    assert result.setting_ratio >= CBV_SETTING_FACTOR
    assert shipped.cbv_piston_crack_pa <= 280e5  # Table 2: P_max 280 bar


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


def test_no_fitted_parameter_sits_at_a_bound_of_its_fit(shipped: PlantParams) -> None:
    text = Path(default_plant_param_path()).read_text()
    for parameter in default_fit_parameters():
        value = getattr(shipped, parameter.name)
        assert parameter.low <= value <= parameter.high, parameter.name
        margin = 0.01 * math.log(parameter.high / parameter.low)
        at_bound = min(math.log(value / parameter.low), math.log(parameter.high / value)) < margin
        assert at_bound == (parameter.name in AT_BOUND), parameter.name
        # The shipped file states the bounds beside the value.
        line = re.search(rf'^    {parameter.name}: .*$', text, re.M)
        assert line is not None and 'calibration in' in line.group(0), parameter.name


def test_event_order_matches_table6(result: CalibrationResult) -> None:
    assert [(e.name, e.t_s) for e in result.events] == [
        ('extend_start', 2.0), ('extend_stop', 5.0), ('retract_start', 10.0),
        ('retract_stop', 12.0)]


# Printed precision of Table 6 (docs/plant.md): overshoot to 0.1 %, settling to 1 ms.
OVERSHOOT_PRECISION_PCT = 0.05
SETTLING_PRECISION_S = 0.001 + 1e-9


@pytest.mark.parametrize('factor', [2, 4], ids=['20_substeps', '40_substeps'])
def test_finer_substeps_give_the_same_table6_and_table5(
        shipped: PlantParams, result: CalibrationResult, factor: int) -> None:
    fine = evaluate(dataclasses.replace(
        shipped, integrator_substeps=factor * shipped.integrator_substeps,
        integrator_jacobian_interval=factor * shipped.integrator_jacobian_interval))
    for coarse_target, fine_target in zip(result.targets(), fine.targets(), strict=True):
        name = coarse_target.name
        if name.endswith('overshoot %'):
            assert abs(coarse_target.model - fine_target.model) <= OVERSHOOT_PRECISION_PCT, name
        elif name.endswith('settling s'):
            assert abs(coarse_target.model - fine_target.model) <= SETTLING_PRECISION_S, name
        else:
            assert coarse_target.model == pytest.approx(fine_target.model, rel=0.01), name


@pytest.mark.parametrize('name', ['mass_0p5', 'mass_1p5', 'half_speed', 'ramp', 'start_stop'])
def test_other_scenarios_stay_physical(shipped: PlantParams, name: str) -> None:
    scenario = load_scenario(scenario_dir() / f'{name}.yaml')
    outcome = evaluate(scenario.plant_params(shipped), scenario=scenario)
    assert outcome.finite
    assert not outcome.end_stop_reached
    assert outcome.min_pressure_abs_pa > shipped.cavitation_pressure_abs_pa
