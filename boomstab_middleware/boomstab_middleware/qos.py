"""QoS profiles the node code names; each backend translates them to its own QoS objects.

Only the policies ROS 2 nodes commonly set are modelled. The two ROS profiles are spelled
out explicitly (Cyclone DDS's Python defaults differ from ROS's: best-effort readers,
keep-last-1 history).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

__all__ = [
    'CLOCK_QOS',
    'DEFAULT_QOS',
    'SENSOR_DATA_QOS',
    'Durability',
    'History',
    'QosProfile',
    'Reliability',
    'as_qos_profile',
]


class Reliability(enum.Enum):
    """RELIABILITY policy."""

    RELIABLE = 'reliable'
    BEST_EFFORT = 'best_effort'


class Durability(enum.Enum):
    """DURABILITY policy."""

    VOLATILE = 'volatile'
    TRANSIENT_LOCAL = 'transient_local'


class History(enum.Enum):
    """HISTORY policy kind."""

    KEEP_LAST = 'keep_last'
    KEEP_ALL = 'keep_all'


@dataclass(frozen=True, kw_only=True)
class QosProfile:
    """A reader or writer QoS profile (deadline, lifespan and liveliness stay at ROS defaults).

    Attributes:
        reliability: Delivery guarantee.
        durability: Whether late joiners get the last samples.
        history: Keep the last ``depth`` samples or all.
        depth: History depth in samples (ignored for KEEP_ALL), >= 1.
    """

    reliability: Reliability = Reliability.RELIABLE
    durability: Durability = Durability.VOLATILE
    history: History = History.KEEP_LAST
    depth: int = 10

    def __post_init__(self) -> None:
        if not isinstance(self.depth, int) or isinstance(self.depth, bool) or self.depth < 1:
            raise ValueError(f'depth: must be an integer >= 1, got {self.depth!r}')
        for name, kind in (('reliability', Reliability), ('durability', Durability),
                           ('history', History)):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f'{name}: must be a {kind.__name__}, got {getattr(self, name)!r}')


DEFAULT_QOS = QosProfile()
"""rmw_qos_profile_default: reliable, volatile, keep last 10."""

SENSOR_DATA_QOS = QosProfile(reliability=Reliability.BEST_EFFORT, depth=5)
"""rmw_qos_profile_sensor_data: best effort, volatile, keep last 5."""

CLOCK_QOS = QosProfile(reliability=Reliability.BEST_EFFORT, depth=1)
"""What rclpy's TimeSource subscribes /clock with: best effort, keep last 1."""


def as_qos_profile(qos: QosProfile | int) -> QosProfile:
    """Accept a profile or, as rclpy does, a bare history depth (reliable, volatile, keep last).

    Raises:
        TypeError: ``qos`` is neither.
    """
    if isinstance(qos, QosProfile):
        return qos
    if isinstance(qos, int) and not isinstance(qos, bool):
        return QosProfile(depth=qos)
    raise TypeError(f'qos: expected a QosProfile or a history depth, got {qos!r}')
