"""Publishers, subscriptions and timers of the DDS backend.

Part of the DDS backend (:mod:`boomstab_middleware.dds_backend`). Nodes are typed ``Any`` here:
:mod:`~boomstab_middleware.dds_node` imports this module, not the other way round.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

from cyclonedds._clayer import ddspy_take, ddspy_write
from cyclonedds.core import DDSException, InstanceState, ReadCondition, SampleState, ViewState
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader

from boomstab_middleware.dds_clock import DdsClock
from boomstab_middleware.dds_config import MiddlewareError
from boomstab_middleware.dds_graph import DdsContext, _gid, _matched
from boomstab_middleware.dds_qos import _typehash_user_data, dds_qos
from boomstab_middleware.fastcdr import decoder, encoder
from boomstab_middleware.names import dds_topic_name
from boomstab_middleware.qos import QosProfile

_TAKE_BATCH = 256  # samples taken per reader per wake-up
_ANY_SAMPLE = SampleState.Any | ViewState.Any | InstanceState.Any  # take's default mask


def _endpoint(kind: Any, context: DdsContext, msg_type: type[Any], topic: str,
              qos: QosProfile) -> Any:
    """A DataWriter or DataReader on ``rt<topic>`` with the ROS QoS and the type hash."""
    parent = context.publisher if kind is DataWriter else context.subscriber
    try:
        return kind(parent, context.topic(dds_topic_name(topic), msg_type),
                    qos=dds_qos(qos, user_data=_typehash_user_data(msg_type.__msgtype__)))
    except MiddlewareError:
        raise
    except Exception as exc:  # cyclonedds raises DDSException with a return code
        raise MiddlewareError(f"cannot create a {kind.__name__} on '{topic}': {exc}") from exc


class DdsPublisher:
    """A ROS publisher: one DDS writer on ``rt/<topic>``."""

    def __init__(self, node: Any, msg_type: type[Any], topic: str, qos: QosProfile) -> None:
        self.msg_type = msg_type
        self.topic_name = topic
        self.qos = qos
        self._writer = _endpoint(DataWriter, node.context, msg_type, topic, qos)
        self._writer_ref = self._writer._ref
        self._encode = encoder(msg_type.__msgtype__)  # None: cyclonedds' own serializer
        self.gid = _gid(self._writer)

    def publish(self, msg: Any) -> None:
        """Send one message.

        Raises:
            TypeError: ``msg`` is not of the publisher's type.
            ValueError: A field cannot be encoded (wrong type, integer out of range); nothing
                is sent.
        """
        if not isinstance(msg, self.msg_type):
            raise TypeError(
                f"publisher on '{self.topic_name}' sends {self.msg_type.__msgtype__}, "
                f'got {type(msg).__name__}')
        data = None
        if self._encode is not None:
            try:
                data = self._encode(msg)  # the bytes DataWriter.write would send (fastcdr)
            except Exception:  # cyclonedds' serializer says which field (below)
                data = None
        if data is None:
            try:
                self._writer.write(msg)
            except Exception as exc:  # cyclonedds raises a bare Exception for unencodable fields
                raise ValueError(
                    f"cannot publish {self.msg_type.__msgtype__} on '{self.topic_name}': {exc}"
                ) from exc
            return
        status = ddspy_write(self._writer_ref, data)
        if status < 0:
            raise MiddlewareError(f"cannot publish on '{self.topic_name}': "
                                  f'{DDSException(status, "write")}')

    def get_subscription_count(self) -> int:
        """Matched readers (any vendor) right now."""
        return len(_matched(self._writer.get_matched_subscriptions))


class DdsSubscription:
    """A ROS subscription: one DDS reader on ``rt/<topic>``; callbacks run from spin."""

    def __init__(
        self, node: Any, msg_type: type[Any], topic: str,
        callback: Callable[[Any], None], qos: QosProfile, *, raw: bool = False,
    ) -> None:
        self.msg_type = msg_type
        self.topic_name = topic
        self.qos = qos
        self.callback = callback
        self.raw = raw
        self._reader = _endpoint(DataReader, node.context, msg_type, topic, qos)
        self._reader_ref = self._reader._ref
        self._decode = decoder(msg_type.__msgtype__)  # None: cyclonedds' own deserializer
        self.condition = ReadCondition(
            self._reader, SampleState.NotRead | ViewState.Any | InstanceState.Any)
        self.gid = _gid(self._reader)

    def get_publisher_count(self) -> int:
        """Matched writers (any vendor) right now."""
        return len(_matched(self._reader.get_matched_publications))

    def take(self) -> list[Any]:
        """Take every valid sample waiting (without calling the callback).

        Decoded with :mod:`boomstab_middleware.fastcdr` where the type allows (else cyclonedds'
        ``DataReader.take``), each with its ``sample_info`` as cyclonedds sets it; with
        ``raw`` the serialized samples as ``bytes`` (CDR with its encapsulation header, as
        rclpy's ``raw=True`` gives them).
        """
        samples: list[Any] = []
        decode = self._decode
        while True:
            if decode is None and not self.raw:
                batch = self._reader.take(N=_TAKE_BATCH)
                samples.extend(s for s in batch if isinstance(s, self.msg_type))
                if len(batch) < _TAKE_BATCH:
                    return samples
                continue
            taken = ddspy_take(self._reader_ref, _ANY_SAMPLE, _TAKE_BATCH)
            if isinstance(taken, int):
                raise MiddlewareError(f"cannot take from '{self.topic_name}': "
                                      f'{DDSException(taken, "take")}')
            for data, info in taken:
                if not info.valid_data:
                    continue  # a dispose or unregister: no sample (cyclonedds' InvalidSample)
                if self.raw or decode is None:
                    samples.append(data)
                    continue
                sample = decode(data)
                sample.sample_info = info
                samples.append(sample)
            if len(taken) < _TAKE_BATCH:
                return samples

    def dispatch(self) -> int:
        """Call the callback for each waiting sample, in arrival order; returns how many."""
        samples = self.take()
        for sample in samples:
            self.callback(sample)
        return len(samples)


class DdsTimer:
    """A periodic timer on the node clock (sim time when ``use_sim_time``)."""

    def __init__(self, clock: DdsClock, period_sec: float, callback: Callable[[], None]) -> None:
        if not (math.isfinite(period_sec) and period_sec > 0):
            raise ValueError(f'timer_period_sec: must be > 0, got {period_sec!r}')
        self.period_ns = max(1, round(period_sec * 1e9))
        self.callback = callback
        self._clock = clock
        self._monotonic = not clock.use_sim_time
        self.next_ns = self._now() + self.period_ns
        self.canceled = False

    def _now(self) -> int:
        return time.monotonic_ns() if self._monotonic else self._clock.now().nanoseconds

    def time_until_due_ns(self) -> int | None:
        """Wall nanoseconds until due (None for sim-time timers, which wait for /clock)."""
        if self.canceled or not self._monotonic:
            return None
        return max(0, self.next_ns - time.monotonic_ns())

    def fire_if_due(self) -> bool:
        """Run the callback if due; skips missed periods like rclpy."""
        if self.canceled:
            return False
        now = self._now()
        if now < self.next_ns:
            return False
        missed = (now - self.next_ns) // self.period_ns
        self.next_ns += (missed + 1) * self.period_ns
        self.callback()
        return True

    def cancel(self) -> None:
        """Stop the timer."""
        self.canceled = True

    def is_canceled(self) -> bool:
        """Whether :meth:`cancel` was called."""
        return self.canceled


