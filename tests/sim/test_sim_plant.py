"""Plant object, sensors and the in-process closed loop."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from boomstab_lab.closed_loop import run_closed_loop
from boomstab_sim.core import model as m
from boomstab_sim.core.calibration import run_open_loop
from boomstab_sim.core.params import NoiseParams, load_plant_params
from boomstab_sim.core.plant import Plant
from boomstab_sim.core.run_record import summary_metrics
from boomstab_sim.core.scenario import CommandStep, Scenario, load_scenario, paper_scenario_path


@pytest.fixture(scope='module')
def short_scenario() -> Scenario:
    return Scenario(name='short', duration_s=0.6, command=(
        CommandStep(t=0.0, u=0.0), CommandStep(t=0.1, u=1.0), CommandStep(t=0.4, u=0.0)),
        noise=NoiseParams(pressure_std_pa=2e4, filter_time_constant_s=2e-3), seed=7)


def test_plant_sample_and_advance() -> None:
    plant = Plant(load_plant_params())
    first = plant.sample(0.0)
    assert first.t == 0.0
    assert first.p_work_extend == first.p_work_extend_true
    plant.advance(1.0, 1e-3)
    assert plant.t == pytest.approx(1e-3)
    with pytest.raises(ValueError, match='u_valve'):
        plant.advance(1.5, 1e-3)
    with pytest.raises(ValueError, match='u_valve'):
        plant.advance(float('nan'), 1e-3)
    with pytest.raises(ValueError, match='t:'):
        plant.sample(0.5)


def test_noise_is_seeded_and_only_on_measurements(short_scenario: Scenario) -> None:
    params = load_plant_params()
    one = run_closed_loop(short_scenario, plant_params=params)
    two = run_closed_loop(short_scenario, plant_params=params)
    for name in one.signals:
        assert one[name].tobytes() == two[name].tobytes(), name
    other = run_closed_loop(dataclasses.replace(short_scenario, seed=8), plant_params=params)
    assert not np.array_equal(one['p_work_extend'], other['p_work_extend'])
    np.testing.assert_array_equal(one['p_chamber_piston'], other['p_chamber_piston'])
    unfiltered = dataclasses.replace(short_scenario, noise=NoiseParams(pressure_std_pa=2e4))
    plain = run_closed_loop(unfiltered, plant_params=params)
    noise = plain['p_work_extend'] - plain['p_work_extend_true']
    assert float(np.std(noise)) == pytest.approx(2e4, rel=0.1)
    assert abs(float(np.mean(noise))) < 3e3


def test_closed_loop_without_controller_is_the_compiled_open_loop() -> None:
    scenario = load_scenario(paper_scenario_path())
    params = load_plant_params()
    short = dataclasses.replace(scenario, duration_s=6.0)
    record = run_closed_loop(short, plant_params=params)
    t, states, commands = run_open_loop(params, short)
    np.testing.assert_array_equal(record.t, t)
    np.testing.assert_array_equal(record['p_chamber_piston'], states[:, m.S_P1])
    np.testing.assert_array_equal(record['position'], states[:, m.S_X])
    np.testing.assert_array_equal(record['u_valve'], commands)


class _HalvingController:
    """A real (if simple) controller: passes half the operator command, records calls."""

    def __init__(self) -> None:
        self.calls = 0

    def update(self, t: float, u_operator: float, estimate: object) -> object:
        self.calls += 1
        return _Out(t=t, u_valve=0.5 * u_operator)


@dataclasses.dataclass(frozen=True)
class _Out:
    t: float
    u_valve: float


def test_controller_output_drives_the_valve(short_scenario: Scenario) -> None:
    controller = _HalvingController()
    record = run_closed_loop(short_scenario, plant_params=load_plant_params(),
                             controller=controller)
    assert controller.calls == record.t.size
    np.testing.assert_allclose(record['u_valve'], 0.5 * record['u_operator'])
    assert 'u_valve' in record.controller
    metrics = summary_metrics(record, controller='half')
    assert metrics['max_abs_valve_command'] == pytest.approx(0.5)
    assert [e['name'] for e in metrics['events']] == ['extend_start', 'extend_stop']


def test_heavier_boom_holds_at_higher_pressure() -> None:
    params = load_plant_params()
    light = Plant(params, mass_scale=0.5).sample()
    heavy = Plant(params, mass_scale=1.5).sample()
    assert heavy.p_chamber_piston > light.p_chamber_piston
