"""The README's commands work as written on a fresh clone.

Every ``ros2 run PKG EXEC`` names a console script of that package, every ``-p name:=value``
is an option or parameter of that node that its loader accepts (a scenario by bare name
resolves to the shipped file from any working directory), and every ``boomstab X`` is a
registered subcommand.
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import re
import shlex
from pathlib import Path

import pytest

from boomstab_bringup.cli import build_parser
from boomstab_controller.controller_node import ControllerNodeOptions
from boomstab_controller.core.params import CONTROLLER_MODES, ControllerParams
from boomstab_estimator.core.params import EstimatorParams
from boomstab_estimator.estimator_node import EstimatorNodeOptions
from boomstab_middleware.args import parse_ros_args
from boomstab_sim.core.params import PlantParams
from boomstab_sim.core.scenario import load_scenario, resolve_scenario_path, scenario_dir
from boomstab_sim.plant_node import PlantNodeOptions

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / 'README.md').read_text(encoding='utf-8')
NODE_FIELDS = {
    'plant_node': {f.name for f in dataclasses.fields(PlantNodeOptions)}
    | {f.name for f in dataclasses.fields(PlantParams)},
    'estimator_node': {f.name for f in dataclasses.fields(EstimatorNodeOptions)}
    | {f.name for f in dataclasses.fields(EstimatorParams)},
    'controller_node': {f.name for f in dataclasses.fields(ControllerNodeOptions)}
    | {f.name for f in dataclasses.fields(ControllerParams)},
}


def _ros2_run_lines() -> list[list[str]]:
    return [shlex.split(line) for line in README.splitlines() if line.startswith('ros2 run ')]


def _console_scripts(package: str) -> set[str]:
    """The executables `ros2 run PKG` finds: the package's installed console scripts."""
    entry_points = importlib.metadata.distribution(package).entry_points
    return {entry.name for entry in entry_points if entry.group == 'console_scripts'}


def test_the_readme_runs_each_node() -> None:
    lines = _ros2_run_lines()
    assert {line[3] for line in lines} == set(NODE_FIELDS)
    for line in lines:
        package, executable = line[2], line[3]
        assert executable in _console_scripts(package), line


@pytest.mark.parametrize('line', _ros2_run_lines(), ids=lambda line: line[3])
def test_each_node_parameter_of_the_readme_is_accepted(line: list[str], tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # a fresh clone's user runs them from anywhere
    node = line[3]
    ros_args = parse_ros_args(line[4:], node_name=node)
    overrides = ros_args.parameters_for(node, '/boom')
    for name, override in overrides.items():
        assert name in NODE_FIELDS[node], f'{node}: no parameter {name!r}'
        value = override.value
        if name == 'scenario_file':
            assert resolve_scenario_path(value) == scenario_dir() / value
            load_scenario(value)
        if name == 'mode':
            assert value in CONTROLLER_MODES


def test_a_bare_scenario_name_resolves_to_the_shipped_file(tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch
                                                           ) -> None:
    monkeypatch.chdir(tmp_path)
    assert resolve_scenario_path('paper') == scenario_dir() / 'paper.yaml'
    (tmp_path / 'paper.yaml').write_text('name: mine\nduration_s: 1.0\n', encoding='utf-8')
    assert resolve_scenario_path('paper.yaml') == Path('paper.yaml')  # a local file wins
    assert resolve_scenario_path('nope.yaml') == Path('nope.yaml')  # reported by the reader


def test_every_boomstab_command_of_the_readme_is_registered() -> None:
    named = set(re.findall(r'`boomstab ([a-z][a-z-]+)', README))
    parser = build_parser()
    choices = next(a for a in parser._actions if a.dest == 'command').choices
    assert choices is not None
    assert named - {'demo'} <= set(choices) and 'demo' in choices, named - set(choices)
