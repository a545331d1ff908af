"""A plain cyclonedds-python peer (no boomstab code) for one ROS 2 topic.

    python cyclone_peer.py write --domain D --topic rt/x --type sensor_msgs/msg/FluidPressure \
        --samples FILE.json [--typehash RIHS01_...]
    python cyclone_peer.py read  --domain D --topic rt/x --type ... --count N

The IDL classes are built from the rosbags type store (final extensibility, DDS type names
`pkg::msg::dds_::Name_`), and readers and writers pin XCDR1 and ROS 2 default QoS (reliable,
volatile, keep last 10): what rmw_cyclonedds_cpp puts on the wire. A writer waits for a reader to
match, writes every sample (a JSON list of leaf-value lists) and waits for the acknowledgements;
a reader prints `READY`, then `SAMPLE <json leaf values>` per sample, and exits 0 after N
(once the writer has gone, or 5 s later).
Exit status 3: no match or too few samples before the timeout.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass
from typing import Any

from ros_leaves import build, dds_type_name, flatten, jazzy_typestore

# Loopback only, unicast discovery: nothing leaves this host.
LOOPBACK_CONFIG = (
    '<CycloneDDS><Domain id="any"><General><Interfaces>'
    '<NetworkInterface address="127.0.0.1"/></Interfaces>'
    '<AllowMulticast>false</AllowMulticast></General>'
    '<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20'
    '</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery>'
    '</Domain></CycloneDDS>'
)
os.environ['CYCLONEDDS_URI'] = LOOPBACK_CONFIG

from cyclonedds.core import Policy, Qos  # noqa: E402  (reads CYCLONEDDS_URI when created)
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct, make_idl_struct  # noqa: E402
from cyclonedds.idl import types as idl  # noqa: E402
from cyclonedds.idl.annotations import final  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

PRIMITIVES: dict[str, Any] = {
    'bool': bool, 'byte': idl.uint8, 'char': idl.uint8, 'int8': idl.int8, 'uint8': idl.uint8,
    'int16': idl.int16, 'uint16': idl.uint16, 'int32': idl.int32, 'uint32': idl.uint32,
    'int64': idl.int64, 'uint64': idl.uint64, 'float32': idl.float32, 'float64': idl.float64,
    'string': str,
}


def idl_classes(typestore: Any, ros_type: str, classes: dict[str, type[IdlStruct]]) -> None:
    """Make final IdlStructs for `ros_type` and every message it contains."""
    if ros_type in classes:
        return
    fields: dict[str, Any] = {}
    for field_name, (node_type, detail) in typestore.fielddefs[ros_type][1]:
        if node_type.name.lower() == 'base':
            fields[field_name] = PRIMITIVES[detail[0]]
        else:
            idl_classes(typestore, detail, classes)
            fields[field_name] = classes[detail]
    cls = make_idl_struct(ros_type.rsplit('/', 1)[1], dds_type_name(ros_type), fields)
    classes[ros_type] = final(cls)


def ros_default_qos(typehash: str) -> Qos:
    """rmw_qos_profile_default, XCDR1 pinned, and the Jazzy typehash USER_DATA."""
    policies = [
        Policy.Reliability.Reliable(max_blocking_time=duration(seconds=1)),
        Policy.Durability.Volatile,
        Policy.History.KeepLast(10),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    ]
    if typehash:
        policies.append(Policy.Userdata(data=f'typehash={typehash};'.encode()))
    return Qos(*policies)


@dataclass(frozen=True, kw_only=True)
class PeerArgs:
    """Parsed command line."""

    mode: str
    domain: int
    topic: str
    ros_type: str
    samples: str
    count: int
    typehash: str
    timeout_s: float


def parse(argv: list[str]) -> PeerArgs:
    """Parse the command line."""
    parser = argparse.ArgumentParser()
    parser.add_argument('mode', choices=['read', 'write'])
    parser.add_argument('--domain', type=int, required=True)
    parser.add_argument('--topic', required=True)
    parser.add_argument('--type', dest='ros_type', required=True)
    parser.add_argument('--samples', default='')
    parser.add_argument('--count', type=int, default=0)
    parser.add_argument('--typehash', default='')
    parser.add_argument('--timeout', dest='timeout_s', type=float, default=20.0)
    return PeerArgs(**vars(parser.parse_args(argv)))


def main(argv: list[str]) -> int:
    """Run the peer; returns the exit status."""
    args = parse(argv)
    typestore = jazzy_typestore()
    classes: dict[str, type[IdlStruct]] = {}
    idl_classes(typestore, args.ros_type, classes)
    participant = DomainParticipant(args.domain)
    topic = Topic(participant, args.topic, classes[args.ros_type])
    qos = ros_default_qos(args.typehash)
    deadline = time.monotonic() + args.timeout_s
    if args.mode == 'write':
        with open(args.samples, encoding='utf-8') as sample_file:
            leaf_rows = json.load(sample_file)
        writer = DataWriter(participant, topic, qos=qos)
        print('READY', flush=True)
        while writer.get_publication_matched_status().current_count < 1:
            if time.monotonic() > deadline:
                return 3
            time.sleep(0.02)
        print('MATCHED', flush=True)
        for leaves in leaf_rows:
            message = build(typestore, args.ros_type, leaves,
                            lambda name, fields: classes[name](**fields))
            writer.write(message)
        writer.wait_for_acks(duration(seconds=max(deadline - time.monotonic(), 0.1)))
        print(f'WROTE {len(leaf_rows)}', flush=True)
        return 0
    reader = DataReader(participant, topic, qos=qos)
    print('READY', flush=True)
    received = 0
    while received < args.count and time.monotonic() < deadline:
        for sample in reader.take(N=100):
            print('SAMPLE ' + json.dumps(flatten(typestore, args.ros_type, sample)), flush=True)
            received += 1
        time.sleep(0.01)
    # Stay until the writer has gone (at most 5 s more), so that it gets our acknowledgements:
    # a reader that leaves first keeps a reliable writer waiting for its lease to expire.
    linger_until = min(deadline, time.monotonic() + 5.0)
    while (reader.get_subscription_matched_status().current_count > 0
           and time.monotonic() < linger_until):
        time.sleep(0.02)
    return 0 if received >= args.count else 3


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
