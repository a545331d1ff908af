"""ROS-style parameter files: loading, node sections, and the errors users see."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from boomstab_middleware.paramfile import (
    ConfigError,
    dataclass_from_parameters,
    load_dataclass,
    load_ros_parameters,
)


@dataclass(frozen=True, kw_only=True)
class ExampleParams:
    pump_flow: float = 4.5e-4  # m^3/s (27 l/min, seed Table 2)
    substeps: int = 10
    enabled: bool = True
    label: str = 'paper'
    gains: tuple[float, ...] = (1.0, 2.0)
    limit: float | None = None

    def __post_init__(self) -> None:
        if self.pump_flow <= 0.0:
            raise ValueError(f'pump_flow: must be positive, got {self.pump_flow}')
        if self.substeps < 1:
            raise ValueError(f'substeps: must be at least 1, got {self.substeps}')


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / 'params.yaml'
    path.write_text(text)
    return path


def test_node_section_wins_over_wildcard(tmp_path: Path) -> None:
    path = write(tmp_path, """
/**:
  ros__parameters:
    substeps: 4
    label: everyone
plant_node:
  ros__parameters:
    substeps: 8
""")
    params = load_ros_parameters(path, 'plant_node')
    assert params == {'substeps': 8, 'label': 'everyone'}
    with pytest.raises(ConfigError, match="expected a node name with a 'ros__parameters'"):
        load_ros_parameters(write(tmp_path, 'plant_node: 3\n'), 'plant_node')


def test_namespaced_sections(tmp_path: Path) -> None:
    path = write(tmp_path, """
/boom/plant_node:
  ros__parameters:
    substeps: 3
boom:
  plant_node:
    ros__parameters:
      label: nested
""")
    params = load_ros_parameters(path, 'plant_node', namespace='/boom')
    assert params == {'substeps': 3, 'label': 'nested'}
    with pytest.raises(ConfigError, match="no 'ros__parameters' section for node '/plant_node'"):
        load_ros_parameters(path, 'plant_node')


def test_keys_follow_rcl_bare_key_is_root_namespace_only(tmp_path: Path) -> None:
    path = write(tmp_path, """
plant_node:
  ros__parameters:
    label: root
/**/plant_node:
  ros__parameters:
    substeps: 5
/boom/*:
  ros__parameters:
    enabled: false
""")
    assert load_ros_parameters(path, 'plant_node') == {'label': 'root', 'substeps': 5}
    assert load_ros_parameters(path, 'plant_node', namespace='/boom') == {
        'substeps': 5, 'enabled': False}
    assert load_ros_parameters(path, 'plant_node', namespace='/a/b') == {'substeps': 5}
    with pytest.raises(ConfigError, match="'/boom/other/x'"):
        load_ros_parameters(path, 'x', namespace='/boom/other')


def test_later_sections_win_in_file_order(tmp_path: Path) -> None:
    path = write(tmp_path, """
/boom/plant_node:
  ros__parameters:
    substeps: 3
/**:
  ros__parameters:
    substeps: 4
""")
    assert load_ros_parameters(path, 'plant_node', namespace='/boom') == {'substeps': 4}


def test_nested_parameters_are_flattened(tmp_path: Path) -> None:
    path = write(tmp_path, 'n:\n  ros__parameters:\n    cbv:\n      p_crack: 2.0e7\n')
    assert load_ros_parameters(path, 'n') == {'cbv.p_crack': 2.0e7}


def test_dataclass_values_and_int_to_float(tmp_path: Path) -> None:
    path = write(tmp_path, """
plant_node:
  ros__parameters:
    pump_flow: 1
    substeps: 20
    enabled: false
    gains: [3, 4.5]
    limit: 0.5
""")
    params = load_dataclass(ExampleParams, path, 'plant_node')
    assert params == ExampleParams(
        pump_flow=1.0, substeps=20, enabled=False, gains=(3.0, 4.5), limit=0.5)
    assert isinstance(params.pump_flow, float)


@pytest.mark.parametrize(('body', 'key', 'fragment'), [
    ('pump_flw: 1.0', 'pump_flw', 'unknown parameter'),
    ('pump_flow: fast', 'pump_flow', 'expected a number'),
    ('pump_flow: .nan', 'pump_flow', 'finite'),
    ('substeps: 2.5', 'substeps', 'expected an integer'),
    ('enabled: 1', 'enabled', 'true or false'),
    ('gains: 3', 'gains', 'expected a list'),
    ('pump_flow: -1.0', 'pump_flow', 'must be positive'),
])
def test_errors_name_file_and_key(tmp_path: Path, body: str, key: str, fragment: str) -> None:
    path = write(tmp_path, f'plant_node:\n  ros__parameters:\n    {body}\n')
    with pytest.raises(ConfigError) as info:
        load_dataclass(ExampleParams, path, 'plant_node')
    assert info.value.key == key
    assert fragment in info.value.message
    line = str(info.value)
    assert str(path) in line and key in line and '\n' not in line


def test_malformed_yaml_and_missing_file(tmp_path: Path) -> None:
    path = write(tmp_path, 'plant_node:\n  ros__parameters: [unclosed\n')
    with pytest.raises(ConfigError, match='malformed YAML at line'):
        load_ros_parameters(path, 'plant_node')
    with pytest.raises(ConfigError, match='cannot read file'):
        load_ros_parameters(tmp_path / 'absent.yaml', 'plant_node')
    with pytest.raises(ConfigError, match='top level must be a mapping'):
        load_ros_parameters(write(tmp_path, '- 1\n- 2\n'), 'plant_node')


def test_base_instance_supplies_defaults() -> None:
    base = ExampleParams(substeps=7)
    params = dataclass_from_parameters(ExampleParams, {'label': 'x'}, base=base)
    assert params.substeps == 7 and params.label == 'x'
