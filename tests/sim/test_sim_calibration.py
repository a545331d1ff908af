"""The calibration routine: time box, never worse than its start, bounds respected."""

from __future__ import annotations

import dataclasses

import pytest

from boomstab_sim.core.calibration import FitParameter, calibrate, evaluate, residual_table
from boomstab_sim.core.params import load_plant_params

FIT = (FitParameter(name='coulomb_friction_n', low=5.0, high=300.0),
       FitParameter(name='mass_eff_kg', low=300.0, high=3000.0))


def test_short_refit_is_never_worse_than_its_start() -> None:
    shipped = load_plant_params()
    start = dataclasses.replace(shipped, coulomb_friction_n=60.0, static_friction_n=80.0)
    seen: list[float] = []
    fitted, result = calibrate(start, fit=FIT, time_limit_s=1.0,
                               progress=lambda cost, params, step: seen.append(cost))
    assert seen and seen == sorted(seen, reverse=True)
    assert result.cost() <= evaluate(start).cost()
    for parameter in FIT:
        assert parameter.low <= getattr(fitted, parameter.name) <= parameter.high
    untouched = {f.name for f in dataclasses.fields(shipped)} - {p.name for p in FIT} - {
        'static_friction_n'}
    for name in untouched:
        assert getattr(fitted, name) == getattr(start, name), name
    assert 'targets met' in residual_table(result)


def test_bad_requests_are_rejected() -> None:
    shipped = load_plant_params()
    with pytest.raises(ValueError, match='method'):
        calibrate(shipped, fit=FIT, method='gradient-descent', time_limit_s=1.0)
    with pytest.raises(ValueError, match='mass_eff_kg'):
        calibrate(dataclasses.replace(shipped, mass_eff_kg=5000.0), fit=FIT, time_limit_s=1.0)
    with pytest.raises(ValueError, match='bounds'):
        FitParameter(name='mass_eff_kg', low=10.0, high=1.0)


def test_cma_refit_reports_its_convergence_and_keeps_the_bounds() -> None:
    shipped = load_plant_params()
    start = dataclasses.replace(shipped, coulomb_friction_n=60.0, static_friction_n=80.0)
    convergence: list[tuple[int, float]] = []
    fitted, result = calibrate(start, fit=FIT, method='cma', time_limit_s=20.0,
                               convergence=convergence)
    evaluations = [n for n, _ in convergence]
    costs = [cost for _, cost in convergence]
    assert evaluations[0] == 1 and evaluations == sorted(evaluations)
    assert costs == sorted(costs, reverse=True)
    assert result.cost() == pytest.approx(costs[-1])
    assert result.cost() <= evaluate(start).cost()
    for parameter in FIT:
        assert parameter.low <= getattr(fitted, parameter.name) <= parameter.high
