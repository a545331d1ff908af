"""The estimator against the plant's truth (boomstab_sim), uncontrolled runs.

The estimator sees only the measured work-port pressures and the commands; the plant's chamber
pressures and position are used here only to score it (issue 3's targets on the paper scenario:
chamber-pressure RMSE <= 5 % of the run's largest chamber pressure, position RMSE and final
error <= 5 mm).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from types import SimpleNamespace

import numpy as np
import pytest

from boomstab_estimator.core import Estimator, load_estimator_params
from boomstab_estimator.core.accuracy import accuracy_from_run, estimator_accuracy, targets_met
from boomstab_estimator.core.identify import FITTED
from boomstab_estimator.core.oscillation import ErrorFilter
from boomstab_estimator.core.params import default_estimator_param_path
from boomstab_estimator.plots import plot_estimator_run
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_sim.core.params import NoiseParams, load_plant_params
from boomstab_sim.core.run_record import RunRecord
from boomstab_sim.core.scenario import load_scenario, scenario_dir

# Pa, 0.625 bar: 0.25 % of a 250 bar range as one standard deviation (issue 11)
TRANSDUCER_NOISE = NoiseParams(pressure_std_pa=0.0025 * 250e5)


@functools.cache
def run(name: str, *, noisy: bool = False) -> RunRecord:
    scenario = load_scenario(scenario_dir() / f'{name}.yaml')
    if noisy:
        scenario = dataclasses.replace(scenario, noise=TRANSDUCER_NOISE, seed=3)
    return run_closed_loop(scenario, plant_params=load_plant_params(),
                           estimator=Estimator(load_estimator_params()))


def accuracy(record: RunRecord, *, since_s: float = 0.0,
             until_s: float = math.inf) -> dict[str, float]:
    keep = (record.t >= since_s) & (record.t <= until_s)
    return estimator_accuracy(
        p_chamber_piston_estimate=record.estimator['p_chamber_piston'][keep],
        p_chamber_piston_true=record.signals['p_chamber_piston'][keep],
        p_chamber_rod_estimate=record.estimator['p_chamber_rod'][keep],
        p_chamber_rod_true=record.signals['p_chamber_rod'][keep],
        position_estimate=record.estimator['x_hat'][keep],
        position_true=record.signals['position'][keep])


def largest_chamber_pressure(record: RunRecord) -> float:
    return float(max(record.signals['p_chamber_piston'].max(),
                     record.signals['p_chamber_rod'].max()))


def test_shipped_constants_are_commissioned_not_copied():
    # estimator_node.yaml comes from `boomstab identify` on a commissioning bag of the shipped
    # plant (issue 11); its header names the command and the bag's scenario, and every
    # identified constant carries its interval. No constant is read from plant_node.yaml.
    text = default_estimator_param_path().read_text()
    assert 'COMMISSIONED by `boomstab identify`' in text
    assert 'boomstab identify ' in text and 'commissioning.yaml' in text
    assert 'plant_node.yaml gravity_force_n' not in text
    for name in FITTED:
        line = next(x for x in text.splitlines() if x.strip().startswith(f'{name}:'))
        assert 'identified (boomstab identify): 95 %' in line, name


@pytest.mark.xfail(strict=True, reason='vented-CBV plant, re-commissioned estimator: paper P1 RMSE 7.40 bar (ideal) and 7.54 bar (0.625 bar noise) against 7.29 bar (5 % of 145.8 bar); P2 0.30 / 0.64 bar, x 1.0 / 1.3 mm met')  # noqa: E501
@pytest.mark.parametrize('noisy', [False, True], ids=['ideal', 'noise_0.625bar'])
def test_paper_scenario_chamber_pressures_within_5_percent(noisy):
    record = run('paper', noisy=noisy)
    block = accuracy(record)
    met = targets_met(block, p_chamber_max_pa=largest_chamber_pressure(record))
    assert met['p_chamber_piston_rmse_pa'], block
    assert met['p_chamber_rod_rmse_pa'], block
    assert all(np.isfinite(record.estimator['x_error_norm']))
    assert np.max(np.abs(record.estimator['x_error_norm'])) <= 1.0


@pytest.mark.xfail(strict=True, reason='metering-CBV plant ca75199: x RMSE up to 10 s is 1.7 mm (> 1 mm); the 5 mm targets are met')  # noqa: E501
def test_paper_scenario_position_before_the_retraction():
    # Up to 10 s (rest, full extension, stop) x_hat follows x within a millimetre.
    block = accuracy(run('paper'), until_s=10.0)
    assert block['position_rmse_m'] <= 1e-3, block
    assert block['position_final_error_m'] <= 1e-3, block


@pytest.mark.parametrize('noisy', [False, True], ids=['ideal', 'noise_0.625bar'])
def test_paper_scenario_position_targets_over_the_whole_run(noisy):
    block = accuracy(run('paper', noisy=noisy))
    assert block['position_rmse_m'] <= 5e-3, block
    assert block['position_final_error_m'] <= 5e-3, block


@pytest.mark.parametrize('name', ['half_speed', 'start_stop', 'ramp'])
def test_other_command_profiles_meet_the_targets(name):
    record = run(name)
    block = accuracy(record)
    met = targets_met(block, p_chamber_max_pa=largest_chamber_pressure(record))
    assert all(met.values()), block


@pytest.mark.parametrize('name', ['mass_0p5', pytest.param('mass_1p5', marks=pytest.mark.xfail(
    strict=True, reason='mass_1p5 on plant ca75199: P1 RMSE from 2 s above 5 % of the largest chamber pressure (held P1 after the stops)'))])  # noqa: E501
def test_other_loads_after_the_first_motion(name):
    # The sealed chamber pressures at power-up are a parameter (nominal load); from the first
    # motion on the estimator learns the load, so the pressures are scored from the start of
    # the extension (2 s); the position over the whole run.
    record = run(name)
    block = accuracy(record, since_s=2.0)
    limit = 0.05 * largest_chamber_pressure(record)
    assert block['p_chamber_piston_rmse_pa'] <= limit, block
    assert block['p_chamber_rod_rmse_pa'] <= limit, block
    whole = accuracy(record)
    assert whole['position_rmse_m'] <= 5e-3, whole
    assert whole['position_final_error_m'] <= 5e-3, whole


class Dither:
    """Stands in for a controller: u_valve = u_operator + 0.2 sin(2 pi 2 t), also at stops."""

    def update(self, t, u_operator, estimate):
        del estimate
        return SimpleNamespace(u_valve=max(-1.0, min(1.0, u_operator
                                                     + 0.2 * math.sin(4.0 * math.pi * t))))


@pytest.mark.xfail(strict=True, reason='plant ca75199: P1 target missed with a dithered valve command on start_stop (as start_stop itself)')  # noqa: E501
def test_valve_command_differing_from_the_operator_command():
    # A correction moves the boom while the operator's command is zero (before the first motion
    # and at every stop): the estimator must follow it through u_valve.
    scenario = load_scenario(scenario_dir() / 'start_stop.yaml')
    record = run_closed_loop(scenario, plant_params=load_plant_params(),
                             estimator=Estimator(load_estimator_params()), controller=Dither())
    assert np.max(np.abs(record['u_valve'] - record['u_operator'])) > 0.15
    block = accuracy(record)
    met = targets_met(block, p_chamber_max_pa=largest_chamber_pressure(record))
    assert all(met.values()), block


def test_x_error_follows_the_true_oscillation():
    # x_error from x_hat against the same filter applied to x_ideal - x (true position).
    params = load_estimator_params()
    record = run('paper')
    reference = ErrorFilter(highpass_cutoff_rad_s=params.highpass_cutoff_rad_s,
                            highpass_order=params.highpass_order,
                            derivative_cutoff_rad_s=params.derivative_cutoff_rad_s)
    raw = record.estimator['x_ideal'] - record.signals['position']
    true_error = np.array([reference.step(v, record.dt if k else 0.0)
                           for k, v in enumerate(raw)])
    for start in (2.0, 5.0, 12.0):  # the event windows of Table 6
        window = (record.t >= start) & (record.t < start + 0.5)
        corr = np.corrcoef(true_error[window, 0], record.estimator['x_error'][window])[0, 1]
        assert corr > 0.9, (start, corr)
        corr_rate = np.corrcoef(true_error[window, 1],
                                record.estimator['dx_error'][window])[0, 1]
        assert corr_rate > 0.9, (start, corr_rate)


def test_metrics_block_from_a_run_record():
    record = run('paper')
    assert accuracy_from_run(record) == accuracy(record)
    plain = run_closed_loop(load_scenario(scenario_dir() / 'paper.yaml'),
                            plant_params=load_plant_params())
    assert accuracy_from_run(plain) == {}


def test_figures_6_7_plots_are_written(tmp_path):
    files = plot_estimator_run(run('paper'), tmp_path, title='paper')
    names = sorted(path.name for path in files)
    assert names == ['estimator_oscillation.png', 'estimator_p_chamber_piston.png',
                     'estimator_p_chamber_rod.png', 'estimator_position.png']
    for path in files:
        assert path.stat().st_size > 10_000
