"""Lockstep with nodes that die: the loop goes on and says so.

One run (module fixture) of a 0.3 s scenario: estimator_node is SIGKILLed after step
KILL_ESTIMATOR_AT, controller_node after step KILL_CONTROLLER_AT.

- Estimator gone: controller_node falls back to the operator command (source FALLBACK) and the
  plant does not time out.
- Controller gone too: plant_node times out on each later step, integrates the operator
  command, counts the timeouts on /diagnostics and still finishes with status 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from inprocess_chain import NS_PER_S  # type: ignore[import-not-found]
from nodes_support import (  # type: ignore[import-not-found]
    NodeLauncher,
    clock_count,
    read_diagnostics,
    read_observations,
    wait_until,
    write_scenario,
)

from boomstab_controller.core import Controller, load_controller_params

DURATION_S = 0.3  # s: 300 steps of 1 ms
N_STEPS = 301  # samples t_0 .. t_300
KILL_ESTIMATOR_AT = 80  # steps observed before estimator_node is killed
KILL_CONTROLLER_AT = 240  # steps observed before controller_node is killed
DIAGNOSTICS = ('-p', 'diagnostics_period_s:=0.05')
VALVE_CONTROLLER, VALVE_FALLBACK = 1, 2  # boomstab_msgs/ValveCommand source constants


@dataclass
class FaultRun:
    """What the run with the two kills left behind."""

    observed: dict[str, dict[int, dict[str, Any]]]
    plant_status: int
    plant_stderr: str
    diagnostics: dict[str, list[dict[str, str]]]


@pytest.fixture(scope='module')
def fault_run(module_launcher: NodeLauncher) -> FaultRun:
    """Run the loop, kill the estimator, then the controller; wait for the plant to finish."""
    launcher = module_launcher
    scenario = write_scenario(launcher.workdir / 'short.yaml', DURATION_S)
    out = launcher.workdir / 'observed.jsonl'
    # The observer records every topic but counts only the plant's for its progress (so it
    # never waits for a dead node), with a window wider than the run: the plant waits for it
    # to match, never for it to catch up.
    launcher.observer(out, '--recorder', '--track', 'plant')
    estimator = launcher.node('estimator_node', *DIAGNOSTICS)
    controller = launcher.node('controller_node', *DIAGNOSTICS, '-p',
                               'estimate_timeout_s:=0.03')
    plant = launcher.node('plant_node', '-p', f'scenario_file:={scenario}', '-p',
                          'recorder_window_steps:=100000', '-p', 'step_timeout_s:=0.1',
                          *DIAGNOSTICS)
    for victim, steps in ((estimator, KILL_ESTIMATOR_AT), (controller, KILL_CONTROLLER_AT)):
        wait_until(lambda steps=steps: clock_count(out) >= steps, timeout=60,
                   what=f'{steps} steps (plant stderr: {plant.stderr()})')
        victim.kill()
    status = plant.wait(timeout=60)
    return FaultRun(observed=read_observations(out), plant_status=status,
                    plant_stderr=plant.stderr(),
                    diagnostics={name: read_diagnostics(out, name) for name in (
                        'plant_node', 'estimator_node', 'controller_node')})


def test_the_loop_runs_to_the_end(fault_run: FaultRun) -> None:
    assert fault_run.plant_status == 0, fault_run.plant_stderr
    assert len(fault_run.observed['/clock']) == N_STEPS
    assert fault_run.diagnostics['plant_node'][-1]['steps'] == str(N_STEPS)


def test_stopped_estimator_makes_the_controller_fall_back(fault_run: FaultRun) -> None:
    observed = fault_run.observed
    commands = observed['valve/command']
    stamps = sorted(commands)
    estimated = sorted(observed['estimate'])
    assert KILL_ESTIMATOR_AT - 5 <= len(estimated) < KILL_CONTROLLER_AT - 100
    assert stamps[:len(estimated)] == estimated  # every estimated step was answered
    # Every estimated step was controlled, except the last few: the kill lands mid-step, so
    # the controller may time out on an estimate the dying estimator sends late.
    sources = [int(commands[s]['source']) for s in estimated]
    assert set(sources) <= {VALVE_CONTROLLER, VALVE_FALLBACK}
    assert sources.count(VALVE_FALLBACK) <= 5  # a late estimate (step 0 resend, the kill)
    # After the estimates stop the core still uses the newest one while it is fresh (within
    # stale_timeout_s = 5 ms), then falls back for good, on every step until it is killed.
    fresh_ns = round(0.005 * NS_PER_S)
    after = [s for s in stamps if s > estimated[-1] + fresh_ns]
    assert len(after) >= 100
    assert all(int(commands[s]['source']) == VALVE_FALLBACK for s in after)
    # The fallback command is the conventional one the core computes without inputs
    # (command_headroom times the operator's).
    operator = observed['operator/command']
    core = Controller(load_controller_params())
    np.testing.assert_array_equal(
        [commands[s]['command'] for s in after],
        [core.update(s / NS_PER_S, operator[s]['command'], None).u_valve for s in after])
    assert {operator[s]['command'] for s in after} >= {0.0, -1.0}  # stop and retract passed
    controller = fault_run.diagnostics['controller_node'][-1]  # published before the kill
    reported = [s for s in after if s <= float(controller['t_s']) * NS_PER_S]
    assert len(reported) >= 50
    assert int(controller['fallbacks']) >= len(reported)
    assert int(controller['estimate_timeouts']) >= 1
    # While the controller answered (fallback included), the plant never timed out.
    before_kill = [row for row in fault_run.diagnostics['plant_node']
                   if float(row['t_s']) * NS_PER_S <= after[-1]]
    assert before_kill and before_kill[-1]['step_timeouts'] == '0'


def test_killed_controller_step_timeouts_are_counted(fault_run: FaultRun) -> None:
    answered = len(fault_run.observed['valve/command'])
    # The controller really stopped: the kill lands while the loop runs on (about 40 steps
    # later on an idle 2-core machine, at 500 steps/s), and at least 5 steps go unanswered.
    assert answered >= KILL_CONTROLLER_AT - 5
    if answered >= N_STEPS - 5:  # on a fast machine the run can end before the kill lands
        pytest.skip(f'the controller was killed too late to miss steps ({answered} answered)')
    final = fault_run.diagnostics['plant_node'][-1]
    # Every step without a valve command was one timeout, and counted (plus any command that
    # came after its step had already timed out, counted as late).
    timeouts = int(final['step_timeouts'])
    assert N_STEPS - answered <= timeouts <= N_STEPS - answered + int(
        final['late_valve_commands'])
    assert 'no valve command' in fault_run.plant_stderr
