"""ControllerParams validation and the shipped controller_node.yaml."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from boomstab_controller.core.params import (
    ControllerParams,
    default_params_path,
    load_controller_params,
)
from boomstab_middleware.paramfile import ConfigError


def test_defaults_are_valid_and_documented() -> None:
    params = ControllerParams()
    assert params.mode == 'fuzzy_pd'
    assert params.command_headroom == 1.0


def test_shipped_file_loads_and_is_the_tuned_operating_point() -> None:
    # The code defaults are the untuned starting point (no headroom, prototype gains); the
    # shipped file is what `boomstab tune` chose, so the two differ on purpose.
    shipped = load_controller_params()
    assert default_params_path().name == 'controller_node.yaml'
    assert isinstance(shipped, ControllerParams)
    assert 0.0 < shipped.command_headroom <= 1.0
    assert shipped.kd_max <= 0.0 and shipped.kp_max <= 0.0  # negative gains: docs/tuning.md


def test_every_shipped_value_has_unit_and_source_comment() -> None:
    text = default_params_path().read_text(encoding='utf-8')
    body = text.split('ros__parameters:', 1)[1]
    entries = [line for line in body.splitlines() if re.match(r'^\s+\w+:', line)]
    assert {line.split(':')[0].strip() for line in entries} == {
        field.name for field in dataclasses.fields(ControllerParams)}
    for line in entries:
        assert '#' in line, line
        comment = line.split('#', 1)[1]
        assert ';' in comment and ('Source' in comment or 'seed' in comment), line


@pytest.mark.parametrize(('changes', 'field'), [
    ({'mode': 'fuzzy'}, 'mode'),
    ({'kp_min': 10.0, 'kp_max': -100.0}, 'kp_max'),
    ({'kp_min': -50.0, 'kp_max': -10.0}, 'kp_max'),
    ({'kd_min': 1.0, 'kd_max': 0.5}, 'kd_max'),
    ({'kd_min': -1.0, 'kd_max': 5.0}, 'kd_max'),
    ({'command_headroom': 0.0}, 'command_headroom'),
    ({'command_headroom': 1.2}, 'command_headroom'),
    ({'correction_limit': 0.0}, 'correction_limit'),
    ({'correction_limit': 2.5}, 'correction_limit'),
    ({'stale_timeout_s': 0.0}, 'stale_timeout_s'),
    ({'kd_fixed': float('nan')}, 'kd_fixed'),
    ({'kp_max': float('-inf')}, 'kp_max'),
])
def test_invalid_values_name_their_field(changes: dict[str, object], field: str) -> None:
    with pytest.raises(ValueError, match=f'^{field}: '):
        ControllerParams(**changes)  # type: ignore[arg-type]


def test_signed_ranges_that_keep_their_sign_are_valid() -> None:
    ControllerParams(kp_min=0.0, kp_max=100.0, kd_min=0.0, kd_max=5.0)  # the seed's scheme
    ControllerParams(kp_min=-10.0, kp_max=-100.0, kd_min=-1.0, kd_max=-1.0)
    swept = dataclasses.replace(ControllerParams(), kd_max=-5.0, command_headroom=0.8)
    assert swept.kd_max == -5.0 and swept.command_headroom == 0.8
    with pytest.raises(ValueError, match=r'^command_headroom'):
        dataclasses.replace(swept, command_headroom=-0.8)


def write(tmp_path: Path, body: str) -> Path:
    path = tmp_path / 'controller.yaml'
    path.write_text('controller_node:\n  ros__parameters:\n' + body, encoding='utf-8')
    return path


def test_file_values_override_defaults(tmp_path: Path) -> None:
    params = load_controller_params(write(tmp_path, '    mode: pd\n    kd_fixed: -1.5\n'))
    assert params.mode == 'pd' and params.kd_fixed == -1.5
    assert params.kp_max == ControllerParams().kp_max


def test_file_errors_name_the_key(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"key 'command_headroom'"):
        load_controller_params(write(tmp_path, '    command_headroom: 1.5\n'))
    with pytest.raises(ConfigError, match=r"key 'kp_gain'.*unknown parameter"):
        load_controller_params(write(tmp_path, '    kp_gain: 1.0\n'))
    with pytest.raises(ConfigError, match=r"key 'kd_max'"):
        load_controller_params(write(tmp_path, '    kd_max: fast\n'))
    with pytest.raises(ConfigError, match='cannot read'):
        load_controller_params(tmp_path / 'missing.yaml')
