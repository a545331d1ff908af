"""Waiting for matches, written once against the seam (works on both backends).

Samples written before a reader has matched are lost (Fast DDS announces its readers on a
1 s discovery heartbeat), so publishers in a lockstep loop wait for their subscribers first.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any

__all__ = ['spin_until', 'wait_for_subscribers']


def wait_for_subscribers(
    node: Any,
    publishers: Any | Iterable[Any],
    *,
    count: int = 1,
    timeout_sec: float = 10.0,
) -> bool:
    """Spin ``node`` until every publisher has at least ``count`` matched subscriptions.

    Args:
        node: The node owning the publishers (spun meanwhile, so its callbacks keep running).
        publishers: One publisher or several.
        count: Subscriptions each needs.
        timeout_sec: Give up after this long (wall clock).

    Returns:
        True when all matched, False on timeout or shutdown.
    """
    group: list[Any] = (list(publishers) if isinstance(publishers, (list, tuple, set))
                        else [publishers])
    deadline = time.monotonic() + timeout_sec
    while node.ok():  # checked first: rclpy raises on a shut-down context
        if all(pub.get_subscription_count() >= count for pub in group):
            return True
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return False
        node.spin_once(min(0.01, remaining))
    return False


def spin_until(node: Any, predicate: Callable[[], bool], *, timeout_sec: float) -> bool:
    """Spin ``node`` until ``predicate()`` is true (e.g. "the command for step k arrived").

    Returns:
        True when the predicate held, False on timeout (wall clock) or shutdown.
    """
    deadline = time.monotonic() + timeout_sec
    while not predicate():
        remaining = deadline - time.monotonic()
        if remaining <= 0 or not node.ok():
            return False
        node.spin_once(min(0.1, remaining))
    return True
