"""builtin_interfaces/Time helpers shared by both backends.

Duck-typed: any object with ``sec`` and ``nanosec`` attributes, i.e. the rclpy and the DDS
message classes alike.

Time in code is float seconds; on the wire it is (int32 sec, uint32 nanosec). Conversions go
through integer nanoseconds so that t = k * dt survives a round trip to within 0.5 ns.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

__all__ = [
    'NANOSECONDS_PER_SECOND',
    'StampLike',
    'header_stamp_nanoseconds',
    'nanoseconds_to_seconds',
    'seconds_to_nanoseconds',
    'set_stamp',
    'split_nanoseconds',
    'stamp_to_nanoseconds',
    'stamp_to_seconds',
]

NANOSECONDS_PER_SECOND = 1_000_000_000  # [ns/s] definition
_INT32_MAX = 2**31 - 1  # builtin_interfaces/Time.sec is int32


class StampLike(Protocol):
    """builtin_interfaces/msg/Time in either backend."""

    sec: int
    nanosec: int


def seconds_to_nanoseconds(t: float) -> int:
    """Round float seconds to integer nanoseconds.

    Raises:
        ValueError: ``t`` is not finite.
    """
    if not math.isfinite(t):
        raise ValueError(f't: must be finite, got {t!r}')
    return round(t * NANOSECONDS_PER_SECOND)


def nanoseconds_to_seconds(nanoseconds: int) -> float:
    """Integer nanoseconds to float seconds."""
    return nanoseconds / NANOSECONDS_PER_SECOND


def split_nanoseconds(nanoseconds: int) -> tuple[int, int]:
    """Return (sec, nanosec) with 0 <= nanosec < 1e9, as ROS stores negative times.

    Raises:
        ValueError: The seconds do not fit builtin_interfaces/Time's int32.
    """
    sec, nanosec = divmod(nanoseconds, NANOSECONDS_PER_SECOND)
    if not -_INT32_MAX - 1 <= sec <= _INT32_MAX:
        raise ValueError(f'time {nanoseconds} ns does not fit builtin_interfaces/Time')
    return sec, nanosec


def stamp_to_nanoseconds(stamp: StampLike | Any) -> int:
    """builtin_interfaces/Time to integer nanoseconds."""
    return int(stamp.sec) * NANOSECONDS_PER_SECOND + int(stamp.nanosec)


def header_stamp_nanoseconds(msg: Any, fallback: int) -> int:
    """A message's ``header.stamp`` in integer nanoseconds, or ``fallback`` if it has none."""
    stamp = getattr(getattr(msg, 'header', None), 'stamp', None)
    return fallback if stamp is None else stamp_to_nanoseconds(stamp)


def stamp_to_seconds(stamp: StampLike | Any) -> float:
    """builtin_interfaces/Time to float seconds."""
    return nanoseconds_to_seconds(stamp_to_nanoseconds(stamp))


def set_stamp(stamp: StampLike | Any, t: float) -> None:
    """Write float seconds ``t`` into a builtin_interfaces/Time in place."""
    stamp.sec, stamp.nanosec = split_nanoseconds(seconds_to_nanoseconds(t))
