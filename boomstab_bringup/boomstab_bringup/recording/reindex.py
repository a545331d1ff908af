"""Recover a rosbag2 MCAP bag whose recorder died before it wrote the summary and metadata.yaml.

:func:`scan_mcap` reads the records of an MCAP file in order and stops cleanly at the first
incomplete one (the tail a killed writer leaves). :func:`reindex_bag` writes the messages it
recovered into a complete bag (summary, index, metadata.yaml) and keeps the damaged file beside
it as ``<name>.mcap.damaged``, the way ``ros2 bag reindex`` restores a bag's metadata.
"""

from __future__ import annotations

import logging
import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import get_qos
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.msg import get_types_from_msg

__all__ = ['BagRecoveryError', 'RecoveredMcap', 'reindex_bag', 'scan_mcap']

_LOG = logging.getLogger(__name__)
_MAGIC = b'\x89MCAP0\r\n'
_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_FOOTER = 0x03, 0x04, 0x05, 0x06, 0x02


class BagRecoveryError(RuntimeError):
    """The file is not an MCAP file, or nothing in it can be recovered."""


@dataclass
class RecoveredMcap:
    """What :func:`scan_mcap` could read."""

    schemas: dict[int, tuple[str, str, str]] = field(default_factory=dict)  # name, enc, data
    channels: dict[int, tuple[int, str, bytes]] = field(default_factory=dict)  # schema, topic, md
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)  # channel, log_time, data
    complete: bool = False
    problem: str = ''


def _string(body: bytes, offset: int) -> tuple[str, int]:
    (size,) = struct.unpack_from('<I', body, offset)
    start = offset + 4
    if start + size > len(body):
        raise ValueError('string runs past its record')
    return body[start:start + size].decode(), start + size


def _records(data: bytes, offset: int) -> Iterator[tuple[int, bytes, int]]:
    while offset + 9 <= len(data):
        opcode = data[offset]
        (length,) = struct.unpack_from('<Q', data, offset + 1)
        end = offset + 9 + length
        if end > len(data):
            return
        yield opcode, data[offset + 9:end], end
        offset = end


def _take(result: RecoveredMcap, opcode: int, body: bytes) -> None:
    if opcode == _OP_SCHEMA:
        (schema_id,) = struct.unpack_from('<H', body, 0)
        name, pos = _string(body, 2)
        encoding, pos = _string(body, pos)
        schema_data, _ = _string(body, pos)
        result.schemas[schema_id] = (name, encoding, schema_data)
    elif opcode == _OP_CHANNEL:
        channel_id, schema_id = struct.unpack_from('<HH', body, 0)
        topic, pos = _string(body, 4)
        _encoding, pos = _string(body, pos)
        (md_size,) = struct.unpack_from('<I', body, pos)
        result.channels[channel_id] = (schema_id, topic, body[pos + 4:pos + 4 + md_size])
    elif opcode == _OP_MESSAGE:
        channel_id, _sequence, log_time, _publish_time = struct.unpack_from('<HIQQ', body, 0)
        result.messages.append((channel_id, log_time, body[22:]))


def scan_mcap(path: str | Path) -> RecoveredMcap:
    """Read every complete record of an MCAP file, including those inside complete chunks."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise BagRecoveryError(f'{path}: cannot read ({exc.strerror or exc})') from exc
    if not data.startswith(_MAGIC):
        raise BagRecoveryError(f'{path}: not an MCAP file (bad magic)')
    result = RecoveredMcap()
    end = len(_MAGIC)
    for opcode, body, end in _records(data, len(_MAGIC)):  # noqa: B007 (end is read after)
        if opcode == _OP_FOOTER:
            result.complete = True
            break
        if opcode == _OP_CHUNK:
            _start, _stop, uncompressed_size, _crc = struct.unpack_from('<QQQI', body, 0)
            compression, pos = _string(body, 28)
            (size,) = struct.unpack_from('<Q', body, pos)
            records = body[pos + 8:pos + 8 + size]
            if compression == 'zstd':
                from rosbags.rosbag2.storage_mcap import decompress  # noqa: PLC0415

                records = decompress(records, compression, uncompressed_size, 0)
            elif compression:
                result.problem = f'unsupported chunk compression {compression!r}'
                break
            for inner_op, inner_body, _ in _records(records, 0):
                _take(result, inner_op, inner_body)
        else:
            _take(result, opcode, body)
    if not result.complete and not result.problem:
        result.problem = f'truncated after byte {end} of {len(data)} (no footer)'
    return result


def reindex_bag(bag: str | Path) -> dict[str, int]:
    """Rebuild a complete bag from a bag folder whose recorder was killed.

    Returns:
        Recovered message count per topic.

    Raises:
        BagRecoveryError: No MCAP file, not MCAP, or no channel could be recovered.
    """
    bag = Path(bag)
    files = sorted(bag.glob('*.mcap'))
    if not files:
        raise BagRecoveryError(f'{bag}: no .mcap file in the bag folder')
    if len(files) > 1:
        raise BagRecoveryError(f'{bag}: {len(files)} .mcap files; reindex expects one')
    source = files[0]
    recovered = scan_mcap(source)
    if not recovered.channels:
        raise BagRecoveryError(f'{source}: no channel could be recovered ({recovered.problem})')
    damaged = source.with_name(source.name + '.damaged')
    source.replace(damaged)
    (bag / 'metadata.yaml').unlink(missing_ok=True)

    typestore = get_typestore(Stores.EMPTY)
    for name, encoding, schema_data in recovered.schemas.values():
        if encoding != 'ros2msg':
            raise BagRecoveryError(f'{source}: schema {name} is {encoding!r}, not ros2msg')
        typestore.register(get_types_from_msg(schema_data, name))

    staging = bag / '.reindex'
    writer = Writer(staging, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    connections = {}
    for channel_id, (schema_id, topic, metadata) in sorted(recovered.channels.items()):
        msgtype = recovered.schemas[schema_id][0]
        connections[channel_id] = writer.add_connection(
            topic, msgtype, typestore=typestore, offered_qos_profiles=get_qos(metadata))
    counts: dict[str, int] = {}
    for channel_id, log_time, payload in sorted(recovered.messages, key=lambda m: m[1]):
        connection = connections.get(channel_id)
        if connection is None:
            continue
        writer.write(connection, log_time, payload)
        counts[connection.topic] = counts.get(connection.topic, 0) + 1
    writer.close()
    (staging / f'{staging.name}.mcap').replace(source)
    text = (staging / 'metadata.yaml').read_text().replace(f'{staging.name}.mcap', source.name)
    (bag / 'metadata.yaml').write_text(text)
    (staging / 'metadata.yaml').unlink()
    staging.rmdir()
    _LOG.info('%s: recovered %d messages (%s)', bag, sum(counts.values()),
              recovered.problem or 'file was complete')
    return counts
