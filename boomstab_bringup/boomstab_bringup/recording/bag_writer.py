"""A rosbag2 (metadata version 9, MCAP storage) recorder that streams to disk.

rosbags' MCAP writer keeps the open chunk in memory and writes it out once it passes 1 MiB, so a
process killed with SIGKILL would lose up to that much. :class:`BagRecorder` closes the chunk and
flushes the file at least every ``flush_period_s`` seconds of message time, so memory stays
bounded by one chunk and a killed recording loses at most that period; ``boomstab reindex``
(:func:`~boomstab_bringup.recording.reindex.reindex_bag`) recovers the rest.
"""

from __future__ import annotations

import logging
import struct
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer

__all__ = ['QOS_RELIABLE_DEFAULT', 'QOS_SENSOR_DATA', 'BagRecorder', 'qos_profile']

_LOG = logging.getLogger(__name__)
# MCAP Message record (opcode 0x05): record length, channel id, sequence, log time, publish time
# (what rosbags' McapWriter.write writes field by field, packed at once here).
_MESSAGE_RECORD = struct.Struct('<BQHIQQ')
_MESSAGE_OPCODE = 0x05
_MESSAGE_FIELDS = 22  # [bytes] channel id 2 + sequence 4 + log time 8 + publish time 8
_CHUNK_LIMIT = 2**20  # [bytes] rosbags' McapWriter closes a chunk beyond this
_INFINITE = QosTime(sec=0x7FFFFFFF, nsec=0xFFFFFFFF)  # rmw's "infinite" duration, as rosbag2


def qos_profile(*, reliable: bool = True, depth: int = 10) -> Qos:
    """An offered-QoS entry for metadata.yaml (volatile, keep last ``depth``)."""
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=depth,
        reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        durability=QosDurability.VOLATILE,
        deadline=_INFINITE,
        lifespan=_INFINITE,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_INFINITE,
        avoid_ros_namespace_conventions=False,
    )


QOS_RELIABLE_DEFAULT = qos_profile(reliable=True, depth=10)  # rmw_qos_profile_default
QOS_SENSOR_DATA = qos_profile(reliable=False, depth=5)  # rmw_qos_profile_sensor_data


class BagRecorder:
    """Write serialized (CDR) messages into a new rosbag2 MCAP bag folder.

    Args:
        path: The bag folder to create; it must not exist.
        typestore: A rosbags typestore that knows every message type recorded.
        flush_period_s: Longest stretch of message time kept only in memory.
    """

    def __init__(self, path: str | Path, *, typestore: Any, flush_period_s: float = 0.5) -> None:
        if not flush_period_s > 0.0:
            raise ValueError(f'flush_period_s: must be positive, got {flush_period_s}')
        self.path = Path(path)
        self._typestore = typestore
        self._flush_period_ns = round(flush_period_s * 1e9)
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        # The packed message write where the writer is the rosbags 0.11 MCAP one it mirrors.
        storage: Any = self._writer.storage
        self.fast = (all(hasattr(storage, name) for name in (
            'chunk', 'channel_stats', 'close_chunk', 'message_start_time'))
            and getattr(getattr(self._writer, 'compression_mode', None), 'name', '') == 'NONE'
            and hasattr(self._writer, 'counts'))
        self._connections: dict[str, Any] = {}
        self._last_flush_ns: int | None = None
        self.counts: Counter[str] = Counter()
        self._closed = False

    def add_topic(self, topic: str, msgtype: str, *,
                  qos: Qos | Sequence[Qos] = QOS_RELIABLE_DEFAULT) -> None:
        """Register a topic before writing to it (idempotent for the same type).

        ``qos``: the publisher's offered QoS (one profile, or one per publisher).
        """
        known = self._connections.get(topic)
        if known is not None:
            if known.msgtype != msgtype:
                raise ValueError(f'{topic}: already recorded as {known.msgtype}, not {msgtype}')
            return
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=self._typestore,
            offered_qos_profiles=[qos] if isinstance(qos, Qos) else list(qos))

    @property
    def topics(self) -> dict[str, str]:
        """Recorded topic name -> message type."""
        return {topic: conn.msgtype for topic, conn in self._connections.items()}

    def write(self, topic: str, timestamp_ns: int, cdr: bytes | memoryview) -> None:
        """Append one serialized message (with its 4-byte CDR encapsulation header)."""
        if self._closed:
            raise RuntimeError(f'{self.path}: recorder is closed')
        connection = self._connections.get(topic)
        if connection is None:
            raise KeyError(f'{topic}: not registered with add_topic()')
        if self.fast:
            self._write_message(connection.id, timestamp_ns, cdr)
        else:
            self._writer.write(connection, timestamp_ns, cdr)
        self.counts[topic] += 1
        if self._last_flush_ns is None:
            self._last_flush_ns = timestamp_ns
        elif timestamp_ns - self._last_flush_ns >= self._flush_period_ns:
            self.flush()
            self._last_flush_ns = timestamp_ns

    def _write_message(self, channel: int, timestamp_ns: int, cdr: bytes | memoryview) -> None:
        """What rosbags 0.11 writes (``Writer.write`` + ``McapWriter.write``), in one pack.

        No compression (the recorder's bags have none); ``tests/recording/test_recording.py``
        compares the files this writes with those of rosbags' own calls byte for byte.
        """
        writer: Any = self._writer
        storage: Any = writer.storage
        storage.message_start_time = min(timestamp_ns, storage.message_start_time)
        storage.message_end_time = max(timestamp_ns, storage.message_end_time)
        storage.channel_stats[channel] += 1
        chunk = storage.chunk
        chunk.message_start_time = min(timestamp_ns, chunk.message_start_time)
        chunk.message_end_time = max(timestamp_ns, chunk.message_end_time)
        bio = chunk.bio
        chunk.msgs[channel].append((timestamp_ns, bio.tell()))
        bio.write(_MESSAGE_RECORD.pack(_MESSAGE_OPCODE, _MESSAGE_FIELDS + len(cdr), channel, 0,
                                       timestamp_ns, timestamp_ns))
        bio.write(cdr)
        if bio.tell() > _CHUNK_LIMIT:
            storage.close_chunk()
        writer.counts[channel] += 1
        writer.min_timestamp = min(timestamp_ns, writer.min_timestamp)
        writer.max_timestamp = max(timestamp_ns, writer.max_timestamp)

    def flush(self) -> None:
        """Write the open chunk to disk now (so a crash cannot lose it); no-op once closed."""
        if self._closed:
            return
        # rosbags 0.11 (pinned) McapWriter: the pending chunk and the open file.
        storage: Any = self._writer.storage
        if storage is None or not hasattr(storage, 'close_chunk'):
            raise RuntimeError('rosbags MCAP writer lacks close_chunk(): check pinned rosbags')
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()

    def close(self) -> Counter[str]:
        """Finish the bag (summary, metadata.yaml) and return message counts per topic."""
        if not self._closed:
            self._writer.close()
            self._closed = True
            _LOG.info('bag %s: %d messages on %d topics', self.path, sum(self.counts.values()),
                      len(self._connections))
        return self.counts

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
