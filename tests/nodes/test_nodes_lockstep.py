"""The three nodes as separate processes on the DDS backend close the loop in lockstep.

One run (module fixture): plant_node and estimator_node started with ``python -m``,
controller_node through its console script, and a slow fake recorder (the observer, which also
stalls for a second once) that the plant may run at most RECORDER_WINDOW steps ahead of. The
run is compared with the same cores chained in this process (tests/nodes/inprocess_chain.py)
and with boomstab_lab.closed_loop.run_closed_loop.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from inprocess_chain import ChainRecord, run_chain  # type: ignore[import-not-found]
from nodes_support import (  # type: ignore[import-not-found]
    NodeLauncher,
    read_diagnostics,
    read_observations,
    write_scenario,
)

DURATION_S = 0.4  # s of simulated time: 400 steps of 1 ms
RECORDER_WINDOW = 4  # steps the plant may run ahead of the recorder
HOLD_AT_MS = 100  # the fake recorder stalls for 1 s once it has written t = 100 ms
ESTIMATE_FIELDS = ('p_chamber_piston', 'p_chamber_rod', 'x_hat', 'v_hat', 'x_ideal', 'x_error',
                   'dx_error', 'x_error_norm', 'dx_error_norm', 'mode')


@dataclass
class LockstepRun:
    """What one multi-process run left behind."""

    scenario: Path
    observations: dict[str, dict[int, dict[str, Any]]]
    observer_file: Path
    plant_status: int
    plant_stderr: str
    wall_s: float
    chain: ChainRecord
    chain_wall_s: float


@pytest.fixture(scope='module')
def lockstep_run(module_launcher: NodeLauncher) -> LockstepRun:
    """Run the scenario once over DDS and once in process."""
    scenario = write_scenario(module_launcher.workdir / 'short.yaml', DURATION_S)
    out = module_launcher.workdir / 'observed.jsonl'
    diagnostics = ['-p', 'diagnostics_period_s:=0.1']
    module_launcher.observer(out, '--recorder', '--delay-ms', '0.2', '--hold-at-ms',
                             str(HOLD_AT_MS), '--hold-s', '1.0')
    module_launcher.node('estimator_node', *diagnostics)
    module_launcher.node('controller_node', *diagnostics, console_script=True)
    started = time.monotonic()
    plant = module_launcher.node('plant_node', '-p', f'scenario_file:={scenario}', '-p',
                                 f'recorder_window_steps:={RECORDER_WINDOW}', *diagnostics)
    status = plant.wait(timeout=90)
    wall = time.monotonic() - started
    time.sleep(0.3)  # the observer writes what is still in flight
    chain_started = time.monotonic()
    chain = run_chain(scenario)
    return LockstepRun(scenario=scenario, observations=read_observations(out),
                       observer_file=out, plant_status=status, plant_stderr=plant.stderr(),
                       wall_s=wall, chain=chain, chain_wall_s=time.monotonic() - chain_started)


def _series(run: LockstepRun, topic: str, field: str) -> np.ndarray:
    samples = run.observations[topic]
    return np.array([samples[stamp][field] for stamp in run.chain.stamps_ns], dtype=float)


def test_plant_exits_zero_after_the_last_step(lockstep_run: LockstepRun) -> None:
    assert lockstep_run.plant_status == 0, lockstep_run.plant_stderr
    stamps = sorted(lockstep_run.observations['/clock'])
    assert stamps == lockstep_run.chain.stamps_ns  # every step 0..N exactly once, t_k = k ms
    assert stamps[-1] == round(DURATION_S * 1e9)


def test_every_topic_carries_every_step_with_the_same_stamp(lockstep_run: LockstepRun) -> None:
    expected = set(lockstep_run.chain.stamps_ns)
    for topic in ('operator/command', 'work_port/extend/pressure', 'work_port/retract/pressure',
                  'truth/chamber/piston/pressure', 'truth/chamber/rod/pressure',
                  'truth/boom_state', 'estimate', 'valve/command', 'controller/state'):
        assert set(lockstep_run.observations[topic]) == expected, topic


def test_multi_process_equals_in_process_chain(lockstep_run: LockstepRun) -> None:
    chain = lockstep_run.chain
    checks = {
        ('work_port/extend/pressure', 'fluid_pressure'): chain.p_work_extend,
        ('work_port/retract/pressure', 'fluid_pressure'): chain.p_work_retract,
        ('truth/chamber/piston/pressure', 'fluid_pressure'): chain.p_chamber_piston_true,
        ('operator/command', 'command'): chain.u_operator,
        ('valve/command', 'command'): chain.u_valve,
        **{('estimate', name): [row[name] for row in chain.estimate] for name in ESTIMATE_FIELDS},
    }
    worst = 0.0
    for (topic, field), expected in checks.items():
        difference = np.max(np.abs(_series(lockstep_run, topic, field) - np.array(expected)))
        assert difference <= 1e-9, f'{topic}.{field} differs by {difference}'
        worst = max(worst, float(difference))
    # The run must have exercised the controller: it moved the boom and corrected the command.
    assert np.ptp(chain.p_chamber_piston_true) > 1e6  # Pa: the boom really moved
    corrections = _series(lockstep_run, 'controller/state', 'correction')
    assert np.max(np.abs(corrections)) > 1e-3
    # Source FALLBACK (2) exactly where the in-process controller fell back, else CONTROLLER.
    sources = _series(lockstep_run, 'valve/command', 'source')
    np.testing.assert_array_equal(sources, [2 if fell_back else 1 for fell_back in chain.fallback])
    assert not all(chain.fallback)
    loop_rate = re.search(r'\((\d+) steps/s\)', lockstep_run.plant_stderr)
    print(f'max abs difference multi-process vs in-process: {worst:g}; plant loop '
          f'{loop_rate.group(1) if loop_rate else "?"} steps/s over DDS (slow recorder, '
          f'window {RECORDER_WINDOW}), {len(chain.stamps_ns) / lockstep_run.wall_s:.0f} '
          f'steps/s incl. start-up, {len(chain.stamps_ns) / lockstep_run.chain_wall_s:.0f} '
          'steps/s in process')


def test_closed_loop_runner_orders_the_step_the_same_way(lockstep_run: LockstepRun) -> None:
    """run_closed_loop uses t_k = k*dt instead of the stamp time; the rest must agree.

    The 1-ulp time differences move the estimates by about 1e-12 relative; a different order
    (e.g. the estimator seeing u_valve of step k) moves them by far more.
    """
    closed_loop = pytest.importorskip('boomstab_lab.closed_loop')
    from boomstab_controller.core import Controller, load_controller_params  # noqa: PLC0415
    from boomstab_estimator.core import Estimator, load_estimator_params  # noqa: PLC0415
    from boomstab_sim.core.params import load_plant_params  # noqa: PLC0415
    from boomstab_sim.core.scenario import load_scenario  # noqa: PLC0415

    record = closed_loop.run_closed_loop(
        load_scenario(lockstep_run.scenario), plant_params=load_plant_params(),
        estimator=Estimator(load_estimator_params()),
        controller=Controller(load_controller_params()))
    for field in ('p_chamber_piston', 'x_hat', 'x_error'):
        observed = _series(lockstep_run, 'estimate', field)
        np.testing.assert_allclose(observed, record.estimator[field], rtol=1e-6,
                                   atol=1e-9 * np.max(np.abs(observed)), err_msg=field)
    np.testing.assert_allclose(_series(lockstep_run, 'valve/command', 'command'),
                               record.controller['u_valve'], rtol=1e-6, atol=1e-9)


def test_plant_stays_within_the_recorder_window(lockstep_run: LockstepRun) -> None:
    dt_ns = 1_000_000
    leads = []
    for stamp, record in lockstep_run.observations['/clock'].items():
        written_k = -1 if record['progress_ns'] < 0 else record['progress_ns'] // dt_ns
        leads.append(stamp // dt_ns - written_k)
    assert max(leads) <= RECORDER_WINDOW
    # While the recorder stalled for 1 s at t = 100 ms the plant ran exactly the window ahead,
    # no more: its own account of the lead it allowed (the observer samples the recorder's
    # progress once per clock message, so it may see the stall's last step or not).
    plant = read_diagnostics(lockstep_run.observer_file, 'plant_node')
    assert int(plant[-1]['recorder_lead_max_steps']) == RECORDER_WINDOW
    assert int(plant[-1]['recorder_waits']) > 0


def test_diagnostics_report_no_timeouts(lockstep_run: LockstepRun) -> None:
    plant = read_diagnostics(lockstep_run.observer_file, 'plant_node')
    estimator = read_diagnostics(lockstep_run.observer_file, 'estimator_node')
    controller = read_diagnostics(lockstep_run.observer_file, 'controller_node')
    assert plant and estimator and controller
    assert plant[-1]['steps'] == str(len(lockstep_run.chain.stamps_ns))
    assert plant[-1]['step_timeouts'] == '0'
    assert int(plant[-1]['recorder_waits']) > 0
    assert estimator[-1]['valve_command_timeouts'] == '0'
    assert controller[-1]['estimate_timeouts'] == '0'
    reported_until = float(controller[-1]['t_s']) * 1e9
    assert int(controller[-1]['fallbacks']) == sum(
        fell_back for stamp, fell_back in zip(lockstep_run.chain.stamps_ns,
                                              lockstep_run.chain.fallback, strict=True)
        if stamp <= reported_until)
