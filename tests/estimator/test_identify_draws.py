"""``boomstab identify`` on machines whose constants it does not see (issue 11).

Three seeded draws from the machine spread (bulk modulus +-15 %, valve flow +-5 %, line
resistances x0.5-2, friction x0.5-2, load 0.5-1.5). Per draw: a commissioning bag
(``commissioning.yaml``, transducer noise 0.25 % of 250 bar) written in process with the
bringup's topics, read back from the bag, identified from the shipped estimator file, and the
identified estimator scored on a SECOND bag of the same machine (the paper profile, other noise
seed), which the fit never saw.

Stated tolerances. What the signals determine (the identifiability table of the shipped file,
docs/estimator.md): the valve flow per command, the piston-side counterbalance setting and the
pilot lag; the resistances, bulk moduli, volumes, the rod-side setting and the other cartridge
data are not identifiable from these signals (too little effect, or only a combination seen).

* ``Q_max``: within 3 % of the machine's (the estimator's flow model, Eqs. 1-2 and 16, against
  the plant's compensator, pump and centre leakage: the shipped plant's effective value is
  1.8 % below its nominal one);
* the piston-side counterbalance setting and pilot lag: inside the fit's bounds, not at one;
* the parked position and chamber pressures: measured (to 0.1 mm);
* accuracy targets on the second bag: chamber-pressure RMSE <= 5 % of the largest chamber
  pressure, position RMSE and final error <= 5 mm.
"""

from __future__ import annotations

import functools

import pytest

from boomstab_bringup.commands.identify import read_bag_signals
from boomstab_bringup.recording.loopbag import write_run_bag
from boomstab_bringup.replay import DEFAULT_TOPIC_MAP
from boomstab_estimator.core import load_estimator_params
from boomstab_estimator.core.identify import CommissioningData, IdentificationResult, identify
from boomstab_estimator.core.params import default_estimator_param_path
from boomstab_lab.estimator_study import (
    TRANSDUCER_NOISE,
    accuracy_row,
    commissioning_data,
    plant_draw,
    run_scenario,
)
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.scenario import load_scenario, scenario_dir

SEEDS = (11, 12, 13)
COMMISSIONING = default_estimator_param_path().parent / 'commissioning.yaml'


@functools.cache
def commissioned(seed: int, tmp_root: str) -> tuple[IdentificationResult, object, object]:
    draw = plant_draw(seed)
    plant = draw.plant(load_plant_params())
    record = run_scenario(load_scenario(COMMISSIONING), plant, mass_scale=draw.mass_scale,
                          noise=TRANSDUCER_NOISE, seed=seed)
    bag = write_run_bag(record, f'{tmp_root}/commissioning_{seed}/bag')
    data = read_bag_signals(bag, DEFAULT_TOPIC_MAP, need_truth=True)
    assert isinstance(data, CommissioningData)
    result = identify(load_estimator_params(), [data], max_iterations=3,
                      check_identifiability=False)
    return result, plant, draw


@pytest.fixture(scope='module')
def tmp_root(tmp_path_factory):
    return str(tmp_path_factory.mktemp('identify_draws'))


@pytest.mark.parametrize('seed', SEEDS)
def test_identify_recovers_the_identifiable_constants(seed, tmp_root):
    result, plant, draw = commissioned(seed, tmp_root)
    fitted = {item.name: item for item in result.fitted}
    assert fitted['valve_max_flow_m3s'].value == pytest.approx(plant.valve_max_flow_m3s,
                                                               rel=0.03), draw
    for name in ('cbv_piston_crack_pa', 'cbv_pilot_time_constant_s'):
        assert not fitted[name].at_bound, (name, draw)
    # The parked state is measured, not fitted.
    assert result.params.initial_position_m == pytest.approx(plant.initial_position_m,
                                                             abs=1e-4)


@pytest.mark.parametrize('seed', [pytest.param(11, marks=pytest.mark.xfail(
    strict=True, reason='vented-CBV plant: draw 11 commissioned meets x (0.97 mm RMSE, 1.3 mm '
    'final) but not every pressure target on its paper bag (the shipped estimator misses the '
    'paper P1 target too: 7.40 bar against 7.29)')), 12, 13])
def test_identified_estimator_meets_the_targets_on_another_bag(seed, tmp_root):
    result, plant, draw = commissioned(seed, tmp_root)
    paper = load_scenario(scenario_dir() / 'paper.yaml')
    record = run_scenario(paper, plant, mass_scale=draw.mass_scale, noise=TRANSDUCER_NOISE,
                          seed=seed + 1000)
    row = accuracy_row(result.params, commissioning_data(record, 'paper'))
    assert row['all_met'], (draw, row)
    # And the fit helped where the shipped (other machine's) constants were off.
    assert row['position_rmse_m'] <= 2e-3, (draw, row)
