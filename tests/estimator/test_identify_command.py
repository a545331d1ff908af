"""``boomstab identify`` / ``ranges --bags`` / ``sim`` bags: the command-line side (issue 11).

Short in-process runs written as real MCAP bags by ``write_run_bag`` (the bringup's topics).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from boomstab_bringup.cli import main
from boomstab_bringup.commands.identify import BagInputError, read_bag_signals
from boomstab_bringup.recording.loopbag import read_loop_bag, write_run_bag
from boomstab_bringup.replay import DEFAULT_TOPIC_MAP
from boomstab_estimator.core import load_estimator_params
from boomstab_estimator.core.identify import (
    CommissioningData,
    autocorrelation_inflation,
    equation_error_start,
)
from boomstab_estimator.core.param_text import rewrite_parameters
from boomstab_estimator.core.params import default_estimator_param_path
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.scenario import CommandStep, Scenario

SHORT = Scenario(name='short', duration_s=2.0, command=(
    CommandStep(t=0.0, u=0.0), CommandStep(t=0.3, u=1.0), CommandStep(t=0.8, u=0.0),
    CommandStep(t=1.2, u=-0.5), CommandStep(t=1.6, u=0.0)))


@pytest.fixture(scope='module')
def short_bag(tmp_path_factory):
    record = run_closed_loop(SHORT, plant_params=load_plant_params())
    return write_run_bag(record, tmp_path_factory.mktemp('short') / 'bag'), record


def test_bag_signals_follow_the_lockstep_convention(short_bag):
    bag, record = short_bag
    data = read_bag_signals(bag, DEFAULT_TOPIC_MAP, need_truth=True)
    assert isinstance(data, CommissioningData)
    np.testing.assert_array_equal(data.p_work_extend, record.signals['p_work_extend'])
    np.testing.assert_array_equal(data.position, record.signals['position'])
    # The estimator gets the valve command sent BEFORE its sample (the valve answers it).
    np.testing.assert_array_equal(data.u_valve[1:], record.signals['u_valve'][:-1])
    assert data.u_valve[0] == 0.0


def test_equation_error_start_finds_the_valve_flow(short_bag):
    bag, _record = short_bag
    data = read_bag_signals(bag, DEFAULT_TOPIC_MAP, need_truth=True)
    plant = load_plant_params()
    start = equation_error_start(load_estimator_params(), [data])
    # Travel against the integrated spool: the hose and chamber compressions are left out,
    # so a few per cent low on a short run (the output-error fit removes the rest).
    assert start['valve_max_flow_m3s'] == pytest.approx(plant.valve_max_flow_m3s, rel=0.04)


def test_identify_names_a_missing_topic_and_exits_2(short_bag, tmp_path, capsys):
    bag, _record = short_bag
    topics = tmp_path / 'map.yaml'
    topics.write_text('truth:\n  position: {topic: /rig/lvdt, type: std_msgs/msg/Float64}\n')
    status = main(['identify', str(bag), '--out', str(tmp_path / 'e.yaml'), '--topics',
                   str(topics)])
    err = capsys.readouterr().err.strip()
    assert status == 2
    assert len(err.splitlines()) == 1
    assert '/rig/lvdt' in err and 'position' in err
    assert not (tmp_path / 'e.yaml').exists()


def test_identify_rejects_an_unreadable_bag(tmp_path, capsys):
    status = main(['identify', str(tmp_path / 'nothing'), '--out', str(tmp_path / 'e.yaml')])
    assert status == 2
    assert 'nothing' in capsys.readouterr().err


def test_bags_of_other_rates_are_held_onto_the_pressure_grid(short_bag, tmp_path):
    # A rig logging the LVDT at a tenth of the pressure rate: the fit still gets every sample.
    _bag, record = short_bag
    thin = dataclasses.replace(record, t=record.t[::10],
                               signals={k: v[::10] for k, v in record.signals.items()})
    bag = write_run_bag(thin, tmp_path / 'thin')
    data = read_bag_signals(bag, DEFAULT_TOPIC_MAP, need_truth=True)
    assert isinstance(data, CommissioningData)
    assert len(data.t) == len(thin.t)
    with pytest.raises(BagInputError, match='/boom/truth/boom_state'):
        read_bag_signals(bag, dataclasses.replace(DEFAULT_TOPIC_MAP, truth={
            **DEFAULT_TOPIC_MAP.truth,
            'position': dataclasses.replace(DEFAULT_TOPIC_MAP.truth['position'],
                                            type='std_msgs/msg/Float64')}), need_truth=True)


def test_identify_writes_a_loadable_file_with_intervals_and_a_plot(short_bag, tmp_path):
    bag, _record = short_bag
    out = tmp_path / 'estimator_node.yaml'
    status = main(['identify', str(bag), '--out', str(out), '--max-iterations', '1',
                   '--no-identifiability', '--fit', 'valve_max_flow_m3s,r_trans_extend_pa_s_m3'])
    assert status == 0
    text = out.read_text()
    assert text.startswith('# Estimator parameters')
    assert 'COMMISSIONED by `boomstab identify`' in text
    line = next(x for x in text.splitlines() if x.strip().startswith('valve_max_flow_m3s:'))
    assert 'identified (boomstab identify): 95 %' in line
    params = load_estimator_params(out)
    assert params.valve_max_flow_m3s == pytest.approx(load_plant_params().valve_max_flow_m3s,
                                                      rel=0.02)
    pngs = list(tmp_path.glob('estimator_node_*.png'))  # named after the bag's folder
    assert len(pngs) == 1 and pngs[0].stat().st_size > 10_000


def test_ranges_from_bags_into_a_full_file(short_bag, tmp_path):
    bag, _record = short_bag
    target = tmp_path / 'estimator_node.yaml'
    target.write_text(default_estimator_param_path().read_text())
    assert main(['ranges', '--bags', str(bag), '--into', str(target)]) == 0
    params = load_estimator_params(target)
    shipped = load_estimator_params()
    assert params.x_error_min_m < 0 < params.x_error_max_m
    assert params.x_error_max_m != shipped.x_error_max_m  # rewritten from the bag
    assert params.valve_max_flow_m3s == shipped.valve_max_flow_m3s  # nothing else touched
    assert '# --- normalisation ranges: Written by `boomstab ranges --bags`' in target.read_text()


def test_sim_writes_a_bag_with_the_bringup_topics_and_the_estimator_block(tmp_path):
    scenario = tmp_path / 'short.yaml'
    scenario.write_text('name: short\nduration_s: 1.0\ncommand:\n  - {t: 0.0, u: 0.0}\n'
                        '  - {t: 0.2, u: 1.0}\n  - {t: 0.6, u: 0.0}\n')
    out = tmp_path / 'run'
    assert main(['sim', '--scenario', str(scenario), '--out', str(out), '--no-plots',
                 '--noise-std-bar', '0.625']) == 0
    metrics = json.loads((out / 'metrics.json').read_text())
    assert set(metrics['estimator']) == {'p_chamber_piston_rmse_pa', 'p_chamber_rod_rmse_pa',
                                         'position_rmse_m', 'position_final_error_m'}
    loop = read_loop_bag(out / 'bag')
    assert len(loop.t) == 1001
    for name in ('p_work_extend', 'p_work_retract', 'p_chamber_piston', 'p_chamber_rod',
                 'position', 'u_operator', 'u_valve'):
        assert np.all(np.isfinite(loop.signals[name])), name
    assert np.all(np.isfinite(loop.estimator['x_hat']))


def test_rewrite_parameters_keeps_the_layout_and_refuses_unknown_keys():
    text = ('# old header\n/**/estimator_node:\n  ros__parameters:\n'
            '    a_m: 1.0  # m, x\n    b: 2\n')
    new = rewrite_parameters(text, {'a_m': (0.5, 'm, new')}, header=['new header'])
    assert new.splitlines()[0] == '# new header'
    assert 'a_m: 0.5' in new and '# m, new' in new and '    b: 2' in new
    with pytest.raises(ValueError, match='c_m'):
        rewrite_parameters(text, {'c_m': (1.0, '')})


def test_autocorrelation_inflation_of_white_and_smooth_residuals():
    rng = np.random.default_rng(0)
    white = rng.standard_normal(20000)
    assert autocorrelation_inflation(white) == pytest.approx(1.0, abs=0.05)
    smooth = np.cumsum(white) * 0.01 + np.sin(np.linspace(0, 20, 20000))
    assert autocorrelation_inflation(smooth) > 100.0
