"""Lockstep with injected faults: the three node processes give exactly the in-process numbers.

One run (module fixture) of a 0.3 s scenario (extend 20-120 ms, retract 200-295 ms) whose
``faults`` list holds, at exact steps: a NaN burst on the extend transducer (steps 30-34), a
3 ms delay of the estimates to the controller (steps 110-119), half of them dropped (steps
180-199), the estimator killed before step 240 and the controller before step 290 (both while
the boom retracts, which it does from 200 to 295 ms). The test plays the bringup's part in the kill
handshake: plant_node prints ``fault: kill <node> before step <k>`` and waits; the test kills
the node and sends the plant SIGUSR1. The faults on the controller's inputs are injected on their
way in, as the bringup wires it: fault_injector_node (the same scenario) sits between estimator
and controller and marks the inputs that will not come, so the controller knows the estimator
is gone from step 240 and answers those steps at once (no wall-clock timeout decides; its
estimate_timeout_s keeps the node's default).

Fixed expectations, no timing allowances: every valve command equals the in-process faulty
chain (:mod:`boomstab_lab.faultloop`, the same cores and faults) exactly; the controller
falls back at the steps the chain says (within two control periods of each fault), reports the
reason on /diagnostics, and once the controller is gone the plant holds the valve at closed
centre for exactly the remaining 10 steps (the boom's truth equals the chain's, which models
closed centre), with an ERROR.
"""

from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass
from typing import Any

import pytest
import yaml
from nodes_support import (  # type: ignore[import-not-found]
    INJECTED,
    NodeLauncher,
    NodeProcess,
    read_diagnostics,
    read_observations,
)

from boomstab_controller.core import load_controller_params
from boomstab_estimator.core import load_estimator_params
from boomstab_lab.faultloop import FaultRun, run_faulty_chain
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.scenario import load_scenario

DURATION_S = 0.3  # s: 300 steps of 1 ms
N_STEPS = 301  # samples t_0 .. t_300
NAN_AT, DELAY_AT, DROP_AT = 30, 110, 180  # first step of each fault (5, 10, 20 steps long)
KILL_ESTIMATOR_AT, KILL_CONTROLLER_AT = 240, 290
# Timeouts (wall clock): the controller answers a step without its estimate after 0.1 s, well
# before the plant gives up on the step (0.6 s); only the dead estimator and controller make
# them fire.
SCENARIO = {'name': 'short_faults', 'duration_s': DURATION_S, 'command': [
    {'t': 0.0, 'u': 0.0}, {'t': 0.02, 'u': 1.0}, {'t': 0.12, 'u': 0.0}, {'t': 0.2, 'u': -1.0},
    {'t': 0.295, 'u': 0.0}]}
FAULTS = [
    {'t': NAN_AT / 1000, 'kind': 'nan', 'target': 'work_port/extend', 'duration_s': 0.005},
    {'t': DELAY_AT / 1000, 'kind': 'delay', 'target': 'estimate', 'duration_s': 0.01,
     'delay_s': 0.003},
    {'t': DROP_AT / 1000, 'kind': 'drop', 'target': 'estimate', 'duration_s': 0.02,
     'fraction': 0.5, 'seed': 7},
    {'t': KILL_ESTIMATOR_AT / 1000, 'kind': 'kill', 'target': 'estimator_node'},
    {'t': KILL_CONTROLLER_AT / 1000, 'kind': 'kill', 'target': 'controller_node'},
]
DIAGNOSTICS = ('-p', 'diagnostics_period_s:=0.01')
VALVE_CONTROLLER, VALVE_FALLBACK = 1, 2  # boomstab_msgs/ValveCommand source constants


@dataclass
class FaultNodesRun:
    """What the node run left behind, and the in-process chain of the same scenario."""

    observed: dict[str, dict[int, dict[str, Any]]]
    plant_status: int
    plant_stderr: str
    diagnostics: dict[str, list[dict[str, str]]]
    chain: FaultRun


def _play_bringup(plant: NodeProcess, victims: dict[str, NodeProcess], *,
                  timeout: float) -> list[str]:
    """Kill each node the plant asks for, then let the plant go on (SIGUSR1)."""
    done: list[str] = []
    deadline = time.monotonic() + timeout
    while len(done) < len(victims) and time.monotonic() < deadline:
        for name, process in victims.items():
            if name not in done and f'fault: kill {name} before step' in plant.stderr():
                process.kill()
                os.kill(plant.process.pid, signal.SIGUSR1)
                done.append(name)
        if plant.process.poll() is not None:
            break
        time.sleep(0.01)
    return done


