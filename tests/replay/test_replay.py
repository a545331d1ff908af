"""boomstab replay: recorded bags through the estimator offline, foreign and damaged bags."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from boomstab_bringup import cli
from boomstab_bringup.recording import BagRecorder
from boomstab_bringup.recording.loopbag import read_loop_bag, write_run_bag
from boomstab_bringup.replay import ReplayError, load_topic_map, replay_bag
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.commands.sim import build_controller
from boomstab_middleware.paramfile import ConfigError
from boomstab_middleware.typestore import get_typestore
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

DURATION_S = 3.0  # s: rest, then the start of the paper's extension at 2 s
STEPS = 3001
P_ATM = 101325.0  # Pa, gauge <-> absolute in the foreign bag


@pytest.fixture(scope='module')
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object]:
    scenario = dataclasses.replace(load_scenario(paper_scenario_path()), duration_s=DURATION_S)
    estimator, controller = build_controller('fuzzy_pd')
    record = run_closed_loop(scenario, plant_params=load_plant_params(), estimator=estimator,
                             controller=controller)
    bag = write_run_bag(record, tmp_path_factory.mktemp('rec') / 'bag')
    return bag, record


def counts(bag: Path) -> dict[str, int]:
    with Reader(bag) as reader:
        return {c.topic: c.msgcount for c in reader.connections}


def test_replay_copies_everything_adds_estimates_and_matches_the_live_estimator(
        recorded, tmp_path: Path) -> None:
    bag, record = recorded
    result = replay_bag(bag, tmp_path / 'out')
    assert result.estimates == STEPS
    out_counts = counts(result.out_bag)
    assert out_counts.pop('/boom/replay/estimate') == STEPS
    assert out_counts == counts(bag)
    accuracy = json.loads((tmp_path / 'out' / 'accuracy.json').read_text())
    assert set(accuracy['estimator']) == {'p_chamber_piston_rmse_pa', 'p_chamber_rod_rmse_pa',
                                          'position_rmse_m', 'position_final_error_m'}
    assert accuracy['truth_samples'] == STEPS
    # The offline estimates are the ones the loop's estimator produced (same inputs, timing).
    diff = accuracy['recorded_estimate_max_abs_diff']
    assert diff['x_hat'] < 1e-9 and diff['p_chamber_piston'] < 1e-3  # Pa, of ~1e7
    replayed = read_loop_bag(result.out_bag, estimate_topic='/boom/replay/estimate')
    np.testing.assert_allclose(replayed['x_hat'], record['x_hat'], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(replayed['mode'], record['mode'])
    expected_rmse = float(np.sqrt(np.mean((record['x_hat'] - record['position']) ** 2)))
    assert accuracy['estimator']['position_rmse_m'] == pytest.approx(expected_rmse, rel=1e-6)


def test_replay_twice_into_the_same_folder_overwrites(recorded, tmp_path: Path) -> None:
    bag, _ = recorded
    first = replay_bag(bag, tmp_path / 'out')
    second = replay_bag(bag, tmp_path / 'out')
    assert counts(first.out_bag) == counts(second.out_bag)


def write_foreign_bag(source: Path, target: Path, *, with_commands: bool = True) -> None:
    """Somebody else's bag: other names, bar gauge pressures, the command as std_msgs/Float64."""
    typestore = get_typestore()
    types = typestore.types
    loop = read_loop_bag(source)
    with BagRecorder(target, typestore=typestore) as bag:
        bag.add_topic('/rig/pwe_bar', 'sensor_msgs/msg/FluidPressure')
        bag.add_topic('/rig/pwr_bar', 'sensor_msgs/msg/FluidPressure')
        if with_commands:
            bag.add_topic('/rig/joystick', 'std_msgs/msg/Float64')
        for k, t_s in enumerate(loop.t):
            t_ns = round(t_s * 1e9)
            header = types['std_msgs/msg/Header'](
                stamp=types['builtin_interfaces/msg/Time'](sec=t_ns // 10**9,
                                                           nanosec=t_ns % 10**9), frame_id='')
            for topic, name in (('/rig/pwe_bar', 'p_work_extend'),
                                ('/rig/pwr_bar', 'p_work_retract')):
                msg = types['sensor_msgs/msg/FluidPressure'](
                    header=header, fluid_pressure=(loop[name][k] - P_ATM) / 1e5, variance=0.0)
                bag.write(topic, t_ns,
                          typestore.serialize_cdr(msg, 'sensor_msgs/msg/FluidPressure'))
            if with_commands:
                bag.write('/rig/joystick', t_ns, typestore.serialize_cdr(
                    types['std_msgs/msg/Float64'](data=loop['u_operator'][k]),
                    'std_msgs/msg/Float64'))


