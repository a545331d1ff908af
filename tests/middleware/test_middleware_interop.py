"""A peer written directly against cyclonedds (not through boomstab_middleware) sees our nodes
the way a ROS 2 node does: ROS topic and type names, XCDR1 payloads that rosbags decodes,
the type hash in USER_DATA, and our nodes in ros_discovery_info. And the reverse direction.

The types here are written by hand from the ROS definitions on purpose: nothing is shared
with the backend's generated classes.
"""

# No `from __future__ import annotations` here: cyclonedds resolves IdlStruct annotations at
# run time and cannot import a test module loaded in importlib mode.

import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import pytest
from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsParticipant
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration
from rosbags.typesys import Stores, get_typestore

# What a ROS 2 user gets with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST on rmw_cyclonedds_cpp
# (plus the loopback interface), written out independently of the backend's cyclone_config.
LOCALHOST_CONFIG = (
    '<CycloneDDS><Domain><General><Interfaces><NetworkInterface address="127.0.0.1"/>'
    '</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>'
    '<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32'
    '</MaxAutoParticipantIndex><Peers><Peer address="localhost"/></Peers></Discovery>'
    '</Domain></CycloneDDS>')


@dataclass
class Time(IdlStruct, typename='builtin_interfaces::msg::dds_::Time_'):
    sec: t.int32 = 0
    nanosec: t.uint32 = 0


@dataclass
class Header(IdlStruct, typename='std_msgs::msg::dds_::Header_'):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ''


@dataclass
class FluidPressure(IdlStruct, typename='sensor_msgs::msg::dds_::FluidPressure_'):
    header: Header = field(default_factory=Header)
    fluid_pressure: t.float64 = 0.0
    variance: t.float64 = 0.0


@dataclass
class Gid(IdlStruct, typename='rmw_dds_common::msg::dds_::Gid_'):
    data: t.array[t.uint8, 16] = field(default_factory=lambda: [0] * 16)


@dataclass
class NodeEntitiesInfo(IdlStruct, typename='rmw_dds_common::msg::dds_::NodeEntitiesInfo_'):
    node_namespace: t.bounded_str[256] = ''
    node_name: t.bounded_str[256] = ''
    reader_gid_seq: t.sequence[Gid] = field(default_factory=list)
    writer_gid_seq: t.sequence[Gid] = field(default_factory=list)


@dataclass
class ParticipantEntitiesInfo(
        IdlStruct, typename='rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_'):
    gid: Gid = field(default_factory=Gid)
    node_entities_info_seq: t.sequence[NodeEntitiesInfo] = field(default_factory=list)


XCDR1 = Policy.DataRepresentation(use_cdrv0_representation=True)
ROS_DEFAULT = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(seconds=1)),
                  Policy.Durability.Volatile, Policy.History.KeepLast(10), XCDR1)


@pytest.fixture
def raw_participant(domain_id: int) -> Iterator[DomainParticipant]:
    domain = Domain(domain_id, LOCALHOST_CONFIG)
    participant = DomainParticipant(domain_id)
    yield participant
    del participant
    del domain


def _take_until(reader: DataReader[Any], count: int, timeout: float) -> list[Any]:
    samples: list[Any] = []
    deadline = time.monotonic() + timeout
    while len(samples) < count and time.monotonic() < deadline:
        samples.extend(s for s in reader.take(N=64) if isinstance(s, reader.topic.data_type))
        time.sleep(0.01)
    return samples


