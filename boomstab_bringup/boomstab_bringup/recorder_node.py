r"""``recorder_node``: record the closed loop's topics into a rosbag2 MCAP bag, losing nothing.

A node on the middleware seam like the others, in its own process::

    python -m boomstab_bringup.recorder_node --ros-args -r __ns:=/boom \\
        --params-file boomstab_bringup/config/recorder_node.yaml -p bag_path:=out/bag

- Every topic of the ``topics`` parameter (see :mod:`boomstab_bringup.recording.topics`) is
  subscribed with the publisher's reliability and KEEP_ALL history, and every message is
  written, as the CDR bytes that travelled on the wire, through
  :class:`~boomstab_bringup.recording.BagRecorder` (metadata version 9, type hashes, offered
  QoS), streamed: the open chunk is flushed every ``flush_period_s`` of message time and of
  wall time, so a SIGKILL loses at most that (``boomstab reindex`` recovers the rest).
- Bag time of a message: its ``header.stamp`` (or ``clock`` for rosgraph_msgs/Clock), i.e.
  simulation time, so a lockstep bag is deterministic; the node clock for unstamped types.
- The received sample is not decoded at all: the subscriptions are created with ``raw=True``
  (rclpy's own option, which the DDS backend offers too), so the recorder gets the serialized
  message as it came off the wire, as rosbag2 does, and reads the stamp straight from the CDR
  bytes.
- Start-up: the ``recorder/progress`` publisher is created only once every subscription has
  matched its publishers (``publishers=N`` in the spec) and ``match_grace_s`` more have passed
  (so the publishers have seen the recorder's readers too), or after ``match_timeout_s``. The
  plant waits for that publisher before step 0, so step 0 is not published before the recorder
  listens.
- Flow control: ``recorder/progress`` (rosgraph_msgs/Clock) carries the stamp of the newest
  step written on every ``step`` topic (-1 ns before the first: "ready"); the plant
  (``recorder_window_steps``) stays at most that many steps ahead. It is re-sent every
  ``report_period_s`` too, so a sample lost while the plant's reader was still matching cannot
  stall the loop.
  A step topic that has had nothing for ``silent_after_s`` of wall time while other step
  topics moved on (a killed node, an injected sensor dropout) is left out of that minimum
  until it publishes again, so a fault does not stall the loop for ``recorder_timeout_s``.
- On stdout: ``recorder ready``, ``progress t=<s> messages=<n>`` lines every
  ``report_period_s`` of wall time while recording advances, and at the end
  ``recorded <n> messages`` with one ``count <topic> <n>`` line per topic; beside each, the
  event the bringup reads (``recorder_ready``, ``recorder_progress``, ``recorded``:
  :mod:`boomstab_middleware.events`).
- SIGINT/SIGTERM: take whatever is still queued, close the bag, exit 0.
"""

from __future__ import annotations

import struct
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from boomstab_bringup.recording import BagRecorder, qos_profile
from boomstab_bringup.recording.cdr import message_cdr
from boomstab_bringup.recording.topics import TopicSpec, parse_topic_specs
from boomstab_middleware import (
    History,
    QosProfile,
    Reliability,
    message_type,
    run_node,
    stamp_to_nanoseconds,
)
from boomstab_middleware.events import emit_event
from boomstab_middleware.parameters import ParameterError
from boomstab_middleware.timeutil import NANOSECONDS_PER_SECOND, split_nanoseconds
from boomstab_middleware.typestore import get_typestore

__all__ = ['NODE_NAME', 'Recorder', 'main', 'message_stamp_ns']

NODE_NAME = 'recorder_node'
READY_STAMP_NS = -1  # progress before the first step: "subscribed and matched, nothing yet"
_PROGRESS_QOS = QosProfile(depth=10)  # reliable, volatile, keep last 10 (ROS default)


_STAMP = {0x00: struct.Struct('>iI'), 0x01: struct.Struct('<iI')}  # CDR_BE / CDR_LE: sec, nsec


