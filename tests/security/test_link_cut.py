"""Across hosts: plant in one network namespace, estimator and controller in another.

Two namespaces joined by a veth pair stand in for two computers on the machine; discovery runs
over that link only (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``; the veth is each namespace's
only interface besides loopback). Mid-run the link is cut (``ip link set ... down``) for 3 s
and restored. Held: the plant gets no valve command, times out and holds the valve at closed
centre (the counterbalance valves hold the load) for every step of the gap; once the link is
back, the controller answers again (source CONTROLLER), the loop runs to the end (exit 0), and
the plant reports the gap with its length (``fault: gap <s> s <n> steps``), at least as long
as the cut.

Needs root and iproute2: skipped with the reason elsewhere, a failure under ``CI=true``.
"""

from __future__ import annotations

import os
import re
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from netns import VethPair  # type: ignore[import-not-found]
from netns_hosts import NamespaceLauncher, veth_pair  # type: ignore[import-not-found]
from nodes_support import (  # type: ignore[import-not-found]
    clock_count,
    random_domain_id,
    read_diagnostics,
    read_observations,
    wait_until,
)

CUT_S = 3.0  # s wall the link stays down
STEP_TIMEOUT_S = 0.5  # s wall, the plant's step timeout in this test
SCENARIO = {'name': 'two_hosts', 'duration_s': 2.0,
            'command': [{'t': 0.0, 'u': 0.0}, {'t': 0.1, 'u': 1.0}, {'t': 1.5, 'u': 0.0}]}
N_STEPS = 2001


@pytest.fixture
def veth() -> Iterator[VethPair]:
    with veth_pair(f'bsl{os.getpid() % 10000}', subnet=214) as pair:
        yield pair


def test_link_cut_holds_the_load_and_the_loop_resumes(veth: VethPair, tmp_path: Path) -> None:
    domain = random_domain_id()
    plant_host = NamespaceLauncher(domain, tmp_path, veth.prefix('a'),
                                   discovery_range='SUBNET')
    control_host = NamespaceLauncher(domain, tmp_path, veth.prefix('b'),
                                     discovery_range='SUBNET')
    try:
        scenario = tmp_path / 'two_hosts.yaml'
        scenario.write_text(yaml.safe_dump(SCENARIO), encoding='utf-8')
        out = tmp_path / 'observed.jsonl'
        plant_host.observer(out, '--recorder', '--track', 'plant')
        control_host.node('estimator_node')
        control_host.node('controller_node')
        plant = plant_host.node('plant_node', '-p', f'scenario_file:={scenario}', '-p',
                                'recorder_window_steps:=100000', '-p',
                                f'step_timeout_s:={STEP_TIMEOUT_S}', '-p',
                                'diagnostics_period_s:=0.1', '-p', 'match_timeout_s:=60.0')
        wait_until(lambda: clock_count(out) >= 300, timeout=120,
                   what=f'300 steps across the link (plant: {plant.stderr()})')
        veth.set_link(up=False)
        cut_at = clock_count(out)
        time.sleep(CUT_S)
        veth.set_link(up=True)
        status = plant.wait(timeout=180)
        stderr = plant.stderr()
    finally:
        plant_host.close()
        control_host.close()
    assert status == 0, stderr
    gaps = [(float(s), int(n)) for s, n in re.findall(r'fault: gap ([0-9.]+) s (\d+) steps',
                                                       stderr)]
    assert len(gaps) == 1, stderr
    gap_s, gap_steps = gaps[0]
    print(f"gap {gap_s:.3f} s, {gap_steps} steps at closed centre")
    assert gap_s >= CUT_S - STEP_TIMEOUT_S and gap_steps >= 1
    final = read_diagnostics(out, 'plant_node')[-1]
    assert final['steps'] == str(N_STEPS)
    assert int(final['closed_centre_steps']) == gap_steps  # the valve held for each lost step
    observed = read_observations(out)
    commands = observed['valve/command']
    after = [s for s in commands if s > (cut_at + gap_steps + 10) * 1_000_000]
    assert after and {commands[s]['source'] for s in after} == {1}  # CONTROLLER again
    assert len(observed['/clock']) == N_STEPS