@pytest.fixture(scope='module')
def fault_run(module_launcher: NodeLauncher) -> FaultNodesRun:
    launcher = module_launcher
    scenario = launcher.workdir / 'short_faults.yaml'
    scenario.write_text(yaml.safe_dump({**SCENARIO, 'faults': FAULTS}), encoding='utf-8')
    out = launcher.workdir / 'observed.jsonl'
    launcher.observer(out, '--recorder', '--track', 'plant')
    estimator = launcher.node('estimator_node', *DIAGNOSTICS)
    launcher.node('fault_injector_node', '-p', f'scenario_file:={scenario}', *DIAGNOSTICS)
    controller = launcher.node('controller_node', *DIAGNOSTICS, *INJECTED)
    plant = launcher.node('plant_node', '-p', f'scenario_file:={scenario}', '-p',
                          'recorder_window_steps:=100000', '-p', 'step_timeout_s:=0.6',
                          *DIAGNOSTICS)
    killed = _play_bringup(plant, {'estimator_node': estimator, 'controller_node': controller},
                           timeout=120)
    status = plant.wait(timeout=60)
    assert killed == ['estimator_node', 'controller_node'], plant.stderr()
    chain = run_faulty_chain(load_scenario(scenario), mode='fuzzy_pd', cores=(
        load_plant_params(), load_estimator_params(), load_controller_params()))
    return FaultNodesRun(observed=read_observations(out), plant_status=status,
                         plant_stderr=plant.stderr(), chain=chain,
                         diagnostics={name: read_diagnostics(out, name) for name in (
                             'plant_node', 'estimator_node', 'controller_node',
                             'fault_injector_node')})


def _stamps(k0: int, k1: int) -> list[int]:
    return [k * 1_000_000 for k in range(k0, k1)]


def test_the_loop_runs_to_the_end(fault_run: FaultNodesRun) -> None:
    assert fault_run.plant_status == 0, fault_run.plant_stderr
    assert len(fault_run.observed['/clock']) == N_STEPS
    assert fault_run.diagnostics['plant_node'][-1]['steps'] == str(N_STEPS)


def test_every_valve_command_equals_the_in_process_faulty_chain(
        fault_run: FaultNodesRun) -> None:
    commands = fault_run.observed['valve/command']
    assert sorted(commands) == _stamps(0, KILL_CONTROLLER_AT)  # each step once, until the kill
    chain = fault_run.chain
    assert [commands[s]['command'] for s in sorted(commands)] == list(
        chain.u_valve[:KILL_CONTROLLER_AT])
    assert [commands[s]['source'] == VALVE_FALLBACK for s in sorted(commands)] == list(
        chain.fallback[:KILL_CONTROLLER_AT])
    # The run was controlled outside the faults, and the chain holds no surprise.
    assert not chain.fallback[1:NAN_AT].any()
    assert {commands[s]['source'] for s in _stamps(1, NAN_AT)} == {VALVE_CONTROLLER}


def test_fallback_within_two_control_periods_of_each_fault(fault_run: FaultNodesRun) -> None:
    chain = fault_run.chain
    # NaN burst: the controller's own reading test falls back at that very step.
    assert chain.fallback[NAN_AT] and chain.reasons[NAN_AT] == 'sensor_non_finite'
    # A 3 ms delay: the first step without a fresh estimate is still answered from the
    # 1-step-old one, the next falls back (stale).
    assert not chain.fallback[DELAY_AT] and chain.fallback[DELAY_AT + 1]
    assert chain.reasons[DELAY_AT + 1] == 'stale'
    # Estimator killed: same, from the step of the kill.
    assert chain.fallback[KILL_ESTIMATOR_AT + 1]
    assert chain.fallback[KILL_ESTIMATOR_AT + 1:KILL_CONTROLLER_AT].all()
    # Bumpless return: 50 good steps in fallback ('resuming'), then the correction is blended
    # in over 20 steps (at most 1/20 of it per step).
    back = next(k for k in range(NAN_AT + 5, DELAY_AT) if not chain.fallback[k])
    assert back == NAN_AT + 5 + 50
    assert set(chain.reasons[NAN_AT + 5:back]) == {'resuming'}


def test_reasons_reach_diagnostics(fault_run: FaultNodesRun) -> None:
    rows = fault_run.diagnostics['controller_node']
    chain = fault_run.chain
    # The NaN burst: the reading test at its first step, the rejected samples after it.
    assert chain.reasons[NAN_AT:NAN_AT + 5] == ['sensor_non_finite'] * 2 + [
        'rejected_sample'] * 3  # from the third rejected sample in a row
    for reason in ('sensor_non_finite', 'rejected_sample'):
        assert max(int(row.get(f'unusable_{reason}', 0)) for row in rows) == (
            chain.reasons.count(reason))
    assert any(row['reason'] == 'stale' for row in rows)
    injected = fault_run.diagnostics['fault_injector_node'][-1]
    assert int(injected['delayed_estimates']) == 10
    assert int(injected['dropped_estimates']) >= 1
    assert int(rows[-1]['absent_markers']) >= 10  # the controller was told, not timed out


