"""ROS time on the DDS backend: :class:`DdsTime` and :class:`DdsClock` (/clock when use_sim_time).

Part of the DDS backend (:mod:`boomstab_middleware.dds_backend`).
"""

from __future__ import annotations

import time
from typing import Any

from boomstab_middleware.dds_types import message_class
from boomstab_middleware.timeutil import split_nanoseconds


class DdsTime:
    """A point in ROS time (rclpy.time.Time subset)."""

    __slots__ = ('nanoseconds',)

    def __init__(self, nanoseconds: int) -> None:
        self.nanoseconds = int(nanoseconds)

    def seconds_nanoseconds(self) -> tuple[int, int]:
        """(sec, nanosec) as in builtin_interfaces/Time."""
        return split_nanoseconds(self.nanoseconds)

    def to_msg(self) -> Any:
        """As builtin_interfaces/msg/Time."""
        sec, nanosec = self.seconds_nanoseconds()
        return message_class('builtin_interfaces/msg/Time')(sec=sec, nanosec=nanosec)

    def __repr__(self) -> str:
        return f'DdsTime(nanoseconds={self.nanoseconds})'


class DdsClock:
    """ROS time: the system clock, or the last /clock message when ``use_sim_time`` is true.

    Sim time is zero until the first /clock message arrives, as in rclpy.
    """

    def __init__(self) -> None:
        self.use_sim_time = False
        self._sim_nanoseconds = 0

    def now(self) -> DdsTime:
        """The current ROS time."""
        if self.use_sim_time:
            return DdsTime(self._sim_nanoseconds)
        return DdsTime(time.time_ns())

    def set_sim_time(self, nanoseconds: int) -> None:
        """Called for every /clock message."""
        self._sim_nanoseconds = int(nanoseconds)


