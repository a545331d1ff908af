"""The real-time bringup (plant on the wall clock): metrics.json carries the deadline accounting.

Behaviour only: the block is there and its counts agree with one another, with the bag and with
the plant's last /diagnostics status. How many periods were missed depends on the machine's load
and is never asserted (bench/bench_realtime.py measures it).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from domain_ids import fresh_domain_id  # type: ignore[import-not-found]
from rosbags.rosbag2 import Reader

from boomstab_middleware.typestore import get_typestore

DURATION_S = 0.3  # s: 300 periods of 1 ms
PERIODS = 301  # steps 0..300, each one period


def plant_status(bag: Path) -> dict[str, str]:
    """The values of the plant's last /diagnostics status in the bag."""
    store = get_typestore()
    last: dict[str, str] = {}
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == '/diagnostics']
        for _, _, raw in reader.messages(connections):
            msg = store.deserialize_cdr(raw, 'diagnostic_msgs/msg/DiagnosticArray')
            for status in msg.status:
                if status.name.endswith('plant_node: plant'):
                    last = {kv.key: kv.value for kv in status.values}
    return last


@pytest.mark.slow
def test_realtime_metrics_have_a_consistent_realtime_block(tmp_path: Path) -> None:
    scenario = tmp_path / 'short.yaml'
    scenario.write_text(f'name: short\nduration_s: {DURATION_S}\ncommand:\n'
                        '  - {t: 0.0, u: 0.0}\n  - {t: 0.05, u: 1.0}\n  - {t: 0.2, u: 0.0}\n')
    out = tmp_path / 'out'
    done = subprocess.run(
        [sys.executable, '-m', 'boomstab_bringup.bringup', '--realtime', '--scenario',
         str(scenario), '--out', str(out), '--domain-id', str(fresh_domain_id()), '--quiet',
         # statuses every 0.1 s of plant time, so the bag holds some from during the run (the
         # one the plant sends after its last period may come after the recorder stopped)
         '--param', 'plant_node:diagnostics_period_s:=0.1'],
        capture_output=True, text=True, timeout=240, check=False)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['bringup']['mode'] == 'realtime'
    block = metrics['realtime']
    assert block['backend'] == 'dds'
    assert block['period_s'] == pytest.approx(1e-3)
    # every step the plant published is one period counted, and the bag holds each step
    assert block['periods'] == PERIODS == metrics['bringup']['samples']
    assert 0 <= block['unanswered'] <= block['misses'] <= block['periods']
    assert block['late_received'] <= block['misses']
    assert block['miss_fraction'] == pytest.approx(block['misses'] / block['periods'])
    assert block['plant_s'] == pytest.approx(PERIODS * 1e-3)
    assert block['wall_per_plant'] == pytest.approx(1.0 + block['slip_s'] / block['plant_s'])
    latencies = [block[f'latency_{name}_s'] for name in ('p50', 'p99', 'max')]
    if block['unanswered'] < block['periods']:  # at least one command came
        assert 0.0 < latencies[0] <= latencies[1] <= latencies[2]
    # the plant printed the same figures it published on /diagnostics
    log = (out / 'logs' / 'plant_node.log').read_text()
    assert sum(line.startswith('deadlines: ') for line in log.splitlines()) == 1
    status = plant_status(out / 'bag')
    assert status['lockstep'] == 'False'
    assert int(status['deadline_periods']) <= block['periods']
    assert int(status['deadline_misses']) <= block['misses']
    assert math.isfinite(float(status['deadline_miss_fraction']))


@pytest.mark.slow
def test_lockstep_metrics_have_no_realtime_block(tmp_path: Path) -> None:
    scenario = tmp_path / 'short.yaml'
    scenario.write_text('name: short\nduration_s: 0.05\ncommand:\n  - {t: 0.0, u: 0.0}\n')
    out = tmp_path / 'out'
    done = subprocess.run(
        [sys.executable, '-m', 'boomstab_bringup.bringup', '--scenario', str(scenario),
         '--out', str(out), '--domain-id', str(fresh_domain_id()), '--quiet'],
        capture_output=True, text=True, timeout=240, check=False)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((out / 'metrics.json').read_text())
    assert 'realtime' not in metrics
    assert 'deadlines:' not in (out / 'logs' / 'plant_node.log').read_text()
    assert 'deadline_periods' not in plant_status(out / 'bag')
