"""Read a rosbag2 bag, our own or somebody else's, and keep what can be read of a damaged one.

MCAP files are scanned record by record (:func:`~boomstab_bringup.recording.reindex.scan_mcap`),
so a truncated or corrupt file yields every message before the damage plus a ``problem``
naming the file and what is wrong. What that scanner does not read (LZ4-compressed chunks, as
Foxglove and the ``mcap`` CLI can write them) is read with the ``mcap`` library, Foxglove's
own reader. Other storage (sqlite3) goes through rosbags' reader.
Message definitions come from the bag itself (its schemas), so foreign types deserialise.
Memory: the whole file is read at once (fine for the minutes-long bags of this project).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.storage_mcap import get_qos
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg
from rosbags.typesys import get_typestore as rosbags_typestore

from boomstab_bringup.recording.reindex import BagRecoveryError, scan_mcap

__all__ = ['BagConnection', 'BagContents', 'BagReadError', 'read_bag']


class BagReadError(RuntimeError):
    """The path is not a readable bag at all (nothing could be replayed)."""


@dataclass(frozen=True, kw_only=True)
class BagConnection:
    """One topic of a bag."""

    topic: str
    msgtype: str
    offered_qos: tuple[Any, ...] = ()


@dataclass
class BagContents:
    """What :func:`read_bag` read.

    Attributes:
        file: The storage file (or the folder, for non-MCAP bags).
        connections: Connection id -> topic.
        messages: (connection id, log time ns, CDR bytes), sorted by time (stable).
        typestore: A rosbags typestore holding the bag's own message definitions.
        problem: Empty, or what is wrong with the file (reading stopped there).
    """

    file: Path
    connections: dict[int, BagConnection] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)
    typestore: Any = None
    problem: str = ''

    def topics(self) -> dict[str, str]:
        """Topic -> message type."""
        return {c.topic: c.msgtype for c in self.connections.values()}

    def iter_messages(self) -> Iterator[tuple[BagConnection, int, bytes]]:
        """Messages in time order with their connection."""
        for conn_id, t_ns, raw in self.messages:
            yield self.connections[conn_id], t_ns, raw


def _register(typestore: Any, name: str, encoding: str, text: str) -> None:
    if encoding == 'ros2idl':
        typestore.register(get_types_from_idl(text))
    else:
        typestore.register(get_types_from_msg(text, name))


def _metadata_counts(folder: Path) -> dict[str, int] | None:
    meta_path = folder / 'metadata.yaml'
    if not meta_path.is_file():
        return None
    try:
        info = yaml.safe_load(meta_path.read_text())['rosbag2_bagfile_information']
        return {entry['topic_metadata']['name']: int(entry['message_count'])
                for entry in info['topics_with_message_count']}
    except (yaml.YAMLError, KeyError, TypeError, ValueError):
        return None


def _mcap_map(entries: dict[str, str]) -> bytes:
    """The entries of an MCAP ``Map<string, string>`` as on disk (what rosbags' get_qos reads)."""
    return b''.join(len(text).to_bytes(4, 'little') + text
                    for key, value in entries.items()
                    for text in (key.encode(), value.encode()))


def _read_with_mcap_library(file: Path) -> BagContents:
    """A complete MCAP file read with the ``mcap`` library (any compression it supports)."""
    from mcap.exceptions import McapError  # noqa: PLC0415 - only for such files
    from mcap.reader import make_reader  # noqa: PLC0415 - only for such files

    contents = BagContents(file=file, typestore=rosbags_typestore(Stores.EMPTY))
    problems: list[str] = []
    registered: set[int] = set()
    try:
        with file.open('rb') as stream:
            for schema, channel, message in make_reader(stream).iter_messages(
                    log_time_order=True):
                if schema is not None and schema.id not in registered:
                    registered.add(schema.id)
                    try:
                        _register(contents.typestore, schema.name, schema.encoding,
                                  schema.data.decode('utf-8'))
                    except Exception as exc:  # rosbags raises TypesysError subclasses
                        problems.append(f'schema {schema.name} does not parse ({exc})')
                if channel.id not in contents.connections:
                    try:
                        qos = tuple(get_qos(_mcap_map(channel.metadata)))
                    except Exception:
                        qos = ()
                    contents.connections[channel.id] = BagConnection(
                        topic=channel.topic, msgtype=schema.name if schema else '',
                        offered_qos=qos)
                contents.messages.append((channel.id, message.log_time, bytes(message.data)))
    except (McapError, OSError, ValueError) as exc:
        problems.append(f'corrupt: {exc}')
    contents.problem = '; '.join(problems)
    return contents


def _read_mcap(file: Path, folder: Path | None) -> BagContents:
    try:
        scanned = scan_mcap(file)
    except BagRecoveryError as exc:
        raise BagReadError(str(exc)) from exc
    if scanned.problem.startswith('unsupported chunk compression'):
        return _read_with_mcap_library(file)
    contents = BagContents(file=file, typestore=rosbags_typestore(Stores.EMPTY))
    problems = [scanned.problem] if scanned.problem else []
    for name, encoding, text in scanned.schemas.values():
        try:
            _register(contents.typestore, name, encoding, text)
        except Exception as exc:  # rosbags raises TypesysError subclasses
            problems.append(f'schema {name} does not parse ({exc})')
    for channel_id, (schema_id, topic, metadata) in scanned.channels.items():
        msgtype = scanned.schemas[schema_id][0]
        try:
            qos = tuple(get_qos(metadata))
        except Exception:
            qos = ()
        contents.connections[channel_id] = BagConnection(topic=topic, msgtype=msgtype,
                                                         offered_qos=qos)
    contents.messages = sorted(scanned.messages, key=lambda item: item[1])
    if scanned.complete and not scanned.problem and folder is not None:
        expected = _metadata_counts(folder)
        if expected is not None:
            found: dict[str, int] = {}
            for conn_id, _t, _raw in contents.messages:
                topic = contents.connections[conn_id].topic
                found[topic] = found.get(topic, 0) + 1
            wrong = sorted(t for t, n in expected.items() if found.get(t, 0) != n)
            if wrong:
                problems.append('corrupt: message counts differ from metadata.yaml on '
                                + ', '.join(f'{t} ({found.get(t, 0)} read, {expected[t]} '
                                            'listed)' for t in wrong))
    contents.problem = '; '.join(problems)
    return contents


def _read_with_rosbags(folder: Path) -> BagContents:
    contents = BagContents(file=folder, typestore=rosbags_typestore(Stores.EMPTY))
    try:
        with Reader(folder) as reader:
            for conn in reader.connections:
                is_idl = getattr(conn.msgdef.format, 'name', '') == 'IDL'
                _register(contents.typestore, conn.msgtype, 'ros2idl' if is_idl else 'ros2msg',
                          conn.msgdef.data)
                contents.connections[conn.id] = BagConnection(
                    topic=conn.topic, msgtype=conn.msgtype,
                    offered_qos=tuple(getattr(conn.ext, 'offered_qos_profiles', ()) or ()))
            try:
                for conn, t_ns, raw in reader.messages():
                    contents.messages.append((conn.id, t_ns, bytes(raw)))
            except Exception as exc:  # rosbags ReaderError, sqlite3 errors
                contents.problem = f'corrupt: {exc}'
    except Exception as exc:
        raise BagReadError(f'{folder}: not a readable bag ({exc})') from exc
    contents.messages.sort(key=lambda item: item[1])
    return contents


def read_bag(path: str | Path) -> BagContents:
    """Read a bag folder (MCAP or sqlite3 storage) or a single ``.mcap`` file.

    Raises:
        BagReadError: Nothing readable: no such path, no storage file, several MCAP files,
            not MCAP, or rosbags cannot open it. The message names the path.
    """
    path = Path(path)
    if path.is_file():
        if path.suffix != '.mcap':
            raise BagReadError(f'{path}: not an .mcap file nor a bag folder')
        return _read_mcap(path, None)
    if not path.is_dir():
        raise BagReadError(f'{path}: no such bag folder or file')
    files = sorted(path.glob('*.mcap'))
    if len(files) > 1:
        raise BagReadError(f'{path}: {len(files)} .mcap files; split bags are not supported')
    if files:
        return _read_mcap(files[0], path)
    if any(path.glob('*.db3')):
        return _read_with_rosbags(path)
    raise BagReadError(f'{path}: no .mcap or .db3 storage file in the bag folder')
