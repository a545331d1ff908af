"""MCAP recording: what is written is read back, and a SIGKILLed recorder is recoverable."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from boomstab_bringup.recording import (
    QOS_SENSOR_DATA,
    BagRecorder,
    BagRecoveryError,
    reindex_bag,
    scan_mcap,
)

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
FLUID = 'sensor_msgs/msg/FluidPressure'


def fluid_cdr(t_ns: int, pressure_pa: float) -> bytes:
    msg_cls = TYPESTORE.types[FLUID]
    header = TYPESTORE.types['std_msgs/msg/Header'](
        stamp=TYPESTORE.types['builtin_interfaces/msg/Time'](
            sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000),
        frame_id='')
    return bytes(TYPESTORE.serialize_cdr(
        msg_cls(header=header, fluid_pressure=pressure_pa, variance=0.0), FLUID))


def test_roundtrip_counts_types_and_qos(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    with BagRecorder(bag, typestore=TYPESTORE, flush_period_s=0.1) as recorder:
        recorder.add_topic('/boom/work_port/extend/pressure', FLUID)
        recorder.add_topic('/boom/work_port/retract/pressure', FLUID, qos=QOS_SENSOR_DATA)
        for k in range(2000):
            t_ns = k * 1_000_000
            recorder.write('/boom/work_port/extend/pressure', t_ns, fluid_cdr(t_ns, 1e5 + k))
            if k % 2 == 0:
                recorder.write('/boom/work_port/retract/pressure', t_ns, fluid_cdr(t_ns, 2e5))
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts == {'/boom/work_port/extend/pressure': 2000,
                          '/boom/work_port/retract/pressure': 1000}
        conn = next(c for c in reader.connections if c.topic.endswith('extend/pressure'))
        assert conn.digest == TYPESTORE.hash_rihs01(FLUID)
        assert conn.ext.offered_qos_profiles[0].depth == 10
        values = [TYPESTORE.deserialize_cdr(raw, FLUID).fluid_pressure
                  for c, _, raw in reader.messages([conn])]
    assert values == [1e5 + k for k in range(2000)]
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    hashes = {entry['topic_metadata']['type_description_hash']
              for entry in meta['topics_with_message_count']}
    assert hashes == {TYPESTORE.hash_rihs01(FLUID)}


def test_topic_type_conflict_and_unknown_topic(tmp_path: Path) -> None:
    with BagRecorder(tmp_path / 'bag', typestore=TYPESTORE) as recorder:
        recorder.add_topic('/a', FLUID)
        recorder.add_topic('/a', FLUID)
        with pytest.raises(ValueError, match='already recorded as'):
            recorder.add_topic('/a', 'std_msgs/msg/String')
        with pytest.raises(KeyError, match='not registered'):
            recorder.write('/b', 0, b'')


RECORDER_SCRIPT = textwrap.dedent('''
    import sys, time
    from boomstab_bringup.recording import BagRecorder
    from rosbags.typesys import Stores, get_typestore
    sys.path.insert(0, sys.argv[2])
    from test_recording import fluid_cdr
    ts = get_typestore(Stores.ROS2_JAZZY)
    rec = BagRecorder(sys.argv[1], typestore=ts, flush_period_s=0.25)
    rec.add_topic('/p', 'sensor_msgs/msg/FluidPressure')
    k = 0
    while True:
        t_ns = k * 1_000_000
        rec.write('/p', t_ns, fluid_cdr(t_ns, float(k)))
        if k == 3000:
            print('ready', flush=True)
        if k % 50 == 0:
            print(k, flush=True)
        k += 1
        if k % 100 == 0:
            time.sleep(0.001)
''')


def test_sigkilled_recorder_is_recovered_with_at_most_the_flush_period_lost(
        tmp_path: Path) -> None:
    bag = tmp_path / 'killed'
    proc = subprocess.Popen(
        [sys.executable, '-c', RECORDER_SCRIPT, str(bag), str(Path(__file__).parent)],
        stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        while proc.stdout.readline().strip() != 'ready':
            pass
        time.sleep(0.3)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        # The highest message index the writer had handed to the recorder when it died.
        written = [int(line) for line in proc.stdout.read().split() if line.isdigit()]
    finally:
        if proc.poll() is None:
            proc.kill()
    assert not (bag / 'metadata.yaml').exists()
    scanned = scan_mcap(next(bag.glob('*.mcap')))
    assert not scanned.complete and 'truncated' in scanned.problem
    counts = reindex_bag(bag)
    with Reader(bag) as reader:
        conn = reader.connections[0]
        stamps = [t for _, t, _ in reader.messages([conn])]
    assert counts == {'/p': len(stamps)}
    # Every message up to the last flushed one is there, in order, with no gap.
    assert stamps == [k * 1_000_000 for k in range(len(stamps))]
    assert len(stamps) >= 3000
    # Lost at most one flush period (0.25 s = 250 messages at 1 ms) plus the 50 messages
    # between two progress lines.
    assert len(stamps) - 1 >= max(written) - 250 - 50
    assert (bag / f'{bag.name}.mcap.damaged').exists()


def test_reindex_errors_name_the_file(tmp_path: Path) -> None:
    empty = tmp_path / 'empty'
    empty.mkdir()
    with pytest.raises(BagRecoveryError, match=r'no \.mcap file'):
        reindex_bag(empty)
    bad = tmp_path / 'bad'
    bad.mkdir()
    (bad / 'bad.mcap').write_bytes(b'not an mcap at all')
    with pytest.raises(BagRecoveryError, match=r'bad\.mcap: not an MCAP file'):
        reindex_bag(bad)


def test_packed_message_write_gives_the_file_rosbags_writes(tmp_path: Path) -> None:
    """BagRecorder's packed write: the same .mcap bytes as rosbags' Writer.write calls."""
    import random as _random  # noqa: PLC0415

    from boomstab_bringup.recording import BagRecorder as _BagRecorder  # noqa: PLC0415
    from boomstab_middleware.typestore import get_typestore as _typestore  # noqa: PLC0415

    rng = _random.Random(3)
    messages = [(rng.choice(('/a', '/b', '/c')), 1_000_000 * k + rng.randrange(0, 999),
                 bytes(rng.randrange(0, 256) for _ in range(rng.randrange(4, 3000))))
                for k in range(3000)]  # > 1 MiB: the size limit closes chunks too
    files = []
    for fast in (True, False):
        bag = tmp_path / ('packed' if fast else 'rosbags') / 'bag'  # the name is in the files
        bag.parent.mkdir()
        recorder = _BagRecorder(bag, typestore=_typestore(), flush_period_s=0.25)
        assert recorder.fast
        recorder.fast = fast
        for topic in ('/a', '/b', '/c'):
            recorder.add_topic(topic, 'std_msgs/msg/String')
        for topic, stamp, data in messages:
            recorder.write(topic, stamp, data)
        recorder.close()
        (mcap,) = bag.glob('*.mcap')
        files.append((mcap.read_bytes(), (bag / 'metadata.yaml').read_text()))
    assert files[0] == files[1]
