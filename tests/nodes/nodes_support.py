"""Helpers for the node tests: node processes on the DDS backend in a random ROS_DOMAIN_ID,
a short scenario, the observer / fake recorder process and its output."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from domain_ids import fresh_domain_id  # type: ignore[import-not-found]

HERE = Path(__file__).resolve().parent
OBSERVER = HERE / 'node_observer.py'
BIN = Path(sys.executable).parent
MODULES = {'plant_node': 'boomstab_sim.plant_node',
           'estimator_node': 'boomstab_estimator.estimator_node',
           'controller_node': 'boomstab_controller.controller_node',
           'fault_injector_node': 'boomstab_sim.fault_injector_node'}
# The controller's estimate input behind the fault injector (as the bringup wires it).
INJECTED = ('-r', 'estimate:=estimate/injected')
NAMESPACE = ['-r', '__ns:=/boom']


def random_domain_id() -> int:
    """A random ROS_DOMAIN_ID in [1, 230] (parallel runs and leftovers do not cross-talk)."""
    return fresh_domain_id()

# A 0.3 s profile in the shape of the seed's Figure 14, shifted to start at 20 ms: full extend,
# stop, full retract, stop (1 ms steps: 300 steps).
SHORT_SCENARIO = """\
name: short_paper_shape
duration_s: {duration}
command:
  - {{t: 0.0, u: 0.0}}
  - {{t: 0.02, u: 1.0}}
  - {{t: {stop1}, u: 0.0}}
  - {{t: {retract}, u: -1.0}}
  - {{t: {stop2}, u: 0.0}}
"""


def write_scenario(path: Path, duration: float) -> Path:
    """A scenario of ``duration`` s with the Figure 14 sequence squeezed into it."""
    path.write_text(SHORT_SCENARIO.format(
        duration=duration, stop1=round(0.4 * duration, 3), retract=round(0.6 * duration, 3),
        stop2=round(0.8 * duration, 3)), encoding='utf-8')
    return path


class NodeProcess:
    """One node process with its stderr in a temporary file."""

    def __init__(self, argv: list[str], env: dict[str, str], cwd: Path) -> None:
        self.argv = argv
        self._stderr = tempfile.TemporaryFile(mode='w+')  # noqa: SIM115 - closed in close()
        self.process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=self._stderr,
                                        text=True, env=env, cwd=cwd)

    def stderr(self) -> str:
        self._stderr.seek(0)
        return self._stderr.read()

    def wait(self, timeout: float) -> int:
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f'{self.argv[:3]} still running after {timeout} s; stderr:\n'
                                 f'{self.stderr()}') from None

    def kill(self) -> None:
        """SIGKILL (a crash: no goodbye on the wire)."""
        self.process.kill()
        self.process.wait()

    def close(self) -> int:
        """SIGTERM, SIGKILL after 10 s; close the stderr file; return the exit status."""
        if self.process.poll() is None:
            self.process.terminate()
        try:
            status = self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.kill()
            status = self.process.returncode
        self._stderr.close()
        return status


class NodeLauncher:
    """Starts node processes in one domain; stops them all at teardown."""

    def __init__(self, domain_id: int, workdir: Path) -> None:
        self.domain_id = domain_id
        self.workdir = workdir
        self.env = {**os.environ, 'ROS_DOMAIN_ID': str(domain_id),
                    'BOOMSTAB_MIDDLEWARE': 'dds', 'PYTHONUNBUFFERED': '1'}
        self.env.pop('ROS_AUTOMATIC_DISCOVERY_RANGE', None)
        self.processes: list[NodeProcess] = []

    def node(self, name: str, *ros_args: str, console_script: bool = False) -> NodeProcess:
        """Start ``name`` (plant_node, ...) with ``--ros-args -r __ns:=/boom ros_args``."""
        program = ([str(BIN / name)] if console_script
                   else [sys.executable, '-m', MODULES[name]])
        return self._start([*program, '--ros-args', *NAMESPACE, *ros_args])

    def observer(self, out: Path, *args: str) -> NodeProcess:
        """Start the observer (``--recorder`` makes it a fake recorder)."""
        return self._start([sys.executable, str(OBSERVER), '--out', str(out), *args,
                            '--ros-args', *NAMESPACE])

    def _start(self, argv: list[str]) -> NodeProcess:
        process = NodeProcess(argv, self.env, self.workdir)
        self.processes.append(process)
        return process

    def close(self) -> None:
        for process in self.processes:
            process.close()


def read_observations(path: Path) -> dict[str, dict[int, dict[str, Any]]]:
    """Observer output: topic -> stamp (ns) -> the last record with that stamp."""
    by_topic: dict[str, dict[int, dict[str, Any]]] = {}
    for line in path.read_text(encoding='utf-8').splitlines():
        if line.strip():
            record = json.loads(line)
            by_topic.setdefault(record['topic'], {})[record['stamp_ns']] = record
    return by_topic


def read_diagnostics(path: Path, name_part: str) -> list[dict[str, str]]:
    """The values of every /diagnostics status whose name contains ``name_part``, in order."""
    rows = []
    for line in path.read_text(encoding='utf-8').splitlines():
        if '"/diagnostics"' in line:
            record = json.loads(line)
            if name_part in record['name']:
                rows.append(record['values'])
    return rows


def wait_until(predicate: Callable[[], bool], *, timeout: float, what: str) -> None:
    """Poll ``predicate`` every 20 ms until true; AssertionError naming ``what`` on timeout."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out after {timeout} s waiting for {what}')
        time.sleep(0.02)


def clock_count(path: Path) -> int:
    """How many /clock samples the observer has written so far."""
    if not path.exists():
        return 0
    return path.read_text(encoding='utf-8').count('"topic": "/clock"')


def peerless_node(context: Any, name: str, *args: str) -> Any:
    """A DDS backend node in this process, namespace /boom (its callbacks are fed directly)."""
    from boomstab_middleware.dds_backend import DdsNode  # noqa: PLC0415 - needs cyclonedds

    return DdsNode(name, ['--ros-args', '-r', '__ns:=/boom', *args], context=context)
