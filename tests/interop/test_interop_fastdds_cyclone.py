"""Fast DDS 2.9 <-> plain cyclonedds-python on a ROS 2 topic, both directions.

This is the baseline the boomstab backend is held to (test_interop_fastdds_backend.py): the
C++ peer registers sensor_msgs::msg::dds_::FluidPressure_ as rmw_fastrtps does, the Python side
is cyclonedds-python with final types and XCDR1 pinned, on rt/<ros name> with ROS 2 default QoS.
The values must arrive unchanged and the CDR bytes Fast DDS receives must be the bytes rosbags
serialises for the same message.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

pytestmark = pytest.mark.interop

ROS_TYPE = 'sensor_msgs/msg/FluidPressure'


@pytest.fixture
def fluid_pressures(ros_leaves: ModuleType) -> tuple[Any, list[Any], list[list[Any]]]:
    """(typestore, five FluidPressure messages, their leaf values).

    Frame ids of 0-11 characters move the padding before the first float64.
    """
    typestore = ros_leaves.jazzy_typestore(with_boomstab=False)
    types = typestore.types
    pressures = [1.0e5, 2.0173456789012345e7, 6.5e6 + 1e-3, 101325.0, 3.4999999999999996e7]
    frames = ['', 'boom', 'work_port_a', 'x', 'rod_side']
    messages = [
        types[ROS_TYPE](
            header=types['std_msgs/msg/Header'](
                stamp=types['builtin_interfaces/msg/Time'](sec=17 + k, nanosec=999_999_000 - k),
                frame_id=frames[k],
            ),
            fluid_pressure=pressures[k],  # Pa absolute, arbitrary test values
            variance=(k + 1) * 2.5e3,  # Pa^2
        )
        for k in range(5)
    ]
    return typestore, messages, [ros_leaves.flatten(typestore, ROS_TYPE, m) for m in messages]


def test_cyclone_writer_to_fastdds_listener(
    fastdds_peer: Any, fastdds_type_args: Any, spawn: Any, python_peer_command: Any,
    child_env: Any, interop_domain: int, ros_namespace: str, ros_leaves: ModuleType,
    fluid_pressures: Any, tmp_path: Path,
) -> None:
    typestore, messages, expected = fluid_pressures
    topic = f'rt{ros_namespace}/work_port/extend/pressure'
    listener = spawn([
        str(fastdds_peer.listener), '--domain', str(interop_domain), '--topic', topic,
        *fastdds_type_args(typestore, ROS_TYPE), '--count', str(len(messages)),
    ], env=child_env)
    listener.wait_for('READY', 10)
    samples_file = tmp_path / 'samples.json'
    samples_file.write_text(json.dumps(expected), encoding='utf-8')
    writer = spawn([
        *python_peer_command('cyclone_peer.py'), 'write', '--domain', str(interop_domain),
        '--topic', topic, '--type', ROS_TYPE, '--samples', str(samples_file),
    ], env=child_env)

    assert listener.finish(25) == 0, listener.describe()
    assert writer.finish(10) == 0, writer.describe()
    received = [line.split(' ') for line in listener.starting_with('SAMPLE ')]
    assert [json.loads(values) for values, _ in received] == expected
    for (_, payload_hex), message in zip(received, messages, strict=True):
        expected_cdr = ros_leaves.on_the_wire(typestore.serialize_cdr(message, ROS_TYPE))
        assert bytes.fromhex(payload_hex) == expected_cdr
    # the writer was discovered under the ROS type name
    assert any(f'type={ros_leaves.dds_type_name(ROS_TYPE)}' in line
               for line in listener.starting_with('DISCOVERED WRITER'))


def test_fastdds_publisher_to_cyclone_reader(
    fastdds_peer: Any, fastdds_type_args: Any, publisher_samples: Any, spawn: Any,
    python_peer_command: Any, child_env: Any, interop_domain: int, ros_namespace: str,
    fluid_pressures: Any, tmp_path: Path,
) -> None:
    typestore, messages, expected = fluid_pressures
    topic = f'rt{ros_namespace}/work_port/retract/pressure'
    reader = spawn([
        *python_peer_command('cyclone_peer.py'), 'read', '--domain', str(interop_domain),
        '--topic', topic, '--type', ROS_TYPE, '--count', str(len(messages)),
    ], env=child_env)
    reader.wait_for('READY', 15)
    publisher = spawn([
        str(fastdds_peer.publisher), '--domain', str(interop_domain), '--topic', topic,
        *fastdds_type_args(typestore, ROS_TYPE),
        '--samples', str(publisher_samples(tmp_path / 'samples.tsv', expected)),
    ], env=child_env)

    assert publisher.finish(25) == 0, publisher.describe()
    assert reader.finish(10) == 0, reader.describe()
    assert [json.loads(v) for v in reader.starting_with('SAMPLE ')] == expected
    assert 'ACKED' in publisher.lines
