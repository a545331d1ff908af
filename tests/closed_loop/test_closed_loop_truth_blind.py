"""The controlled loop sees only the work-port pressures: truth poisoned with NaN changes nothing.

The plant's sample carries truth (chamber pressures, position, velocity, spool, pump, true port
pressures) for evaluation only. Here every truth field of every sample is replaced by NaN before
the loop sees it; if the estimator or controller read any of them, NaN would spread into the
valve command (or the controller would fall back). The valve command, the estimator's and the
controller's records must be bit-identical to the normal run.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from boomstab_lab import closed_loop
from boomstab_lab.experiments import Knobs, LoopSetup, run_knobs
from boomstab_sim.core.plant import Plant, PlantSample
from boomstab_sim.core.scenario import load_scenario

SHORT = """name: truth_blind
duration_s: 2.5
command:
  - {t: 0.0, u: 0.0}
  - {t: 0.3, u: 1.0}
  - {t: 1.2, u: 0.0}
  - {t: 1.6, u: -1.0}
  - {t: 2.0, u: 0.0}
noise: {pressure_std_pa: 20000.0, filter_time_constant_s: 0.0}
seed: 3
"""

#: Every PlantSample field the loop may pass on: the time and the two measured port pressures.
VISIBLE = frozenset({'t', 'p_work_extend', 'p_work_retract'})


class TruthPoisonedPlant(Plant):
    """The real plant, but every truth field of its samples is NaN."""

    def sample(self, t: float | None = None) -> PlantSample:
        real = super().sample(t)
        poison = {f.name: math.nan for f in dataclasses.fields(PlantSample)
                  if f.name not in VISIBLE}
        return dataclasses.replace(real, **poison)


@pytest.mark.parametrize('mode', ['fuzzy_pd', 'pd', 'pressure_feedback'])
def test_loop_never_reads_truth(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                mode: str) -> None:
    path = tmp_path / 'short.yaml'
    path.write_text(SHORT)
    setup = LoopSetup.load(path)
    knobs = Knobs(mode=mode, kp_fixed=-50.0, kd_fixed=-2.0, kp_max=-50.0, kd_max=-3.0,
                  pressure_feedback_gain=-3e-7, pressure_feedback_corner_rad_s=50.0)
    normal = run_knobs(setup, knobs)
    monkeypatch.setattr(closed_loop, 'Plant', TruthPoisonedPlant)
    poisoned = run_knobs(setup, knobs)
    # The poisoning really happened: the recorded truth is NaN in the second run only.
    assert np.all(np.isnan(poisoned.signals['p_chamber_piston']))
    assert np.all(np.isnan(poisoned.signals['position']))
    assert np.all(np.isfinite(normal.signals['p_chamber_piston']))
    # The loop did act (a correction that is not identically zero, no fallback).
    assert np.max(np.abs(normal.controller['correction'])) > 1e-3
    assert not np.any(normal.controller['fallback'])
    np.testing.assert_array_equal(poisoned.signals['u_valve'], normal.signals['u_valve'])
    np.testing.assert_array_equal(poisoned.signals['p_work_extend'],
                                  normal.signals['p_work_extend'])
    for table in ('estimator', 'controller'):
        mine, theirs = getattr(normal, table), getattr(poisoned, table)
        assert set(mine) == set(theirs)
        for name in mine:
            np.testing.assert_array_equal(theirs[name], mine[name], err_msg=f'{table}.{name}')


def test_poisoned_plant_does_poison(tmp_path: Path) -> None:
    """The wrapper hides truth but keeps the measurements (guards the test above)."""
    path = tmp_path / 'short.yaml'
    path.write_text(SHORT)
    scenario = load_scenario(path)
    setup = LoopSetup.load(path)
    plant = TruthPoisonedPlant(setup.plant_params, noise=scenario.noise, seed=scenario.seed)
    sample = plant.sample()
    assert math.isfinite(sample.p_work_extend) and math.isfinite(sample.p_work_retract)
    hidden = [f.name for f in dataclasses.fields(PlantSample) if f.name not in VISIBLE]
    assert 'p_chamber_piston' in hidden and 'position' in hidden
    assert all(math.isnan(getattr(sample, name)) for name in hidden)
