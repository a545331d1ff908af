"""Scenario and parameter files: the shipped ones load, broken ones fail with a clear error."""

from __future__ import annotations

import dataclasses
import re
import typing
from pathlib import Path

import pytest

from boomstab_lab.commands.calibrate import write_param_file
from boomstab_middleware.paramfile import ConfigError
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path, scenario_dir

PAPER_TEXT = """name: paper
duration_s: 15.0
command:
  - {t: 0.0, u: 0.0}
  - {t: 2.0, u: 1.0}
"""


def test_shipped_scenarios_load() -> None:
    files = sorted(scenario_dir().glob('*.yaml'))
    names = {path.stem for path in files}
    assert {'paper', 'half_speed', 'ramp', 'start_stop', 'mass_0p5', 'mass_1p5'} <= names
    for path in files:
        scenario = load_scenario(path)
        assert scenario.duration_s > 0
        assert all(-1.0 <= step.u <= 1.0 for step in scenario.command)


def test_paper_profile_is_figure_14() -> None:
    scenario = load_scenario(paper_scenario_path())
    assert scenario.duration_s == 15.0
    samples = {t: scenario.operator_command(t) for t in (1.9, 2.0, 4.99, 5.0, 9.99, 10.0,
                                                         11.99, 12.0, 14.9)}
    assert samples == {1.9: 0.0, 2.0: 1.0, 4.99: 1.0, 5.0: 0.0, 9.99: 0.0, 10.0: -1.0,
                       11.99: -1.0, 12.0: 0.0, 14.9: 0.0}
    assert load_scenario(scenario_dir() / 'mass_1p5.yaml').mass_scale == 1.5


def test_shipped_parameter_file_has_every_field_with_a_comment() -> None:
    text = (Path(__file__).resolve().parents[2] / 'boomstab_sim' / 'config'
            / 'plant_node.yaml').read_text()
    for field in PlantParams.__dataclass_fields__:
        lines = [line for line in text.splitlines() if line.strip().startswith(f'{field}:')]
        assert len(lines) == 1, field
        assert '#' in lines[0], f'{field} has no unit/source comment'
    load_plant_params()


@pytest.mark.parametrize(('text', 'key', 'problem'), [
    (PAPER_TEXT + 'colour: red\n', 'colour', 'unknown key'),
    (PAPER_TEXT.replace('15.0', 'long'), 'duration_s', 'expected a number'),
    (PAPER_TEXT.replace('u: 1.0', 'u: 1.5'), 'command[1].u', '[-1, 1]'),
    (PAPER_TEXT + 'mass_scale: 0.0\n', 'mass_scale', '[0.1, 10]'),
    (PAPER_TEXT + 'plant_overrides: {stroke_mm: 1}\n', 'plant_overrides.stroke_mm',
     'unknown parameter'),
    (PAPER_TEXT + 'plant_overrides: {spool_wn_rad_s: 50.0}\n', 'plant_overrides.spool_wn_rad_s',
     '150'),
    (PAPER_TEXT + 'noise: {pressure_std_pa: -3.0}\n', 'noise.pressure_std_pa', '>= 0'),
    (PAPER_TEXT + 'seed: 1.5\n', 'seed', 'integer'),
])
def test_bad_scenario_names_file_key_and_problem(tmp_path: Path, text: str, key: str,
                                                 problem: str) -> None:
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.key == key
    assert problem in info.value.message
    assert str(path) in str(info.value)
    assert '\n' not in str(info.value)


def test_malformed_yaml_is_a_config_error(tmp_path: Path) -> None:
    path = tmp_path / 'broken.yaml'
    path.write_text('name: [unclosed\n')
    with pytest.raises(ConfigError, match='malformed YAML'):
        load_scenario(path)


def test_bad_parameter_file(tmp_path: Path) -> None:
    path = tmp_path / 'plant.yaml'
    path.write_text('plant_node:\n  ros__parameters:\n    bulk_modulus_pa: -5.0\n')
    with pytest.raises(ConfigError) as info:
        load_plant_params(path)
    assert info.value.key == 'bulk_modulus_pa'
    path.write_text('plant_node:\n  ros__parameters:\n    bulk_modulus_pa: stiff\n')
    with pytest.raises(ConfigError, match='expected a number'):
        load_plant_params(path)


def test_shipped_doubles_are_written_as_doubles() -> None:
    """rcl types ``216811`` as an integer and rejects it for a double parameter."""
    text = (Path(__file__).resolve().parents[2] / 'boomstab_sim' / 'config'
            / 'plant_node.yaml').read_text()
    hints = typing.get_type_hints(PlantParams)
    for line in text.splitlines():
        match = re.match(r'^\s+(\w+):\s*([^#\s]+)', line)
        if match is None or match.group(1) not in hints:
            continue
        literal = match.group(2)
        if hints[match.group(1)] is float:
            assert re.search(r'[.eE]', literal), f'{match.group(1)}: {literal} reads as an int'
        else:
            assert re.fullmatch(r'-?\d+', literal), match.group(1)


def test_calibrator_writes_doubles(tmp_path: Path) -> None:
    shipped = Path(__file__).resolve().parents[2] / 'boomstab_sim' / 'config' / 'plant_node.yaml'
    target = tmp_path / 'fitted.yaml'
    params = dataclasses.replace(load_plant_params(), cbv_friction_pa=116811.0,
                                 coulomb_friction_n=40.0)
    write_param_file(shipped, target, params, ['cbv_friction_pa', 'coulomb_friction_n'])
    text = target.read_text()
    assert '    cbv_friction_pa: 116811.0  #' in text
    assert '    coulomb_friction_n: 40.0  #' in text
    assert load_plant_params(target) == params
