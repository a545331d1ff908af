"""One machine (issue 9 item 4): the shipped files define it, and every runner runs it.

``ros2 run`` with the shipped parameter files (here: the three nodes as processes over DDS,
controller ``mode:=off``), the in-process lab (``boomstab compare``/``tune``: the shipped
knobs of ``off``) and ``boomstab sim`` (``run_closed_loop`` without a controller) must give the
same no-control trace, and the bringup must not hand the nodes any valve or estimator change.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from nodes_support import NodeLauncher, read_observations  # type: ignore[import-not-found]

from boomstab_bringup.bringup import BringupOptions, node_specs
from boomstab_controller.core import load_controller_params
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.experiments import LoopSetup, run_knobs
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.scenario import load_scenario

SCENARIO = """name: one_machine
duration_s: 0.8
command:
  - {t: 0.0, u: 0.0}
  - {t: 0.1, u: 1.0}
  - {t: 0.4, u: 0.0}
  - {t: 0.55, u: -1.0}
  - {t: 0.7, u: 0.0}
"""


@pytest.fixture(scope='module')
def scenario_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp('one_machine') / 'one_machine.yaml'
    path.write_text(SCENARIO, encoding='utf-8')
    return path


def test_bringup_hands_the_nodes_no_valve_or_estimator_change(tmp_path: Path) -> None:
    specs = {spec.name: ' '.join(spec.argv) for spec in node_specs(
        BringupOptions(out=tmp_path), bag=tmp_path / 'bag')}
    for name in ('valve_max_flow_m3s', 'operator_to_valve_gain'):
        assert name not in specs['plant_node'] and name not in specs['estimator_node'], name


@pytest.mark.slow
def test_no_control_trace_is_the_same_in_every_runner(module_launcher: NodeLauncher,
                                                      scenario_file: Path) -> None:
    out = module_launcher.workdir / 'observed.jsonl'
    module_launcher.observer(out, '--recorder')
    module_launcher.node('estimator_node')
    module_launcher.node('controller_node', '-p', 'mode:="off"', console_script=True)
    plant = module_launcher.node('plant_node', '-p', f'scenario_file:={scenario_file}')
    assert plant.wait(timeout=120) == 0, plant.stderr()
    observed = read_observations(out)
    stamps = sorted(observed['/clock'])
    p1_nodes = np.array([observed['truth/chamber/piston/pressure'][s]['fluid_pressure']
                         for s in stamps])
    u_nodes = np.array([observed['valve/command'][s]['command'] for s in stamps])

    scenario = load_scenario(scenario_file)
    sim = run_closed_loop(scenario, plant_params=load_plant_params())  # boomstab sim, off
    lab = run_knobs(LoopSetup.load(scenario_file), LoopSetup.load(
        scenario_file).shipped_knobs('off'))  # boomstab compare / tune, off
    headroom = load_controller_params().command_headroom
    assert len(stamps) == sim.t.size == lab.t.size
    # The shipped operator mapping is part of the machine; off applies it like every mode.
    np.testing.assert_allclose(u_nodes, lab['u_valve'], rtol=0, atol=1e-12)
    np.testing.assert_allclose(lab['u_valve'], headroom * sim['u_valve'], rtol=0, atol=1e-12)
    np.testing.assert_allclose(p1_nodes, lab['p_chamber_piston'], rtol=1e-9, atol=1e-3)
    if headroom == 1.0:
        np.testing.assert_array_equal(lab['p_chamber_piston'], sim['p_chamber_piston'])
    assert np.ptp(p1_nodes) > 1e6  # Pa: the boom really moved
