"""The bringup on real rclpy: the same bag, byte for byte, as on the DDS backend.

Needs the ROS 2 environment ``make`` builds (``.venv-ros``, see tests/middleware/ros_env.py):
skipped with the reason elsewhere, a failure under ``CI=true``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / 'tests' / 'middleware'))  # ros_env
from ros_env import require_ros  # type: ignore[import-not-found]  # noqa: E402,F401,I001

from boomstab_middleware.typestore import get_typestore  # noqa: E402
from domain_ids import fresh_domain_id  # type: ignore[import-not-found]  # noqa: E402
PACKAGES = ('boomstab_middleware', 'boomstab_sim', 'boomstab_estimator', 'boomstab_controller',
            'boomstab_bringup')
ROS_PYTHON = os.environ.get('BOOMSTAB_ROS_PYTHON')
MSGS_PREFIX = os.environ.get('BOOMSTAB_ROS_MSGS_PREFIX', '')
STEP_TOPICS = ('/clock', '/boom/work_port/extend/pressure', '/boom/work_port/retract/pressure',
               '/boom/operator/command', '/boom/valve/command', '/boom/estimate',
               '/boom/controller/state', '/boom/truth/chamber/piston/pressure',
               '/boom/truth/chamber/rod/pressure', '/boom/truth/boom_state')

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures('require_ros')]


def ros_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != 'BOOMSTAB_MIDDLEWARE'}
    site = [str(p) for p in Path(MSGS_PREFIX).glob('lib/python3*/site-packages')]
    env['PYTHONPATH'] = os.pathsep.join([*site, *(str(REPO / p) for p in PACKAGES)])
    env['LD_LIBRARY_PATH'] = os.pathsep.join(
        filter(None, [f'{MSGS_PREFIX}/lib', env.get('LD_LIBRARY_PATH', '')]))
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        filter(None, [MSGS_PREFIX, env.get('AMENT_PREFIX_PATH', '')]))
    return env


def bringup(python: str, backend: str, out: Path, scenario: Path,
            env: dict[str, str] | None, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [python, '-m', 'boomstab_bringup.bringup', '--backend', backend, '--scenario',
         str(scenario), '--out', str(out), '--domain-id', str(fresh_domain_id()),
         '--quiet', *extra], env=env, capture_output=True, text=True, timeout=240, check=False,
        cwd=out.parent)


def short_scenario(folder: Path) -> Path:
    """A 0.3 s scenario (301 steps) with both directions of command."""
    scenario = folder / 'short.yaml'
    scenario.write_text('name: short\nduration_s: 0.3\ncommand:\n  - {t: 0.0, u: 0.0}\n'
                        '  - {t: 0.05, u: 1.0}\n  - {t: 0.15, u: 0.0}\n  - {t: 0.2, u: -1.0}\n'
                        '  - {t: 0.25, u: 0.0}\n')
    return scenario


def decoded(bag: Path) -> dict[str, list[str]]:
    """Each topic's messages decoded (their repr: every field, exact floats)."""
    store = get_typestore()
    with Reader(bag) as reader:
        return {c.topic: [repr(store.deserialize_cdr(bytes(raw), c.msgtype))
                          for _, _, raw in reader.messages([c])] for c in reader.connections}


def numbers(tree: object, prefix: str = '') -> dict[str, float]:
    """Every number of a metrics.json tree by its dotted path."""
    if isinstance(tree, dict):
        return {k: v for key, value in tree.items()
                for k, v in numbers(value, f'{prefix}{key}.').items()}
    if isinstance(tree, (int, float)) and not isinstance(tree, bool):
        return {prefix.rstrip('.'): float(tree)}
    return {}


def messages(bag: Path) -> dict[str, list[bytes]]:
    with Reader(bag) as reader:
        return {c.topic: [bytes(raw) for _, _, raw in reader.messages([c])]
                for c in reader.connections}


def statuses(raw: list[bytes]) -> list[tuple[int, int, str, str, int]]:
    """(stamp ns, level, name, message, number of values) of each recorded status."""
    store = get_typestore()
    rows = []
    for data in raw:
        msg = store.deserialize_cdr(data, 'diagnostic_msgs/msg/DiagnosticArray')
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        rows += [(stamp, int(s.level), s.name, s.message, len(s.values)) for s in msg.status]
    return sorted(rows)


def test_composed_nodes_give_the_same_numbers_as_separate_processes(tmp_path: Path) -> None:
    """One process on one executor (--composed) against four processes, both on rclpy.

    Lockstep: every per-step topic field for field (decoded: within one process Fast DDS
    hands the recorder the CDR without the trailing padding to 4 bytes), and every figure of
    metrics.json to 1e-9 (relative), except the bringup block (wall time, how the run went).
    """
    assert ROS_PYTHON is not None
    scenario = short_scenario(tmp_path)
    separate = bringup(ROS_PYTHON, 'rclpy', tmp_path / 'separate', scenario, ros_env())
    assert separate.returncode == 0, separate.stderr
    composed = bringup(ROS_PYTHON, 'rclpy', tmp_path / 'composed', scenario, ros_env(),
                       '--composed')
    assert composed.returncode == 0, composed.stderr
    assert sorted(p.name for p in (tmp_path / 'composed' / 'logs').iterdir()) == [
        'composed.log']
    in_one = decoded(tmp_path / 'composed' / 'bag')
    in_four = decoded(tmp_path / 'separate' / 'bag')
    for topic in STEP_TOPICS:
        assert len(in_one[topic]) == 301, topic
        assert in_one[topic] == in_four[topic], topic
    one = numbers(json.loads((tmp_path / 'composed' / 'metrics.json').read_text()))
    four = numbers(json.loads((tmp_path / 'separate' / 'metrics.json').read_text()))
    figures = {key for key in four if not key.startswith('bringup.')}
    assert len(figures) > 5
    assert figures <= set(one)
    for key in sorted(figures):
        assert one[key] == pytest.approx(four[key], rel=1e-9, abs=1e-12), key


def test_rclpy_bringup_records_the_same_bytes_as_the_dds_backend(tmp_path: Path) -> None:
    assert ROS_PYTHON is not None
    probe = subprocess.run([ROS_PYTHON, '-c', 'import rclpy, numba, rosbags, boomstab_msgs.msg'],
                           env=ros_env(), capture_output=True, text=True, check=False)
    assert probe.returncode == 0, f'ROS Python lacks a package: {probe.stderr.strip()}'
    scenario = short_scenario(tmp_path)
    ros = bringup(ROS_PYTHON, 'rclpy', tmp_path / 'rclpy', scenario, ros_env())
    assert ros.returncode == 0, ros.stderr
    dds = bringup(sys.executable, 'dds', tmp_path / 'dds', scenario, None)
    assert dds.returncode == 0, dds.stderr
    on_rclpy = messages(tmp_path / 'rclpy' / 'bag')
    on_dds = messages(tmp_path / 'dds' / 'bag')
    assert set(on_rclpy) == set(on_dds)
    for topic in STEP_TOPICS:
        assert len(on_rclpy[topic]) == 301, topic
        assert on_rclpy[topic] == on_dds[topic], topic
    # /diagnostics: same count, and decoded, the same statuses (name, level, message) in the
    # same order per node; the counters may differ only in the start-up resends.
    assert len(on_rclpy['/diagnostics']) == len(on_dds['/diagnostics'])
    assert statuses(on_rclpy['/diagnostics']) == statuses(on_dds['/diagnostics'])
