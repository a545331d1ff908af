"""Recover a rosbag2 MCAP bag whose recorder died before it wrote the summary and metadata.yaml.

:func:`scan_mcap` reads the records of an MCAP file in order and stops cleanly at the first
incomplete one (the tail a killed writer leaves). :func:`reindex_bag` writes the messages it
recovered into a complete bag (summary, index, metadata.yaml) and keeps the damaged file beside
it as ``<name>.mcap.damaged``, the way ``ros2 bag reindex`` restores a bag's metadata.
"""

from __future__ import annotations

import logging
import struct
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
_OP_STATISTICS = 0x0B
_KNOWN_OPS = frozenset(range(0x01, 0x11))  # MCAP record types 0x01 (Header) .. 0x10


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


class _CorruptRecordError(ValueError):
    """A record whose content contradicts the MCAP format (raised and caught in scan_mcap)."""


def _string(body: bytes, offset: int) -> tuple[str, int]:
    (size,) = struct.unpack_from('<I', body, offset)
    start = offset + 4
    if start + size > len(body):
        raise _CorruptRecordError('a string runs past its record')
    return body[start:start + size].decode(), start + size


def _take(result: RecoveredMcap, opcode: int, body: bytes,
          time_range: tuple[int, int] | None = None) -> None:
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
        if schema_id not in result.schemas:
            raise _CorruptRecordError(f'channel {topic!r} refers to unknown schema {schema_id}')
        result.channels[channel_id] = (schema_id, topic, body[pos + 4:pos + 4 + md_size])
    elif opcode == _OP_MESSAGE:
        channel_id, _sequence, log_time, _publish_time = struct.unpack_from('<HIQQ', body, 0)
        if channel_id not in result.channels:
            raise _CorruptRecordError(f'a message on unknown channel {channel_id}')
        if time_range is not None and not time_range[0] <= log_time <= time_range[1]:
            raise _CorruptRecordError(f'a message time {log_time} ns outside its chunk\'s '
                                      f'[{time_range[0]}, {time_range[1]}] ns')
        result.messages.append((channel_id, log_time, body[22:]))


def _take_chunk(result: RecoveredMcap, body: bytes) -> bool:
    """Take a chunk's records; False if its compression is unsupported."""
    start, stop, uncompressed_size, _crc = struct.unpack_from('<QQQI', body, 0)
    compression, pos = _string(body, 28)
    (size,) = struct.unpack_from('<Q', body, pos)
    if pos + 8 + size > len(body):
        raise _CorruptRecordError('chunk data runs past the chunk record')
    records = body[pos + 8:pos + 8 + size]
    if compression == 'zstd':
        from rosbags.rosbag2.storage_mcap import decompress  # noqa: PLC0415 - only for zstd-compressed chunks

        try:
            records = decompress(records, compression, uncompressed_size, 0)
        except Exception as exc:  # zstd raises its own error types
            raise _CorruptRecordError(f'chunk does not decompress ({exc})') from exc
    elif compression:
        result.problem = f'unsupported chunk compression {compression!r}'
        return False
    if len(records) != uncompressed_size:
        raise _CorruptRecordError(f'chunk holds {len(records)} bytes, its header says '
                                  f'{uncompressed_size}')
    offset = 0
    while offset < len(records):
        if offset + 9 > len(records):
            raise _CorruptRecordError('chunk ends inside a record header')
        opcode = records[offset]
        (length,) = struct.unpack_from('<Q', records, offset + 1)
        end = offset + 9 + length
        if opcode not in (_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE) or end > len(records):
            raise _CorruptRecordError(f'chunk record {offset} is not a schema, channel or '
                                      'message of a fitting length')
        _take(result, opcode, records[offset + 9:end], (start, stop))
        offset = end
    return True


def scan_mcap(path: str | Path) -> RecoveredMcap:
    """Read every valid record of an MCAP file in order, including those inside chunks.

    Stops at the first incomplete record (the tail a killed writer leaves: ``problem`` says
    ``truncated``) or at the first record that contradicts the format (unknown record type,
    a length or string that does not fit, a message on an unknown channel or outside its
    chunk's time range, a chunk of the wrong size: ``problem`` says ``corrupt``); everything
    before it is kept. A complete file whose summary counts other than the messages read is
    reported as corrupt too. rosbags writes no chunk CRCs, so these checks are what there is.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise BagRecoveryError(f'{path}: cannot read ({exc.strerror or exc})') from exc
    if not data.startswith(_MAGIC):
        raise BagRecoveryError(f'{path}: not an MCAP file (bad magic)')
    result = RecoveredMcap()
    offset = len(_MAGIC)
    summary_count: int | None = None
    while offset + 9 <= len(data):
        opcode = data[offset]
        (length,) = struct.unpack_from('<Q', data, offset + 1)
        end = offset + 9 + length
        if opcode not in _KNOWN_OPS:
            result.problem = f'corrupt: unknown record type 0x{opcode:02x} at byte {offset}'
            break
        if end > len(data):
            break
        body = data[offset + 9:end]
        try:
            if opcode == _OP_FOOTER:
                result.complete = True
                break
            if opcode == _OP_CHUNK:
                if not _take_chunk(result, body):
                    break
            elif opcode == _OP_STATISTICS:
                (summary_count,) = struct.unpack_from('<Q', body, 0)
            else:
                _take(result, opcode, body)
        except (_CorruptRecordError, struct.error, UnicodeDecodeError) as exc:
            result.problem = f'corrupt: {exc} (record at byte {offset})'
            break
        offset = end
    if not result.complete and not result.problem:
        result.problem = f'truncated after byte {offset} of {len(data)} (no footer)'
    elif result.complete and summary_count is not None and \
            summary_count != len(result.messages):
        result.problem = (f'corrupt: {len(result.messages)} messages readable, the summary '
                          f'counts {summary_count}')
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
