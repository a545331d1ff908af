"""Bags from others are untrusted input: a clear error naming the file, or a full replay.

From a 0.3 s in-process run recorded as a bag (301 steps):

- no ``metadata.yaml``: the MCAP file is read on its own, all 301 steps replayed;
- wrong storage (the MCAP file renamed ``.db3``): exit 1, one line naming the folder and the
  missing storage file;
- not MCAP at all: exit 1 naming the file ("not an MCAP file");
- an extra topic of a type nobody knows (its schema in the bag): copied, all steps replayed.

Truncated and corrupted bags are tests/replay/test_replay.py's (replayed as far as readable).
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import get_types_from_msg

from boomstab_bringup import cli
from boomstab_bringup.recording.loopbag import write_run_bag
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.commands.sim import build_controller
from boomstab_middleware.typestore import get_typestore
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

STEPS = 301


@pytest.fixture(scope='module')
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    scenario = dataclasses.replace(load_scenario(paper_scenario_path()), duration_s=0.3)
    estimator, controller = build_controller('fuzzy_pd')
    record = run_closed_loop(scenario, plant_params=load_plant_params(), estimator=estimator,
                             controller=controller)
    return write_run_bag(record, tmp_path_factory.mktemp('rec') / 'bag')


def _estimates(folder: Path) -> int:
    with Reader(folder) as reader:
        return sum(c.msgcount for c in reader.connections if c.topic == '/boom/replay/estimate')


def _copy(bag: Path, target: Path) -> Path:
    shutil.copytree(bag, target)
    return target


def test_missing_metadata_is_replayed_from_the_mcap_file(bag: Path, tmp_path: Path) -> None:
    damaged = _copy(bag, tmp_path / 'nometa')
    (damaged / 'metadata.yaml').unlink()
    assert cli.main(['replay', str(damaged), '--out', str(tmp_path / 'out')]) == 0
    assert _estimates(tmp_path / 'out' / 'bag') == STEPS


@pytest.mark.parametrize(('how', 'words'), [
    ('wrong_storage', 'not a readable bag'), ('not_mcap', 'not an MCAP file')])
def test_unreadable_storage_is_named(bag: Path, tmp_path: Path, how: str, words: str,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    damaged = _copy(bag, tmp_path / how)
    mcap = next(damaged.glob('*.mcap'))
    if how == 'wrong_storage':
        mcap.rename(damaged / 'bag.db3')
    else:
        mcap.write_bytes(b'not an mcap file' * 8)
    assert cli.main(['replay', str(damaged), '--out', str(tmp_path / 'out')]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and str(damaged) in err[0]


def test_unknown_message_type_is_copied_and_the_rest_replayed(bag: Path, tmp_path: Path) -> None:
    typestore = get_typestore()
    typestore.register(get_types_from_msg('float64 value\nstring note', 'acme_msgs/msg/Blob'))
    blob_type = typestore.types['acme_msgs/msg/Blob']
    foreign = tmp_path / 'foreign'
    with Reader(bag) as reader, Writer(foreign, version=9,
                                       storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=typestore)
                       for c in reader.connections}
        blob = writer.add_connection('/rig/blob', 'acme_msgs/msg/Blob', typestore=typestore)
        for connection, t_ns, raw in reader.messages():
            writer.write(connections[connection.id], t_ns, raw)
        for k in range(10):
            writer.write(blob, k * 1_000_000, typestore.serialize_cdr(
                blob_type(value=1.0, note='x'), 'acme_msgs/msg/Blob'))
    assert cli.main(['replay', str(foreign), '--out', str(tmp_path / 'out')]) == 0
    out = tmp_path / 'out' / 'bag'
    assert _estimates(out) == STEPS
    with Reader(out) as reader:
        assert {c.topic: c.msgcount for c in reader.connections}['/rig/blob'] == 10
