"""``boomstab compare`` end to end, and Table 5 of the linearised closed loop."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from boomstab_bringup.cli import main
from boomstab_controller.core import Controller, ControllerParams
from boomstab_estimator.core import Estimator
from boomstab_lab.experiments import Knobs, LoopSetup, estimator_params_for
from boomstab_lab.poles import closed_loop_poles
from boomstab_sim.core import model as m
from boomstab_sim.core.calibration import OPERATING_POINT_S, run_open_loop
from boomstab_sim.core.linearize import dominant_pole_pair, linearize
from boomstab_sim.core.params import pack_params

FOUR_EVENTS = """name: four_events
duration_s: 3.6
command:
  - {t: 0.0, u: 0.0}
  - {t: 0.3, u: 1.0}
  - {t: 1.3, u: 0.0}
  - {t: 2.3, u: -1.0}
  - {t: 2.8, u: 0.0}
"""


def test_compare_writes_metrics_report_and_figures(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    scenario = tmp_path / 'four.yaml'
    scenario.write_text(FOUR_EVENTS)
    out = tmp_path / 'cmp'
    assert main(['compare', '--scenario', str(scenario), '--out', str(out), '--no-poles']) == 0
    metrics = json.loads((out / 'metrics.json').read_text())
    assert set(metrics['runs']) == {'off', 'pd', 'fuzzy_pd', 'pressure_feedback'}
    for mode, run in metrics['runs'].items():
        assert run['controller'] == mode
        assert [e['name'] for e in run['events']] == ['extend_start', 'extend_stop',
                                                      'retract_start', 'retract_stop']
        assert set(run) >= {'final_position_m', 'max_abs_valve_command', 'events'}
        assert run['max_abs_valve_command'] <= 1.0
        assert set(run['estimator']) >= {'position_rmse_m', 'p_chamber_piston_rmse_pa'}
    headroom = metrics['command_headroom']
    assert metrics['runs']['off']['max_abs_valve_command'] == pytest.approx(headroom)
    fuzzy = metrics['targets']['fuzzy_pd']
    assert set(fuzzy['events']) == {'extend_start', 'extend_stop', 'retract_start',
                                    'retract_stop'}
    assert fuzzy['events']['extend_start']['overshoot_target_pct'] == pytest.approx(17.43,
                                                                                    abs=0.01)
    report = (out / 'report.md').read_text()
    for text in ('Table 6', '54.5', '45.0', '0.73', '0.49', 'fixed-gain PD', 'fuzzy PD',
                 'load-pressure feedback', 'never worse than off'):
        assert text in report
    assert ('All paper targets met' in report) == fuzzy['all_met']
    # Every event's reduction is in the report with its mark, for every controller.
    for mode in ('pd', 'fuzzy_pd', 'pressure_feedback'):
        for event in metrics['targets'][mode]['events'].values():
            for metric in ('overshoot', 'settling'):
                mark = 'met' if event[f'{metric}_met'] else '**MISSED**'
                assert f'{event[f"{metric}_reduction_pct"]:.1f} % ({mark})' in report
    for png in ('fig15_chamber_pressure.png', 'fig16_velocity.png', 'fig17_kp.png',
                'fig18_kd.png'):
        assert (out / png).read_bytes()[:4] == b'\x89PNG'
        assert f'({png})' in report
    assert 'Table 6' in capsys.readouterr().out


def test_uncontrolled_loop_poles_match_the_plant_linearisation() -> None:
    """The discrete loop with ``off`` has the plant's dominant pair (continuous, poles.py)."""
    setup = LoopSetup.load()
    knobs = Knobs(mode='off', command_headroom=1.0)
    plant = setup.plant_params
    loop = closed_loop_poles(setup.scenario, plant_params=plant,
                             estimator=Estimator(estimator_params_for(
                                 setup.estimator_params, knobs)),
                             controller_params=ControllerParams(mode='off'))
    _, states, _ = run_open_loop(plant, setup.scenario)
    index = round(OPERATING_POINT_S / 1e-3)
    lin = linearize(states[index], 1.0, pack_params(plant))
    pair = dominant_pole_pair(lin, spool_wn_rad_s=plant.spool_wn_rad_s)
    assert loop.t_operating_s == pytest.approx(OPERATING_POINT_S)
    # The poppets the plant holds on a stop there (piston side seated, rod side at full
    # stroke) are held fixed, not differentiated across the stop.
    held = m.states_held_on_stop(states[index], 1.0, pack_params(plant))
    assert set(held) == {m.S_Y1, m.S_DY1, m.S_Y2, m.S_DY2}
    assert loop.held_states == tuple(m.STATE_NAMES[j] for j in sorted(held))
    assert loop.imag == pytest.approx(pair.imag, rel=0.02)
    assert loop.real == pytest.approx(pair.real, rel=0.05)
    # Stable apart from integrators (position, x_ideal): |s| ~ 0 up to finite-difference noise.
    assert all(p.real < 1e-3 for p in loop.poles)


def test_frozen_gains_are_the_schedule_at_the_operating_point() -> None:
    setup = LoopSetup.load()
    knobs = Knobs(mode='fuzzy_pd', kp_max=-50.0, kd_max=-2.0)
    scenario = setup.scenario
    params = ControllerParams(mode='fuzzy_pd', kp_min=0.0, kp_max=-50.0, kd_min=0.0,
                              kd_max=-2.0)
    with_control = closed_loop_poles(scenario, plant_params=setup.plant_params,
                                     estimator=Estimator(estimator_params_for(
                                         setup.estimator_params, knobs)),
                                     controller_params=params)
    assert -50.0 <= with_control.kp < 0.0 and -2.0 <= with_control.kd < 0.0
    kp, kd = Controller(params).scheduled_gains([with_control.x_error_norm],
                                                [with_control.dx_error_norm])
    assert with_control.kp == pytest.approx(float(kp[0]), rel=1e-12)
    assert with_control.kd == pytest.approx(float(kd[0]), rel=1e-12)
    without = closed_loop_poles(scenario, plant_params=setup.plant_params,
                                estimator=Estimator(estimator_params_for(
                                    setup.estimator_params, knobs)),
                                controller_params=ControllerParams(mode='off'))
    assert without.kp == 0.0 and without.kd == 0.0
    assert (with_control.real, with_control.imag) != (without.real, without.imag)


@pytest.mark.parametrize('mode', ['pd', 'pressure_feedback'])
def test_sim_runs_every_controlled_mode_on_the_shipped_files(tmp_path: Path, mode: str) -> None:
    scenario = tmp_path / 'short.yaml'
    scenario.write_text('name: short\nduration_s: 1.2\ncommand: [{t: 0.0, u: 0.0}, '
                        '{t: 0.2, u: 1.0}, {t: 0.8, u: 0.0}]\n')
    out = tmp_path / mode
    assert main(['sim', '--scenario', str(scenario), '--controller', mode, '--no-plots',
                 '--out', str(out)]) == 0
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['controller'] == mode
    assert metrics['max_abs_valve_command'] <= 1.0
