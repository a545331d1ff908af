from __future__ import annotations

from pathlib import Path

import pytest

from boomstab_bringup.cli import main
from boomstab_estimator.core import EstimatorParams, load_estimator_params
from boomstab_lab.commands.ranges import grid_scenarios


def test_grid_covers_both_signs_and_never_runs_into_an_end_stop():
    params = EstimatorParams()
    runs = grid_scenarios(levels=(0.25, 1.0), positions=(0.0, 0.5, 1.0), mass_scales=(1.0, 1.5),
                          hold_s=3.0, estimator_params=params)
    commands = {scenario.command[1].u for scenario, _ in runs}
    assert commands == {0.25, -0.25, 1.0, -1.0}
    assert {scenario.mass_scale for scenario, _ in runs} == {1.0, 1.5}
    for scenario, x0 in runs:
        step = scenario.command[1]
        hold = scenario.command[2].t - step.t
        area = params.piston_area_m2 if step.u > 0 else params.rod_side_area_m2
        end = x0 + hold * params.valve_max_flow_m3s * step.u / area
        assert 0.0 < end < params.stroke_m
        assert hold <= 3.0
    # Fully retracted start cannot retract; fully extended cannot extend (10 mm margin each).
    assert len(runs) < 2 * 3 * 2 * 2


def test_bad_grid_values_are_rejected():
    with pytest.raises(ValueError, match='levels'):
        grid_scenarios(levels=(1.5,), positions=(0.5,), mass_scales=(1.0,), hold_s=1.0,
                       estimator_params=EstimatorParams())
    with pytest.raises(ValueError, match='positions'):
        grid_scenarios(levels=(1.0,), positions=(2.0,), mass_scales=(1.0,), hold_s=1.0,
                       estimator_params=EstimatorParams())


def test_command_writes_a_loadable_ranges_file(tmp_path: Path, capsys):
    out = tmp_path / 'ranges.yaml'
    status = main(['ranges', '--out', str(out), '--levels', '1', '--positions', '0.5',
                   '--mass-scales', '1', '--hold', '0.5'])
    assert status == 0
    text = out.read_text(encoding='utf-8')
    assert '2 uncontrolled runs' in text
    params = load_estimator_params(overlays=(out,))
    assert params.x_error_min_m < 0 < params.x_error_max_m
    assert params.dx_error_min_m_s < 0 < params.dx_error_max_m_s
    # The full-scale step's transient is far above the noise floor: sub-mm to mm ranges.
    assert 1e-5 < params.x_error_max_m < 1e-2
    assert 'wrote' in capsys.readouterr().out


def test_command_rejects_a_bad_level(tmp_path: Path):
    assert main(['ranges', '--out', str(tmp_path / 'r.yaml'), '--levels', '2']) == 2
    assert not (tmp_path / 'r.yaml').exists()