def _stamp_reader(typestore: Any, msgtype: str) -> Callable[[bytes], int] | None:
    """A function reading the stamp from CDR bytes, if the type starts with a Header or Time."""
    _constants, fields = typestore.fielddefs[msgtype]
    if not fields or fields[0][1][0] != 2 or fields[0][1][1] not in (  # Nodetype.NAME
            'std_msgs/msg/Header', 'builtin_interfaces/msg/Time'):
        return None

    def read(cdr: bytes) -> int:
        sec, nanosec = _STAMP[cdr[1]].unpack_from(cdr, 4)
        return int(sec) * NANOSECONDS_PER_SECOND + int(nanosec)

    return read


def message_stamp_ns(msg: Any) -> int | None:
    """The simulation time a message is for: ``header.stamp``, or ``clock`` of a Clock."""
    header = getattr(msg, 'header', None)
    if header is not None and hasattr(header, 'stamp'):
        return stamp_to_nanoseconds(header.stamp)
    clock = getattr(msg, 'clock', None)
    if clock is not None and hasattr(clock, 'sec'):
        return stamp_to_nanoseconds(clock)
    return None


class Recorder:
    """The recorder application on a node (see the module docstring).

    Raises:
        ParameterError: ``bag_path`` empty or existing, bad ``topics`` or periods.
    """

    def __init__(self, node: Any) -> None:
        self.node = node
        self._log = node.get_logger()
        bag_path = node.declare_parameter(
            'bag_path', '', 'bag folder to create (must not exist)').value
        topic_texts = node.declare_parameter(
            'topics', [''], "recorded topics, '<topic> <type> [reliable|best_effort] [depth] "
            "[step]' each").value
        flush_period_s = node.declare_parameter(
            'flush_period_s', 0.5, 'longest stretch of message and wall time held only in '
            'memory [s]').value
        self.report_period_s = node.declare_parameter(
            'report_period_s', 0.25, 'wall time between progress lines on stdout [s]').value
        match_timeout_s = node.declare_parameter(
            'match_timeout_s', 10.0, 'wall time to wait for every topic to have a publisher '
            'before reporting ready anyway [s]').value
        self._match_grace_s = node.declare_parameter(
            'match_grace_s', 0.5, 'wall time between all subscriptions matching and creating '
            'the progress publisher [s]').value
        self._progress_topic = node.declare_parameter(
            'progress_topic', 'recorder/progress', 'where the progress stamp is published').value
        self._silent_after_s = node.declare_parameter(
            'silent_after_s', 1.0, 'wall time without a sample after which a step topic that '
            'others have overtaken is left out of the progress (a killed node, a sensor '
            'dropout) until it publishes again [s]').value
        if not bag_path:
            raise ParameterError(f'{node.get_fully_qualified_name()}: parameter bag_path: '
                                 'must name the bag folder to create')
        if Path(bag_path).exists():
            raise ParameterError(f'{node.get_fully_qualified_name()}: parameter bag_path: '
                                 f'{bag_path} already exists')
        for name, value in (('flush_period_s', flush_period_s),
                            ('report_period_s', self.report_period_s),
                            ('match_timeout_s', match_timeout_s)):
            if not value > 0:
                raise ParameterError(f'{node.get_fully_qualified_name()}: parameter {name}: '
                                     f'must be > 0, got {value}')
        try:
            self.specs = parse_topic_specs(text for text in topic_texts if text)
        except ValueError as exc:
            raise ParameterError(f'{node.get_fully_qualified_name()}: parameter topics: '
                                 f'{exc}') from exc
        if not self.specs:
            raise ParameterError(f'{node.get_fully_qualified_name()}: parameter topics: empty')
        self._typestore = get_typestore()
        self._clock_type = message_type('rosgraph_msgs/msg/Clock')
        self.bag = BagRecorder(bag_path, typestore=self._typestore,
                               flush_period_s=flush_period_s)
        self._flush_period_s = flush_period_s
        self._match_deadline = time.monotonic() + match_timeout_s
        self._last_stamp_ns: dict[str, int] = {}
        self._last_seen: dict[str, float] = {}  # step topic -> wall time of its newest sample
        self._silent: set[str] = set()
        self._step_topics: list[str] = []
        self._subscriptions: list[tuple[TopicSpec, Any]] = []
        self.progress_ns: int | None = None
        self._next_report = time.monotonic()
        self._progress_pub: Any = None
        self._matched_at: float | None = None
        for spec in self.specs:
            self._subscribe(spec)
        self._ready = False
        self._received = 0
        self._reported: tuple[int | None, int] = (None, 0)
        self._last_flush = time.monotonic()

    def _subscribe(self, spec: TopicSpec) -> None:
        resolve = getattr(self.node, 'resolve_topic_name', None)
        topic = resolve(spec.name) if callable(resolve) else spec.name
        self.bag.add_topic(topic, spec.msgtype,
                           qos=qos_profile(reliable=spec.reliable, depth=spec.depth))
        reader_qos = QosProfile(
            reliability=Reliability.RELIABLE if spec.reliable else Reliability.BEST_EFFORT,
            history=History.KEEP_ALL)
        msg_class = message_type(spec.msgtype)
        # Both backends hand over the serialized message itself (raw=True, rclpy's option).
        subscription = self.node.create_subscription(
            msg_class, spec.name, self._writer_for(topic, spec), reader_qos, raw=True)
        self._subscriptions.append((spec, subscription))
        if spec.step:
            self._step_topics.append(topic)

    def _writer_for(self, topic: str, spec: TopicSpec) -> Callable[[Any], None]:
        msgtype = spec.msgtype
        step = spec.step
        read_stamp = _stamp_reader(self._typestore, msgtype)

        def on_message(msg: Any) -> None:
            if isinstance(msg, (bytes, bytearray, memoryview)):  # raw=True
                cdr: bytes | None = bytes(msg)
            else:
                cdr = None
            if cdr is not None:
                stamp_ns = read_stamp(cdr) if read_stamp is not None else None
            else:
                stamp_ns = message_stamp_ns(msg)
                cdr = message_cdr(msg, msgtype, self._typestore)
            if stamp_ns is None:
                stamp_ns = self.node.get_clock().now().nanoseconds
            self.bag.write(topic, stamp_ns, cdr)
            self._received += 1
            if step:
                self._last_stamp_ns[topic] = max(stamp_ns, self._last_stamp_ns.get(topic, 0))
                self._last_seen[topic] = time.monotonic()
                if topic in self._silent:
                    self._silent.discard(topic)
                    self._log.info(f'{topic} publishes again: back in the progress')

        return on_message

    # -- progress ----------------------------------------------------------------------
    def _unmatched(self) -> list[str]:
        """Topics with fewer matched publishers than their spec asks for."""
        counts = getattr(self.node, 'count_publishers', None)
        if not callable(counts):
            return []
        return [spec.name for spec, _ in self._subscriptions
                if counts(spec.name) < spec.publishers]

    def _publish_progress(self, stamp_ns: int) -> None:
        msg = self._clock_type()
        msg.clock.sec, msg.clock.nanosec = split_nanoseconds(stamp_ns)
        self._progress_pub.publish(msg)

    def _become_ready(self) -> bool:
        """Create the progress publisher once everything matched (see the module docstring)."""
        now = time.monotonic()
        missing = self._unmatched()
        if missing and now <= self._match_deadline:
            self._matched_at = None
            return False
        if not missing and self._matched_at is None:
            self._matched_at = now
        if not missing and now - (self._matched_at or now) < self._match_grace_s:
            return False
        if missing:
            self._log.warning(f'too few publishers after the match timeout on '
                              f'{", ".join(missing)}; recording anyway')
        self._progress_pub = self.node.create_publisher(self._clock_type, self._progress_topic,
                                                        _PROGRESS_QOS)
        self._ready = True
        print('recorder ready', flush=True)
        emit_event('recorder_ready')
        self._publish_progress(READY_STAMP_NS)
        return True

    def update_progress(self) -> None:
        """Become ready once, then publish the newest step written on every step topic."""
        if not self._ready and not self._become_ready():
            return
        if not self._last_stamp_ns:
            return
        newest = max(self._last_stamp_ns.values())
        now = time.monotonic()
        for topic, stamp_ns in self._last_stamp_ns.items():
            if (topic not in self._silent and stamp_ns < newest
                    and now - self._last_seen[topic] > self._silent_after_s):
                self._silent.add(topic)
                self._log.warning(f'{topic}: nothing for {self._silent_after_s} s while other '
                                  'topics advanced: left out of the progress until it publishes')
        stamps = [stamp for topic, stamp in self._last_stamp_ns.items()
                  if topic not in self._silent]
        progress = min(stamps) if stamps else newest
        if self.progress_ns is None or progress > self.progress_ns:
            self.progress_ns = progress
            self._publish_progress(progress)

    def report(self, *, force: bool = False) -> None:
        """Print a progress line (if anything changed) and flush the bag on the wall clock."""
        if self._ready:  # heartbeat: a progress sample lost at start-up must not stall the plant
            self._publish_progress(READY_STAMP_NS if self.progress_ns is None
                                   else self.progress_ns)
        state = (self.progress_ns, self._received)
        if force or state != self._reported:
            self._reported = state
            t = 'none' if self.progress_ns is None else f'{self.progress_ns * 1e-9:.6f}'
            print(f'progress t={t} messages={self._received}', flush=True)
            emit_event('recorder_progress', messages=self._received, t_s=None if (
                self.progress_ns is None) else self.progress_ns / NANOSECONDS_PER_SECOND)
        now = time.monotonic()
        if now - self._last_flush >= self._flush_period_s:
            self._last_flush = now
            self.bag.flush()

    # -- main loop ---------------------------------------------------------------------
    def run(self) -> int:
        """Record until shutdown, then drain the queues, close the bag and print the counts."""
        try:
            try:
                while self.node.ok():
                    self.node.spin_once(0.05)
                    self.tick()
            except KeyboardInterrupt:  # rclpy's SIGINT handler raises it out of spin_once
                pass
        finally:
            self.finish()
        return 0

    def server(self) -> Recorder:
        """This recorder as a server of a composed process (:meth:`tick`, :meth:`finish`)."""
        return self

    def tick(self) -> None:
        """After each spin: the progress, and the report every ``report_period_s``."""
        self.update_progress()
        if time.monotonic() >= self._next_report:
            self._next_report = time.monotonic() + self.report_period_s
            self.report()

    def finish(self) -> None:
        """Take what is still queued, close the bag, print the final progress and the counts."""
        try:
            self._drain()
        finally:
            counts = self.bag.close()
        try:
            self.update_progress()
            self.report(force=True)
        except Exception as exc:  # rclpy: the context is already shut down
            self._log.debug(f'no final progress message: {exc}')
            print(f'progress t={(self.progress_ns or 0) * 1e-9:.6f} '
                  f'messages={self._received}', flush=True)
            emit_event('recorder_progress', messages=self._received,
                       t_s=(self.progress_ns or 0) / NANOSECONDS_PER_SECOND)
        print(f'recorded {sum(counts.values())} messages', flush=True)
        for topic in sorted(self.bag.topics):
            print(f'count {topic} {counts.get(topic, 0)}', flush=True)
        emit_event('recorded', counts={topic: counts.get(topic, 0) for topic in self.bag.topics})

    def _drain(self) -> None:
        """Take what arrived before shutdown, until a round of callbacks brings nothing.

        The DDS node still runs ready callbacks in ``spin_once`` after shutdown was requested;
        an rclpy context that is already shut down refuses, and the queues are lost there.
        """
        for _ in range(1000):
            before = self._received
            try:
                self.node.spin_once(0.0)
            except Exception as exc:  # rclpy: context already shut down
                self._log.warning(f'could not take the last queued messages: {exc}')
                return
            if self._received == before:
                return


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point (``python -m boomstab_bringup.recorder_node --ros-args ...``)."""
    return run_node(Recorder, argv, node_name=NODE_NAME)


if __name__ == '__main__':
    sys.exit(main())
