"""The sweep's ranges file and sample i's variant (no closed-loop runs: fast)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from boomstab_lab.sweep import (
    SweepJob,
    chunk_indices,
    parse_controllers,
    sample_scenario,
)
from boomstab_lab.sweep_ranges import (
    default_ranges_path,
    load_sweep_ranges,
    sample_values,
    variant_scenario,
)
from boomstab_middleware.paramfile import ConfigError
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.scenario import Scenario, load_scenario, paper_scenario_path


@pytest.fixture(scope='module')
def plant() -> PlantParams:
    return load_plant_params()


@pytest.fixture(scope='module')
def paper() -> Scenario:
    return load_scenario(paper_scenario_path())


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / 'ranges.yaml'
    path.write_text(text, encoding='utf-8')
    return path


def test_shipped_ranges_load_and_every_end_is_a_valid_machine(plant: PlantParams,
                                                               paper: Scenario) -> None:
    ranges = load_sweep_ranges(scenario=paper, plant_params=plant)
    assert default_ranges_path().name == 'sweep_ranges.yaml'
    assert ranges.names == tuple(sorted(ranges.names))
    by_name = {r.name: r for r in ranges.ranges}
    assert (by_name['mass_scale'].low, by_name['mass_scale'].high) == (0.5, 1.5)
    assert {'plant_scales.bulk_modulus', 'plant_scales.cbv_piston_setting',
            'plant_scales.cbv_rod_setting', 'plant_scales.friction',
            'noise.pressure_std_pa'} <= set(by_name)


@pytest.mark.parametrize(('text', 'key'), [
    ('mass_scale: {min: 1.5, max: 0.5}\n', 'mass_scale'),
    ('mass_scale: {min: 0.5}\n', 'mass_scale.max'),
    ('mass_scale: {min: 0.5, max: 1.5, step: 2}\n', 'mass_scale.step'),
    ('mass_scale: {min: 0.5, max: 1.5, distribution: normal}\n', 'mass_scale.distribution'),
    ('noise: {pressure_std_pa: {min: 0.0, max: 1.0, distribution: log_uniform}}\n',
     'noise.pressure_std_pa'),
    ('noise: {pressure_db: {min: 0.0, max: 1.0}}\n', 'noise.pressure_db'),
    ('plant_scales: {x: {fields: [no_such_field], min: 0.9, max: 1.1}}\n',
     'plant_scales.x.fields'),
    ('plant_scales: {x: {min: 0.9, max: 1.1}}\n', 'plant_scales.x.fields'),
    ('plant_scales: {x: {fields: [bulk_modulus_pa], min: 0.0, max: 1.1}}\n',
     'plant_scales.x.min'),
    ('plant_scales: {a: {fields: [bulk_modulus_pa], min: 0.9, max: 1.1},\n'
     '               b: {fields: [bulk_modulus_pa], min: 0.9, max: 1.1}}\n',
     'plant_scales.b.fields'),
    ('mass_scale: {min: .nan, max: 1.0}\n', 'mass_scale.min'),
    ('masscale: {min: 0.5, max: 1.5}\n', 'masscale'),
    ('[1, 2]\n', None),
    ('mass_scale: {min: 0.5, max: [1\n', None),
])
def test_a_bad_ranges_file_is_a_clear_error(tmp_path: Path, text: str, key: str | None) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(ValueError) as info:  # ConfigError is a ValueError
        load_sweep_ranges(path)
    assert isinstance(info.value, ConfigError)
    assert info.value.key == key
    assert str(path) in str(info.value)


@pytest.mark.parametrize(('text', 'key', 'problem'), [
    # 1.5 x the 190.3 bar piston-side CBV setting exceeds the cartridge's 280 bar maximum
    ('plant_scales: {cbv: {fields: [cbv_piston_crack_pa], min: 0.9, max: 1.5}}\n',
     'plant_scales.cbv.max', 'cbv_piston_crack_pa'),
    ('mass_scale: {min: 0.01, max: 1.5}\n', 'mass_scale.min', 'mass_scale'),
    # Coulomb x2 alone passes the breakaway (350 N) -> static >= Coulomb is violated
    ('plant_scales: {c: {fields: [coulomb_friction_n], min: 0.5, max: 3.0}}\n',
     'plant_scales.c.max', 'static_friction_n'),
])
def test_a_range_end_outside_a_parameters_valid_range_is_an_error_not_clipped(
        tmp_path: Path, plant, paper, text: str, key: str, problem: str) -> None:
    path = _write(tmp_path, text)
    load_sweep_ranges(path)  # well-formed on its own
    with pytest.raises(ConfigError) as info:
        load_sweep_ranges(path, scenario=paper, plant_params=plant)
    assert info.value.key == key
    assert problem in str(info.value)


def test_an_invalid_sampled_machine_names_the_sample(tmp_path: Path, paper: Scenario) -> None:
    # Each end is fine alone; the Coulomb/breakaway pair breaks static >= Coulomb in between.
    path = _write(tmp_path, 'plant_scales:\n'
                  '  c: {fields: [coulomb_friction_n], min: 1.0, max: 2.2}\n'
                  '  s: {fields: [static_friction_n], min: 0.5, max: 1.0}\n')
    ranges = load_sweep_ranges(path)
    from boomstab_lab.experiments import LoopSetup  # noqa: PLC0415
    setup = LoopSetup.load()
    job = SweepJob(setup=setup, scenario=paper, ranges=ranges, seed=0)
    failures = []
    for index in range(20):
        try:
            sample_scenario(job, index)
        except ValueError as exc:
            failures.append(str(exc))
    assert failures, 'the draws should include an invalid pair'
    assert all(text.startswith('sample ') and 'static_friction_n' in text for text in failures)


def test_sampled_values_lie_within_their_ranges_and_reach_across_them() -> None:
    ranges = load_sweep_ranges()
    drawn: dict[str, list[float]] = {name: [] for name in ranges.names}
    for index in range(400):
        values, noise_seed = sample_values(ranges, 7, index)
        assert set(values) == set(ranges.names)
        assert 0 <= noise_seed < 2 ** 31
        for item in ranges.ranges:
            assert item.low <= values[item.name] <= item.high
            drawn[item.name].append(values[item.name])
    for item in ranges.ranges:
        spread = item.high - item.low
        assert min(drawn[item.name]) < item.low + 0.05 * spread
        assert max(drawn[item.name]) > item.high - 0.05 * spread
    friction = np.log(drawn['plant_scales.friction'])
    assert abs(float(np.median(friction))) < 0.15  # log-uniform on [0.5, 2]: median near 1


def test_sample_i_depends_on_seed_and_index_only() -> None:
    ranges = load_sweep_ranges()
    forward = [sample_values(ranges, 3, i) for i in range(10)]
    backward = [sample_values(ranges, 3, i) for i in reversed(range(10))][::-1]
    assert forward == backward
    spawned = np.random.SeedSequence(3).spawn(10)
    for i, child in enumerate(spawned):
        rng = np.random.default_rng(child)
        assert math.isclose(ranges.ranges[0].draw(rng), forward[i][0][ranges.names[0]],
                            rel_tol=0, abs_tol=0)
    assert sample_values(ranges, 4, 0) != forward[0]
    assert forward[0] != forward[1]


def test_the_variant_is_built_through_the_scenarios_keys(plant: PlantParams) -> None:
    base = load_scenario(Path(paper_scenario_path()).parent / 'eval_bulk_0p85.yaml')
    ranges = load_sweep_ranges()
    values, noise_seed = sample_values(ranges, 0, 5)
    variant = variant_scenario(base, ranges, values, noise_seed=noise_seed, index=5)
    assert variant.name == 'eval_bulk_0p85#5'
    assert variant.seed == noise_seed
    assert variant.mass_scale == base.mass_scale * values['mass_scale']
    # the scenario's own spread and the sampled factor multiply
    assert variant.plant_scales['bulk_modulus_pa'] == 0.85 * values['plant_scales.bulk_modulus']
    for name in ('coulomb_friction_n', 'static_friction_n', 'viscous_friction_n_s_m'):
        assert variant.plant_scales[name] == values['plant_scales.friction']
    assert variant.noise is not None
    assert variant.noise.pressure_std_pa == values['noise.pressure_std_pa']
    params = variant.plant_params(plant)
    assert params.bulk_modulus_pa == pytest.approx(
        plant.bulk_modulus_pa * 0.85 * values['plant_scales.bulk_modulus'], rel=1e-15)
    assert params.cbv_rod_crack_pa == pytest.approx(
        plant.cbv_rod_crack_pa * values['plant_scales.cbv_rod_setting'], rel=1e-15)


def test_a_scaled_field_that_the_scenario_overrides_is_an_error(paper: Scenario) -> None:
    import dataclasses  # noqa: PLC0415
    base = dataclasses.replace(paper, plant_overrides={'bulk_modulus_pa': 1.2e9})
    ranges = load_sweep_ranges()
    values, seed = sample_values(ranges, 0, 0)
    with pytest.raises(ValueError, match='plant_overrides'):
        variant_scenario(base, ranges, values, noise_seed=seed)


def test_controllers_option_and_chunks() -> None:
    assert parse_controllers('fuzzy_pd') == ('off', 'fuzzy_pd')
    assert parse_controllers('pressure_feedback,off,pd,fuzzy_pd') == (
        'off', 'pd', 'fuzzy_pd', 'pressure_feedback')
    for bad in ('off', 'fuzzy', 'pd,pd', ''):
        with pytest.raises(ValueError, match='controllers'):
            parse_controllers(bad)
    for n, workers in ((1, 8), (10, 1), (10_000, 2), (7, 3)):
        chunks = chunk_indices(n, workers)
        assert [i for chunk in chunks for i in chunk] == list(range(n))
    with pytest.raises(ValueError, match='samples'):
        chunk_indices(0, 2)
