"""``boomstab replay`` of a single .mcap file as Foxglove and the ``mcap`` CLI write it.

The file is written with the ``mcap`` library (what Foxglove and the CLI are built on): one
file, no metadata.yaml, chunks compressed with LZ4 (which the project's own MCAP scanner does
not read; bagread falls back to the library) or Zstandard, ``ros2msg`` schemas and CDR
messages. ``mcap-ros2-support`` decodes the same file to the same values, and the replay of
each file equals the replay of the rosbag2 bag it was copied from.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader

from boomstab_bringup import cli
from boomstab_bringup.recording.bagread import read_bag
from boomstab_bringup.recording.loopbag import write_run_bag
from boomstab_bringup.replay import replay_bag
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.commands.sim import build_controller
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

DURATION_S = 2.5  # s: rest, then the start of the paper's extension at 2 s
STEPS = 2501


@pytest.fixture(scope='module')
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Path:
    scenario = dataclasses.replace(load_scenario(paper_scenario_path()), duration_s=DURATION_S)
    estimator, controller = build_controller('fuzzy_pd')
    record = run_closed_loop(scenario, plant_params=load_plant_params(), estimator=estimator,
                             controller=controller)
    return write_run_bag(record, tmp_path_factory.mktemp('rec') / 'bag')


def copy_to_mcap(bag: Path, target: Path, compression: CompressionType) -> Path:
    """Every message of ``bag`` into one .mcap file written by the mcap library."""
    with Reader(bag) as reader, target.open('wb') as stream:
        writer = Writer(stream, compression=compression)
        writer.start(profile='ros2', library='foxglove-style test writer')
        channels = {}
        for conn in reader.connections:
            schema = writer.register_schema(name=conn.msgtype, encoding='ros2msg',
                                            data=conn.msgdef.data.encode())
            channels[conn.id] = writer.register_channel(topic=conn.topic,
                                                        message_encoding='cdr',
                                                        schema_id=schema)
        for conn, t_ns, raw in reader.messages():
            writer.add_message(channel_id=channels[conn.id], log_time=t_ns, data=bytes(raw),
                               publish_time=t_ns)
        writer.finish()
    return target


@pytest.mark.parametrize('compression', [CompressionType.LZ4, CompressionType.ZSTD])
def test_a_single_mcap_file_replays_like_the_bag_it_came_from(
        recorded: Path, tmp_path: Path, compression: CompressionType) -> None:
    file = copy_to_mcap(recorded, tmp_path / f'rig_{compression.name.lower()}.mcap', compression)
    assert not (tmp_path / 'metadata.yaml').exists()
    contents = read_bag(file)
    assert contents.problem == ''
    with Reader(recorded) as reader:
        assert contents.topics() == {c.topic: c.msgtype for c in reader.connections}
        assert len(contents.messages) == sum(c.msgcount for c in reader.connections)

    # mcap-ros2-support (Foxglove's ROS 2 decoder) reads the file to the same values.
    with file.open('rb') as stream:
        decoded = [(channel.topic, message) for _schema, channel, _raw, message in
                   make_reader(stream, decoder_factories=[DecoderFactory()])
                   .iter_decoded_messages(topics=['/boom/work_port/extend/pressure'])]
    assert len(decoded) == STEPS
    ours = [contents.typestore.deserialize_cdr(raw, conn.msgtype).fluid_pressure
            for conn, _t, raw in contents.iter_messages()
            if conn.topic == '/boom/work_port/extend/pressure']
    assert [message.fluid_pressure for _topic, message in decoded] == ours

    from_file = replay_bag(file, tmp_path / 'from_file')
    from_bag = replay_bag(recorded, tmp_path / 'from_bag')
    assert from_file.estimates == from_bag.estimates == STEPS
    assert {**from_file.accuracy, 'source_bag': ''} == {**from_bag.accuracy, 'source_bag': ''}
    accuracy = json.loads((tmp_path / 'from_file' / 'accuracy.json').read_text())
    assert accuracy['recorded_estimate_max_abs_diff']['x_hat'] < 1e-9


def test_boomstab_replay_command_reads_the_file(recorded: Path, tmp_path: Path) -> None:
    file = copy_to_mcap(recorded, tmp_path / 'rig.mcap', CompressionType.LZ4)
    assert cli.main(['replay', str(file), '--out', str(tmp_path / 'out')]) == 0
    assert (tmp_path / 'out' / 'accuracy.json').is_file()
