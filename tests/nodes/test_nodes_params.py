"""Node parameters: declared from the core dataclasses with descriptions, shipped defaults,
overrides from files and -p, and bad input -> exit status 2 with one line naming the key."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from nodes_support import (  # type: ignore[import-not-found]
    BIN,
    MODULES,
    peerless_node,
    random_domain_id,
)

from boomstab_controller.controller_node import ControllerNode, ControllerNodeOptions
from boomstab_controller.core import ControllerParams, load_controller_params
from boomstab_controller.core.params import default_params_path
from boomstab_estimator.core import default_estimator_param_path
from boomstab_estimator.estimator_node import EstimatorNode
from boomstab_middleware.dds_backend import DdsContext
from boomstab_middleware.nodekit import yaml_value_comments
from boomstab_sim.core.params import default_plant_param_path, load_plant_params
from boomstab_sim.plant_node import PlantNode


@dataclass(frozen=True)
class BadInput:
    """One bad command line and what its single error line must contain."""

    node: str
    console_script: bool
    file_text: str | None  # written to params.yaml and passed with --params-file
    args: tuple[str, ...]
    expected: tuple[str, ...]


BAD_INPUTS = [
    # malformed YAML, each node, through both kinds of entry point
    *(BadInput(name, console, f'{name}:\n  ros__parameters:\n    lockstep: [true\n', (),
               ('params.yaml', 'malformed YAML'))
      for name, console in (('plant_node', False), ('estimator_node', True),
                            ('controller_node', False))),
    # values the core or the node options reject: the key is named
    BadInput('controller_node', False,
             '/boom/controller_node:\n  ros__parameters:\n    command_headroom: 1.5\n', (),
             ("key 'command_headroom'", 'must be in (0, 1]')),
    BadInput('plant_node', True, None, ('-p', 'control_period_s:=-0.001'),
             ("key 'control_period_s'", 'must be finite and > 0')),
    BadInput('estimator_node', False, None, ('-p', 'pressure_qos:=fast'),
             ("key 'pressure_qos'", 'must be one of reliable, sensor_data')),
    # a double given as an integer, a scenario that does not exist
    BadInput('controller_node', True, None, ('-p', 'kd_max:=-10'),
             ("'kd_max'", 'expected double, got integer')),
    BadInput('plant_node', False, None, ('-p', 'scenario_file:=missing.yaml'),
             ('missing.yaml', 'cannot read file')),
]


def test_bad_input_exits_2_with_one_line(tmp_path: Path) -> None:
    """All cases at once (separate processes in parallel: start-up dominates)."""
    running = []
    for index, case in enumerate(BAD_INPUTS):
        workdir = tmp_path / str(index)
        workdir.mkdir()
        args = list(case.args)
        if case.file_text is not None:
            (workdir / 'params.yaml').write_text(case.file_text, encoding='utf-8')
            args += ['--params-file', str(workdir / 'params.yaml')]
        program = ([str(BIN / case.node)] if case.console_script
                   else [sys.executable, '-m', MODULES[case.node]])
        env = {'ROS_DOMAIN_ID': str(random_domain_id()), 'BOOMSTAB_MIDDLEWARE': 'dds',
               'PATH': '/usr/bin:/bin'}
        running.append((case, subprocess.Popen(
            [*program, '--ros-args', '-r', '__ns:=/boom', *args], stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True, env=env, cwd=workdir)))
    for case, process in running:
        _stdout, stderr = process.communicate(timeout=120)
        assert process.returncode == 2, (case, stderr)
        lines = [line for line in stderr.splitlines() if line.strip()]
        assert len(lines) == 1, (case, stderr)
        assert lines[0].startswith(f'{case.node}: error: '), lines[0]
        for part in case.expected:
            assert part in lines[0], (part, lines[0])




def test_core_parameters_are_declared_with_shipped_values_and_descriptions(
        context: DdsContext) -> None:
    node = peerless_node(context, 'plant_node')
    app = PlantNode(node)
    comments = yaml_value_comments(default_plant_param_path())
    for field in dataclasses.fields(app.params):
        parameter = node.get_parameter(field.name)
        assert parameter.value == getattr(load_plant_params(), field.name)
        assert parameter.description == comments[field.name]  # unit and source of the value
    assert app.params == load_plant_params()
    for field in dataclasses.fields(app.options):
        assert node.get_parameter(field.name).description  # node options are described too


def test_overrides_reach_the_core_and_options(context: DdsContext, tmp_path: Path) -> None:
    params = tmp_path / 'controller.yaml'
    params.write_text('/boom/controller_node:\n  ros__parameters:\n    mode: pd\n'
                      '    kd_fixed: -2.5\n    estimate_timeout_s: 0.25\n', encoding='utf-8')
    node = peerless_node(context, 'controller_node', '--params-file', str(params), '-p',
                 'kp_fixed:=-1.0')
    app: Any = ControllerNode(node)
    expected = dataclasses.replace(load_controller_params(), mode='pd', kd_fixed=-2.5,
                                   kp_fixed=-1.0)
    assert app.params == expected
    assert isinstance(app.params, ControllerParams)
    assert app.options == ControllerNodeOptions(estimate_timeout_s=0.25)
    assert app.core.params == expected



@pytest.mark.parametrize('name', ['plant_node', 'estimator_node', 'controller_node'])
def test_each_node_accepts_its_shipped_file_as_params_file(
        context: DdsContext, name: str) -> None:
    """What a user does first: ros2 run ... --ros-args --params-file <the shipped file>.

    A double written without a decimal point (``216811``) is an integer to rcl and to us, and
    an integer override of a double parameter is an error in both backends.
    """
    factories: dict[str, tuple[Any, Path]] = {
        'plant_node': (PlantNode, default_plant_param_path()),
        'estimator_node': (EstimatorNode, default_estimator_param_path()),
        'controller_node': (ControllerNode, default_params_path()),
    }
    factory, shipped = factories[name]
    app = factory(peerless_node(context, name, '--params-file', str(shipped)))
    assert app.params == factory(peerless_node(context, name)).params
