"""The supervision raises no false alarm on a healthy run.

Every shipped scenario, fuzzy PD, no fault: not one step falls back after step 0. The
thresholds were measured on the training suite (drift at rest: boomstab_lab.rest_envelope;
noise statistic and range-floor rejections under the 0.625 bar transducer model:
boomstab_lab.noise_floor) and are checked here on every shipped scenario. The paper
scenario with 0.5 bar of transducer noise does not fall back either: its rejections below the
estimator's range floor while a port sits at the tank are noise-floor runs, shorter than 10.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from boomstab_lab.faultloop import run_faulty_chain, shipped_cores
from boomstab_sim.core.params import NoiseParams
from boomstab_sim.core.scenario import load_scenario, scenario_dir

SCENARIOS = [p.name for p in sorted(scenario_dir().glob('*.yaml'))]


@pytest.mark.slow
@pytest.mark.parametrize('name', SCENARIOS)
def test_no_fallback_without_a_fault(name: str) -> None:
    run = run_faulty_chain(load_scenario(Path(scenario_dir()) / name), mode='fuzzy_pd',
                           cores=shipped_cores())
    assert 'sensor_drift' not in run.reasons
    assert not run.fallback[1:].any(), sorted(set(run.reasons))


@pytest.mark.slow
def test_half_a_bar_of_transducer_noise_on_paper_does_not_fall_back() -> None:
    scenario = dataclasses.replace(load_scenario(scenario_dir() / 'paper.yaml'),
                                   noise=NoiseParams(pressure_std_pa=0.5e5))
    run = run_faulty_chain(scenario, mode='fuzzy_pd', cores=shipped_cores())
    assert not run.fallback[1:].any(), sorted(set(run.reasons))
