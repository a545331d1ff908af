"""Scheduled kills through the bringup: the run goes on or stops as the safety rules say.

- ``kill estimator_node`` before step 200 of a 0.5 s run: the controller falls back to the
  operator's command from step 201 (source FALLBACK on every later valve command), the run
  goes on to its end, the bringup exits 0 and metrics.json lists the kill.
- ``kill controller_node`` before step 200: the plant gets no valve command (its valve goes to
  closed centre), the bringup stops the run and exits 1 naming the controller; the bag is
  closed and holds no valve command after step 199.
- a sensor dropout (extend transducer, steps 150-249) under the bringup: the recorder leaves
  the silent topic out of its progress, the run completes with every other step topic whole.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from domain_ids import fresh_domain_id  # type: ignore[import-not-found]
from rosbags.rosbag2 import Reader

from boomstab_middleware.typestore import get_typestore

N_STEPS = 501
SCENARIO: dict[str, Any] = {
    'name': 'kill', 'duration_s': 0.5,
    'command': [{'t': 0.0, 'u': 0.0}, {'t': 0.05, 'u': 1.0}, {'t': 0.3, 'u': 0.0}]}
FALLBACK = 2  # boomstab_msgs/ValveCommand.FALLBACK


def _bringup(tmp_path: Path, fault: dict[str, Any]) -> tuple[subprocess.CompletedProcess[str],
                                                              Path]:
    scenario = tmp_path / 'scenario.yaml'
    scenario.write_text(yaml.safe_dump({**SCENARIO, 'faults': [fault]}), encoding='utf-8')
    out = tmp_path / 'out'
    result = subprocess.run(
        [sys.executable, '-m', 'boomstab_bringup.bringup', '--scenario', str(scenario), '--out',
         str(out), '--domain-id', str(fresh_domain_id()), '--quiet'],
        capture_output=True, text=True, timeout=300, check=False)
    return result, out


def _messages(bag: Path, topic: str) -> dict[int, Any]:
    typestore = get_typestore()
    out = {}
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        for connection, _, raw in reader.messages(connections=connections):
            msg = typestore.deserialize_cdr(raw, connection.msgtype)
            stamp = msg.clock if topic == '/clock' else msg.header.stamp
            out[stamp.sec * 1_000_000_000 + stamp.nanosec] = msg
    return out


@pytest.mark.slow
def test_killed_estimator_falls_back_and_the_run_completes(tmp_path: Path) -> None:
    result, out = _bringup(tmp_path, {'t': 0.2, 'kind': 'kill', 'target': 'estimator_node'})
    assert result.returncode == 0, result.stderr
    metrics = json.loads((out / 'metrics.json').read_text(encoding='utf-8'))
    assert metrics['bringup']['killed'] == [{'node': 'estimator_node', 'before_step': 200}]
    valve = _messages(out / 'bag', '/boom/valve/command')
    assert sorted(valve) == [k * 1_000_000 for k in range(N_STEPS)]
    assert [k for k in range(N_STEPS) if valve[k * 1_000_000].source == FALLBACK] == list(
        range(201, N_STEPS))
    assert sorted(_messages(out / 'bag', '/boom/estimate')) == [
        k * 1_000_000 for k in range(200)]


@pytest.mark.slow
def test_killed_controller_stops_the_run(tmp_path: Path) -> None:
    result, out = _bringup(tmp_path, {'t': 0.2, 'kind': 'kill', 'target': 'controller_node'})
    assert result.returncode == 1
    assert 'controller_node killed by signal SIGKILL' in result.stderr
    assert (out / 'bag' / 'metadata.yaml').exists()
    valve = _messages(out / 'bag', '/boom/valve/command')
    assert sorted(valve) == [k * 1_000_000 for k in range(200)]
    assert not (out / 'metrics.json').exists()


@pytest.mark.slow
def test_sensor_dropout_under_the_bringup_completes(tmp_path: Path) -> None:
    result, out = _bringup(tmp_path, {'t': 0.15, 'kind': 'dropout',
                                      'target': 'work_port/extend', 'duration_s': 0.1})
    assert result.returncode == 0, result.stderr
    bag = out / 'bag'
    extend = _messages(bag, '/boom/work_port/extend/pressure')
    assert sorted(extend) == [k * 1_000_000 for k in (*range(150), *range(250, N_STEPS))]
    for topic in ('/clock', '/boom/work_port/retract/pressure', '/boom/valve/command'):
        assert sorted(_messages(bag, topic)) == [k * 1_000_000 for k in range(N_STEPS)], topic
    valve = _messages(bag, '/boom/valve/command')
    assert all(valve[k * 1_000_000].source == FALLBACK for k in range(151, 250))


def test_the_plants_gap_report_is_collected() -> None:
    from boomstab_bringup.children import FaultKiller  # noqa: PLC0415
    from boomstab_middleware.events import parse_event  # noqa: PLC0415

    killer = FaultKiller()
    killer.supervisor = object()  # type: ignore[assignment]  # only checked for None
    line = 'boomstab-event: {"event": "controller_gap", "gap_s": 3.019, "closed_centre_steps": 6}'
    event = parse_event(line)
    assert event is not None
    killer.on_event('plant_node', event)
    killer.on_event('controller_node', event)  # not the plant's: ignored
    assert killer.gaps == [(3.019, 6)]
    assert parse_event('fault: gap 3.019000 s 6 steps') is None  # a log line, not an event