def test_foreign_bag_with_a_topic_map(recorded, tmp_path: Path) -> None:
    bag, _ = recorded
    foreign = tmp_path / 'foreign'
    write_foreign_bag(bag, foreign)
    topic_file = tmp_path / 'topics.yaml'
    topic_file.write_text(yaml.safe_dump({'inputs': {
        'p_work_extend': {'topic': '/rig/pwe_bar', 'scale': 1e5, 'offset': P_ATM},
        'p_work_retract': {'topic': '/rig/pwr_bar', 'scale': 1e5, 'offset': P_ATM,
                           'type': 'sensor_msgs/msg/FluidPressure'},
        'u_operator': {'topic': '/rig/joystick', 'type': 'std_msgs/msg/Float64'},
        'u_valve': '/rig/none'}}))
    assert cli.main(['replay', str(foreign), '--out', str(tmp_path / 'out'),
                     '--topics', str(topic_file)]) == 0
    out = counts(tmp_path / 'out' / 'bag')
    assert out['/boom/replay/estimate'] == STEPS and out['/rig/joystick'] == STEPS
    assert not (tmp_path / 'out' / 'accuracy.json').exists()  # no truth in that bag


def test_bag_without_commands_is_an_error_that_says_so(recorded, tmp_path: Path) -> None:
    bag, _ = recorded
    foreign = tmp_path / 'foreign'
    write_foreign_bag(bag, foreign, with_commands=False)
    topic_map = load_topic_map(None)
    topic_map = dataclasses.replace(topic_map, inputs={
        **topic_map.inputs,
        'p_work_extend': dataclasses.replace(topic_map.inputs['p_work_extend'],
                                             topic='/rig/pwe_bar'),
        'p_work_retract': dataclasses.replace(topic_map.inputs['p_work_retract'],
                                              topic='/rig/pwr_bar')})
    with pytest.raises(ReplayError, match='has no commands'):
        replay_bag(foreign, tmp_path / 'out', topic_map=topic_map)
    assert not (tmp_path / 'out' / 'bag').exists()


def damage(bag: Path, target: Path, how: str) -> Path:
    target.mkdir()
    data = bytearray(next(bag.glob('*.mcap')).read_bytes())
    if how == 'truncated':
        data = data[:len(data) * 2 // 3]
    else:
        middle = len(data) // 2
        data[middle:middle + 64] = bytes(64 * [0xA5])
    (target / 'damaged.mcap').write_bytes(bytes(data))
    (target / 'metadata.yaml').write_text((bag / 'metadata.yaml').read_text().replace(
        'bag.mcap', 'damaged.mcap'))
    return target


@pytest.mark.parametrize('how', ['truncated', 'corrupt'])
def test_damaged_bag_is_replayed_as_far_as_it_reads_then_reported(
        recorded, tmp_path: Path, how: str, capsys: pytest.CaptureFixture[str]) -> None:
    bag, _ = recorded
    damaged = damage(bag, tmp_path / how, how)
    status = cli.main(['replay', str(damaged), '--out', str(tmp_path / 'out')])
    err = capsys.readouterr().err
    assert status == 1
    assert f'{damaged / "damaged.mcap"}: {how}' in err
    assert 'replayed what could be read' in err
    out = counts(tmp_path / 'out' / 'bag')
    assert 0 < out['/boom/replay/estimate'] < STEPS
    accuracy = json.loads((tmp_path / 'out' / 'accuracy.json').read_text())
    assert how in accuracy['problem']


def test_not_a_bag_and_bad_topic_files(tmp_path: Path) -> None:
    with pytest.raises(ReplayError, match='no such bag'):
        replay_bag(tmp_path / 'missing', tmp_path / 'out')
    bad = tmp_path / 'topics.yaml'
    bad.write_text('inputs: {p_work_sideways: /x}\n')
    with pytest.raises(ConfigError, match=r"inputs\.p_work_sideways.*unknown signal"):
        load_topic_map(bad)
    bad.write_text('inputs: {p_work_extend: {topic: relative/name}}\n')
    with pytest.raises(ConfigError, match='fully qualified'):
        load_topic_map(bad)


def test_shipped_topic_map_is_the_default() -> None:
    shipped = Path(__file__).parents[2] / 'boomstab_bringup' / 'config' / 'replay_topics.yaml'
    assert load_topic_map(shipped) == load_topic_map(None)


def test_sqlite3_bag_from_another_recorder(recorded, tmp_path: Path) -> None:
    """A rosbag2 bag in sqlite3 storage (ros2 bag record's other format) replays the same."""
    bag, _ = recorded
    typestore = get_typestore()
    sqlite_bag = tmp_path / 'sqlite_bag'
    with Reader(bag) as reader, Writer(sqlite_bag, version=8,
                                       storage_plugin=StoragePlugin.SQLITE3) as writer:
        connections = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=typestore)
                       for c in reader.connections}
        for conn, t_ns, raw in reader.messages():
            writer.write(connections[conn.id], t_ns, raw)
    assert list(sqlite_bag.glob('*.db3'))
    from_mcap = replay_bag(bag, tmp_path / 'a')
    from_sqlite = replay_bag(sqlite_bag, tmp_path / 'b')
    assert from_sqlite.estimates == from_mcap.estimates == STEPS
    assert from_sqlite.accuracy['estimator'] == from_mcap.accuracy['estimator']
