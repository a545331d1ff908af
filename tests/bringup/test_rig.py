"""The rig case: estimator and controller in real time against the driver stand-in.

Counts, not timings: paced (each sample's answer awaited before the next), every sample of the
driver is answered by exactly one valve command of its stamp, whatever the load; the bag holds
the pressures, operator commands, estimates and valve commands of the run.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from domain_ids import fresh_domain_id  # type: ignore[import-not-found]
from rosbags.rosbag2 import Reader

from boomstab_bringup import cli
from boomstab_bringup.rig_driver import load_samples
from boomstab_middleware.typestore import get_typestore

pytestmark = pytest.mark.slow


def test_rig_answers_every_sample(tmp_path: Path) -> None:
    scenario = tmp_path / 'rig.yaml'
    scenario.write_text('name: rig\nduration_s: 0.3\ncommand:\n  - {t: 0.0, u: 0.0}\n'
                        '  - {t: 0.05, u: 1.0}\n  - {t: 0.2, u: 0.0}\n')
    out = tmp_path / 'rig'
    assert cli.main(['rig', '--source', str(scenario), '--paced', '--out', str(out),
                     '--backend', 'dds', '--domain-id', str(fresh_domain_id())]) == 0
    summary = json.loads((out / 'rig.json').read_text())
    assert summary['samples'] == 301
    assert summary['answered'] == 301
    store = get_typestore()
    stamps: dict[str, set[int]] = {}
    with Reader(out / 'bag') as reader:
        for connection, _, raw in reader.messages():
            msg = store.deserialize_cdr(bytes(raw), connection.msgtype)
            stamps.setdefault(connection.topic, set()).add(
                msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
    # Paced, an unanswered sample is sent again with its stamp: 301 samples, each answered.
    assert len(stamps['/boom/operator/command']) == 301
    assert stamps['/boom/valve/command'] == stamps['/boom/operator/command']
    assert stamps['/boom/estimate'] <= stamps['/boom/operator/command']


def test_rig_driver_samples_follow_the_scenario(tmp_path: Path) -> None:
    """From a scenario: one sample per period, the operator profile, the plant's pressures."""
    scenario = tmp_path / 'rig.yaml'
    scenario.write_text('name: rig\nduration_s: 0.1\ncommand:\n  - {t: 0.0, u: 0.0}\n'
                        '  - {t: 0.05, u: 1.0}\n')
    samples = load_samples(str(scenario), period_s=1e-3, duration_s=0.0)
    assert samples.u_operator.size == samples.p_work_extend.size == 101
    assert set(samples.u_operator[:50]) == {0.0}
    assert set(samples.u_operator[50:]) == {1.0}
    # The valve opens towards extension at 0.05 s: the extend work port rises above its rest.
    assert samples.p_work_extend[-1] > samples.p_work_extend[49]
    assert load_samples(str(scenario), period_s=1e-3, duration_s=0.02).u_operator.size == 21