def test_dead_controller_closes_the_valve(fault_run: FaultNodesRun) -> None:
    final = fault_run.diagnostics['plant_node'][-1]
    assert final['closed_centre_steps'] == str(N_STEPS - 1 - KILL_CONTROLLER_AT)
    assert final['step_timeouts'] == str(N_STEPS - KILL_CONTROLLER_AT)
    assert 'closed centre' in fault_run.plant_stderr
    truth = fault_run.observed['truth/boom_state']
    assert sorted(truth) == _stamps(0, N_STEPS)
    assert [truth[s]['position'] for s in sorted(truth)] == list(
        fault_run.chain.record['position'])
    assert fault_run.chain.closed_centre[KILL_CONTROLLER_AT:].all()
    operator = fault_run.observed['operator/command']
    assert operator[KILL_CONTROLLER_AT * 1_000_000]['command'] == -1.0  # still retracting


SENSOR_SCENARIO = {'name': 'short_sensor_faults', 'duration_s': 0.4, 'command': [
    {'t': 0.0, 'u': 0.0}, {'t': 0.02, 'u': 1.0}, {'t': 0.15, 'u': 0.0}, {'t': 0.25, 'u': -1.0},
    {'t': 0.35, 'u': 0.0}]}
SENSOR_FAULTS = [
    {'t': 0.03, 'kind': 'stuck', 'target': 'work_port/extend', 'duration_s': 0.02},
    {'t': 0.09, 'kind': 'spike', 'target': 'work_port/retract', 'duration_s': 0.001,
     'magnitude_pa': 5.0e6},
    {'t': 0.16, 'kind': 'noise', 'target': 'work_port/extend', 'duration_s': 0.02,
     'std_pa': 2.0e6, 'seed': 5},
    {'t': 0.26, 'kind': 'bias', 'target': 'work_port/retract', 'duration_s': 0.03,
     'offset_pa': 2.0e6},
    {'t': 0.33, 'kind': 'dropout', 'target': 'work_port/extend', 'duration_s': 0.01},
    {'t': 0.36, 'kind': 'reorder', 'target': 'estimate', 'duration_s': 0.02},
]


def test_sensor_faults_give_the_in_process_numbers(launcher: NodeLauncher) -> None:
    """stuck, spike, noise, bias, dropout and reorder in one run: the same valve commands."""
    scenario = launcher.workdir / 'sensor_faults.yaml'
    scenario.write_text(yaml.safe_dump({**SENSOR_SCENARIO, 'faults': SENSOR_FAULTS}),
                        encoding='utf-8')
    out = launcher.workdir / 'observed.jsonl'
    launcher.observer(out, '--recorder', '--track', 'plant')
    launcher.node('estimator_node')
    # The node's default estimate timeout (0.5 s): no step of these faults waits for it (the
    # injector marks which readings and estimates are withheld), so it only guards a healthy
    # step's late estimate, which a 0.1 s timeout turned into a fallback under load.
    launcher.node('fault_injector_node', '-p', f'scenario_file:={scenario}')
    launcher.node('controller_node', *INJECTED)
    plant = launcher.node('plant_node', '-p', f'scenario_file:={scenario}', '-p',
                          'recorder_window_steps:=100000', '-p', 'step_timeout_s:=0.6')
    assert plant.wait(timeout=120) == 0, plant.stderr()
    observed = read_observations(out)
    chain = run_faulty_chain(load_scenario(scenario), mode='fuzzy_pd', cores=(
        load_plant_params(), load_estimator_params(), load_controller_params()))
    commands = observed['valve/command']
    assert sorted(commands) == _stamps(0, 401)
    assert [commands[s]['command'] for s in sorted(commands)] == list(chain.u_valve)
    assert [commands[s]['source'] == VALVE_FALLBACK for s in sorted(commands)] == list(
        chain.fallback)
    extend = observed['work_port/extend/pressure']
    assert sorted(extend) == _stamps(0, 330) + _stamps(340, 401)  # the dropout
    assert [extend[s]['fluid_pressure'] for s in sorted(extend)] == [
        chain.published[s // 1_000_000][0] for s in sorted(extend)]
    # Every sensor fault made the controller fall back, for its own reason.
    reasons = set(chain.reasons)
    assert {'sensor_stuck', 'sensor_jump', 'sensor_missing'} <= reasons
