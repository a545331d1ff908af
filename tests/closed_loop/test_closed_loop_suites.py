"""The shipped suites' scenario files: the plant spread key, the transducer model, loading."""

from __future__ import annotations

from pathlib import Path

import pytest

from boomstab_lab.experiments import LoopSetup, suite_paths
from boomstab_middleware.paramfile import ConfigError
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.scenario import load_scenario

BASE = 'name: spread\nduration_s: 1.0\ncommand: [{t: 0.0, u: 0.0}]\n'


def test_plant_scales_multiply_the_parameter_file(tmp_path: Path) -> None:
    path = tmp_path / 'spread.yaml'
    path.write_text(BASE + 'plant_scales: {bulk_modulus_pa: 0.85, coulomb_friction_n: 0.5}\n'
                    'plant_overrides: {viscous_friction_n_s_m: 1234.0}\n')
    base = load_plant_params()
    params = load_scenario(path).plant_params(base)
    assert params.bulk_modulus_pa == pytest.approx(0.85 * base.bulk_modulus_pa)
    assert params.coulomb_friction_n == pytest.approx(0.5 * base.coulomb_friction_n)
    assert params.viscous_friction_n_s_m == 1234.0  # overrides apply after the scales
    assert params.valve_max_flow_m3s == base.valve_max_flow_m3s


@pytest.mark.parametrize(('text', 'key'), [
    ('plant_scales: {no_such_field: 1.1}\n', 'plant_scales.no_such_field'),
    ('plant_scales: {bulk_modulus_pa: -1}\n', 'plant_scales.bulk_modulus_pa'),
    ('plant_scales: {bulk_modulus_pa: fast}\n', 'plant_scales.bulk_modulus_pa'),
    ('plant_scales: [1, 2]\n', 'plant_scales'),
])
def test_bad_plant_scales_name_the_key(tmp_path: Path, text: str, key: str) -> None:
    path = tmp_path / 'bad.yaml'
    path.write_text(BASE + text)
    with pytest.raises(ConfigError, match=key.replace('.', r'\.')):
        load_scenario(path)


def test_every_suite_case_loads_with_the_transducer_model_and_a_valid_plant() -> None:
    base = load_plant_params()
    for suite in ('training', 'evaluation'):
        for path in suite_paths(suite):
            scenario = load_scenario(path)
            scenario.plant_params(base)  # the spread gives a valid plant
            if path.name == 'paper.yaml':
                assert scenario.noise is None or scenario.noise.pressure_std_pa == 0.0
                continue
            assert scenario.noise is not None, path.name
            assert scenario.noise.pressure_std_pa == pytest.approx(0.0025 * 250e5)
            assert scenario.noise.filter_time_constant_s == pytest.approx(5e-4)
    seeds = [load_scenario(p).seed for s in ('training', 'evaluation') for p in suite_paths(s)]
    assert len(set(seeds)) == len(seeds)  # every case its own noise


def test_setup_loads_a_suite_with_the_paper_first() -> None:
    setup = LoopSetup.load(suite='training')
    assert setup.scenario.name == 'paper' and setup.cases[0] is setup.scenario
    assert len(setup.cases) == len(suite_paths('training'))
