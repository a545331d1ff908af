"""Real-time mode (``lockstep: false`` on every node): the plant steps on a wall-clock timer
with the newest valve command, the estimator pairs the two pressures of each sample with the
newest commands, and the controller answers every estimate."""

from __future__ import annotations

import pytest
from nodes_support import (  # type: ignore[import-not-found]
    NodeLauncher,
    read_diagnostics,
    read_observations,
    write_scenario,
)

DURATION_S = 0.2  # s: 200 periods of 1 ms
N_STEPS = 201
VALVE_CONTROLLER = 1  # boomstab_msgs/ValveCommand.CONTROLLER


@pytest.mark.slow
def test_real_time_loop_runs_and_answers(launcher: NodeLauncher) -> None:
    scenario = write_scenario(launcher.workdir / 'short.yaml', DURATION_S)
    out = launcher.workdir / 'observed.jsonl'
    launcher.observer(out, '--recorder')
    realtime = ('-p', 'lockstep:=false', '-p', 'diagnostics_period_s:=0.05')
    launcher.node('estimator_node', *realtime)
    launcher.node('controller_node', *realtime)
    # The recorder window only makes the plant wait for the observer to match before step 0
    # (it is wider than the run); a real-time plant does not wait for answers.
    plant = launcher.node('plant_node', '-p', f'scenario_file:={scenario}', '-p',
                          'recorder_window_steps:=100000', *realtime)
    assert plant.wait(timeout=90) == 0, plant.stderr()
    observed = read_observations(out)
    assert sorted(observed['/clock']) == [k * 1_000_000 for k in range(N_STEPS)]
    # Estimates are of pressure samples and commands answer estimates, stamp for stamp. (In
    # real time a node that falls more than its queue depth behind loses samples, so not
    # every sample need be estimated on a loaded machine.)
    estimated = set(observed['estimate'])
    assert len(estimated) >= 10
    assert estimated <= set(observed['work_port/extend/pressure'])
    assert set(observed['valve/command']) <= estimated
    assert {int(row['source']) for row in observed['valve/command'].values()} == {
        VALVE_CONTROLLER}
    plant_status = read_diagnostics(out, 'plant_node')[-1]
    assert plant_status['lockstep'] == 'False'
    assert plant_status['steps'] == str(N_STEPS)
