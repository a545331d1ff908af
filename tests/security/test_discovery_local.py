"""Default discovery stays on this host: no RTPS packet of our nodes on a real interface.

The loop (plant, estimator, controller and the observer as recorder) runs with the default
settings inside a fresh network namespace whose only interfaces are loopback and one end of a
veth pair (the other end in a second namespace). A packet capture on that veth (AF_PACKET)
during the whole run sees no RTPS datagram, while the run completes (the nodes did talk, over
loopback). Control: the same capture sees RTPS as soon as one node is started with
``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``, so the capture can see what it is looking for.

Needs root and iproute2: skipped with the reason elsewhere, a failure under ``CI=true``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from netns import HERE, VethPair  # type: ignore[import-not-found]
from netns_hosts import NamespaceLauncher, veth_pair  # type: ignore[import-not-found]
from nodes_support import (  # type: ignore[import-not-found]
    random_domain_id,
)

SCENARIO = {'name': 'local', 'duration_s': 0.2,
            'command': [{'t': 0.0, 'u': 0.0}, {'t': 0.05, 'u': 1.0}, {'t': 0.15, 'u': 0.0}]}


@pytest.fixture
def veth() -> Iterator[VethPair]:
    with veth_pair(f'bsd{os.getpid() % 10000}') as pair:
        yield pair


def _capture(pair: VethPair, seconds: float) -> subprocess.Popen[str]:
    proc = subprocess.Popen([*pair.prefix('a'), sys.executable, os.path.join(HERE, 'netns.py'),
                             'capture', pair.iface['a'], str(seconds)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == 'READY', proc.stderr.read() if proc.stderr else ''
    return proc


def _rtps_count(proc: subprocess.Popen[str]) -> int:
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    return int(out.split('RTPS')[1].split()[0])


def test_default_discovery_sends_nothing_off_the_host(veth: VethPair, tmp_path: Path) -> None:
    capture = _capture(veth, 60.0)
    launcher = NamespaceLauncher(random_domain_id(), tmp_path, veth.prefix('a'))
    try:
        scenario = tmp_path / 'local.yaml'
        scenario.write_text(yaml.safe_dump(SCENARIO), encoding='utf-8')
        launcher.observer(tmp_path / 'observed.jsonl', '--recorder')
        launcher.node('estimator_node')
        launcher.node('controller_node')
        plant = launcher.node('plant_node', '-p', f'scenario_file:={scenario}', '-p',
                              'recorder_window_steps:=5')
        assert plant.wait(timeout=120) == 0, plant.stderr()
        observed = (tmp_path / 'observed.jsonl').read_text(encoding='utf-8')
        assert observed.count('"topic": "valve/command"') == 201
    finally:
        launcher.close()
    capture.terminate()  # ends the capture now, with its count
    assert _rtps_count(capture) == 0


def test_capture_sees_rtps_when_discovery_is_subnet(veth: VethPair, tmp_path: Path) -> None:
    capture = _capture(veth, 8.0)
    env = {**os.environ, 'ROS_DOMAIN_ID': str(random_domain_id()),
           'BOOMSTAB_MIDDLEWARE': 'dds', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}
    node = subprocess.Popen([*veth.prefix('a'), sys.executable, '-m',
                             'boomstab_controller.controller_node', '--ros-args', '-p',
                             'match_timeout_s:=3.0'], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        time.sleep(4.0)
    finally:
        node.terminate()
        node.wait(timeout=30)
    assert _rtps_count(capture) > 0