def test_raw_cyclonedds_reader_receives_our_topic(
        peers: Any, raw_participant: DomainParticipant) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    topic = Topic(raw_participant, 'rt/boom/pressure', FluidPressure)
    reader = DataReader(raw_participant, topic, qos=ROS_DEFAULT)
    talker = peers(['talker', '--count', '5', '--settle', '0.3', '--linger', '2',
                    '--ros-args', '-r', '__ns:=/boom'])
    assert talker.next()['ready'] == '/boom/pressure'
    samples = _take_until(reader, 5, timeout=10.0)
    assert [s.fluid_pressure for s in samples] == [1000.0 * k for k in range(5)]
    assert [(s.header.stamp.sec, s.header.stamp.nanosec) for s in samples] == [
        (0, k * 1_000_000) for k in range(5)]

    # The bytes on the wire are what rosbags serialises for the same message.
    for sample in samples:
        ros = store.types['sensor_msgs/msg/FluidPressure'](
            header=store.types['std_msgs/msg/Header'](
                stamp=store.types['builtin_interfaces/msg/Time'](
                    sec=sample.header.stamp.sec, nanosec=sample.header.stamp.nanosec),
                frame_id=sample.header.frame_id),
            fluid_pressure=sample.fluid_pressure, variance=sample.variance)
        assert sample.serialize(use_version_2=False) == bytes(
            store.serialize_cdr(ros, 'sensor_msgs/msg/FluidPressure'))

    # Discovery data as a ROS peer sees it: type name, type hash, reliability, XCDR1.
    (handle,) = reader.get_matched_publications()
    endpoint = reader.get_matched_publication_data(handle)
    assert endpoint.topic_name == 'rt/boom/pressure'
    assert endpoint.type_name == 'sensor_msgs::msg::dds_::FluidPressure_'
    expected_hash = store.hash_rihs01('sensor_msgs/msg/FluidPressure')
    assert endpoint.qos[Policy.Userdata].data == f'typehash={expected_hash};'.encode()
    assert endpoint.qos[Policy.Reliability] == Policy.Reliability.Reliable(
        max_blocking_time=duration(infinite=True))
    assert endpoint.qos[Policy.Durability] == Policy.Durability.Volatile
    assert endpoint.qos[Policy.DataRepresentation] == XCDR1

    # ros_discovery_info names the node and lists that writer's GUID (what `ros2 node list`
    # and `ros2 topic info -v` read), and the participant carries enclave=/;.
    info_reader = DataReader(
        raw_participant, Topic(raw_participant, 'ros_discovery_info', ParticipantEntitiesInfo),
        qos=Qos(Policy.Reliability.Reliable(max_blocking_time=duration(seconds=1)),
                Policy.Durability.TransientLocal, Policy.History.KeepLast(1), XCDR1))
    infos = _take_until(info_reader, 1, timeout=10.0)
    assert infos, 'no ros_discovery_info received'
    info = infos[-1]
    assert bytes(info.gid.data) == endpoint.participant_key.bytes
    (node,) = info.node_entities_info_seq
    assert (node.node_namespace, node.node_name) == ('/boom', 'talker')
    assert [bytes(g.data) for g in node.writer_gid_seq] == [endpoint.key.bytes]
    participants = BuiltinDataReader(raw_participant, BuiltinTopicDcpsParticipant)
    deadline = time.monotonic() + 5.0
    found = []
    while not found and time.monotonic() < deadline:
        found = [p for p in participants.take(N=32) if p.key == endpoint.participant_key]
        time.sleep(0.01)
    assert found and found[0].qos[Policy.Userdata].data == b'enclave=/;'
    assert talker.wait() == 0


def test_raw_cyclonedds_writer_reaches_our_listener(
        peers: Any, raw_participant: DomainParticipant) -> None:
    writer = DataWriter(raw_participant, Topic(raw_participant, 'rt/boom/pressure', FluidPressure),
                        qos=ROS_DEFAULT)
    listener = peers(['listener', '--count', '3', '--ros-args', '-r', '__ns:=/boom'])
    listener.next()
    deadline = time.monotonic() + 10.0
    while not writer.get_matched_subscriptions() and time.monotonic() < deadline:
        time.sleep(0.01)
    for k in range(3):
        writer.write(FluidPressure(
            header=Header(stamp=Time(sec=7, nanosec=k), frame_id='raw'),
            fluid_pressure=2e5 + k, variance=0.25))
    samples = listener.collect(3)
    assert samples == [
        {'fluid_pressure': 2e5 + k, 'variance': 0.25, 'stamp_ns': 7_000_000_000 + k,
         'frame_id': 'raw'} for k in range(3)]
    assert listener.wait() == 0
