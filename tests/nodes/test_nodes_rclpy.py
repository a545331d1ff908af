"""The same three nodes on the rclpy backend (real ROS 2 Jazzy rclpy on rmw_fastrtps_cpp),
recorded by the DDS-backend observer (Cyclone DDS): the lockstep run equals the in-process chain.

Needs a Python whose ``import rclpy`` works and boomstab_msgs built for it:
``$BOOMSTAB_ROS_PYTHON`` and ``$BOOMSTAB_ROS_MSGS_PREFIX`` as
``tests/middleware/make_ros_venv.sh --with-msgs`` prints them; skipped otherwise. That Python
must be the same version as this one: the cores' numpy/scipy/numba come from this venv.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from inprocess_chain import run_chain  # type: ignore[import-not-found]
from nodes_support import (  # type: ignore[import-not-found]
    MODULES,
    NAMESPACE,
    NodeLauncher,
    NodeProcess,
    read_diagnostics,
    read_observations,
    write_scenario,
)

REPO = Path(__file__).resolve().parents[2]
ROS_PYTHON = os.environ.get('BOOMSTAB_ROS_PYTHON', '')
MSGS_PREFIX = os.environ.get('BOOMSTAB_ROS_MSGS_PREFIX', '')
THIS_SITE = [p for p in sys.path if p.endswith('site-packages') and p.startswith(sys.prefix)]


def _ros_site(python: str) -> list[str]:
    result = subprocess.run(
        [python, '-c', 'import rclpy, sys, site; print(sys.version_info[:2]); '
                       'print("\\n".join(site.getsitepackages()))'],
        check=False, capture_output=True, text=True, timeout=60)
    if result.returncode != 0:
        return []
    version, *sites = result.stdout.splitlines()
    return sites if version == str(sys.version_info[:2]) else []


ROS_SITE = _ros_site(ROS_PYTHON) if ROS_PYTHON and MSGS_PREFIX else []
pytestmark = [
    pytest.mark.interop,
    pytest.mark.slow,
    pytest.mark.skipif(not ROS_SITE, reason=(
        'needs BOOMSTAB_ROS_PYTHON (a Python {}.{} with ROS 2 Jazzy rclpy) and '
        'BOOMSTAB_ROS_MSGS_PREFIX (boomstab_msgs built for it), see '
        'tests/middleware/make_ros_venv.sh'.format(*sys.version_info[:2]))),
]


def _rclpy_node(launcher: NodeLauncher, name: str, *ros_args: str) -> NodeProcess:
    sources = [str(REPO / package) for package in (
        'boomstab_middleware', 'boomstab_sim', 'boomstab_estimator', 'boomstab_controller')]
    msgs_site = [str(p) for p in Path(MSGS_PREFIX).glob('lib/python3*/site-packages')]
    env = {key: value for key, value in launcher.env.items() if key != 'BOOMSTAB_MIDDLEWARE'}
    env.update(
        PYTHONPATH=os.pathsep.join([*sources, *msgs_site, *ROS_SITE, *THIS_SITE]),
        LD_LIBRARY_PATH=os.pathsep.join(filter(None, [f'{MSGS_PREFIX}/lib',
                                                       env.get('LD_LIBRARY_PATH', '')])),
        AMENT_PREFIX_PATH=MSGS_PREFIX, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    process = NodeProcess([ROS_PYTHON, '-m', MODULES[name], '--ros-args', *NAMESPACE,
                           *ros_args], env, launcher.workdir)
    launcher.processes.append(process)
    return process


def test_rclpy_nodes_close_the_loop_like_the_in_process_chain(launcher: NodeLauncher) -> None:
    scenario = write_scenario(launcher.workdir / 'short.yaml', 0.3)
    out = launcher.workdir / 'observed.jsonl'
    launcher.env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'  # as the ROS side
    launcher.observer(out, '--recorder')
    _rclpy_node(launcher, 'estimator_node')
    _rclpy_node(launcher, 'controller_node')
    plant = _rclpy_node(launcher, 'plant_node', '-p', f'scenario_file:={scenario}',
                        '-p', 'recorder_window_steps:=5')
    assert plant.wait(timeout=120) == 0, plant.stderr()
    chain = run_chain(scenario)
    observed = read_observations(out)
    for topic, field, expected in (
            ('work_port/extend/pressure', 'fluid_pressure', chain.p_work_extend),
            ('valve/command', 'command', chain.u_valve),
            ('estimate', 'x_error', [row['x_error'] for row in chain.estimate]),
            ('estimate', 'p_chamber_piston', [row['p_chamber_piston'] for row in chain.estimate])):
        values = [observed[topic][stamp][field] for stamp in chain.stamps_ns]
        assert np.max(np.abs(np.array(values) - np.array(expected))) <= 1e-9, (topic, field)
    final = read_diagnostics(out, 'plant_node')[-1]
    assert final['step_timeouts'] == '0' and final['steps'] == str(len(chain.stamps_ns))
