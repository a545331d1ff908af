"""Waiting for matches, written once against the seam (works on both backends).

Samples written before a reader has matched are lost (Fast DDS announces its readers on a
1 s discovery heartbeat), so publishers in a lockstep loop wait for their subscribers first.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any

__all__ = ['publish_until', 'spin_until', 'wait_for_subscribers']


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


def publish_until(
    node: Any,
    publisher: Any,
    msg: Any,
    done: Callable[[], bool],
    *,
    resend_sec: float = 0.5,
    timeout_sec: float = 10.0,
) -> bool:
    """Publish ``msg`` and spin until ``done()``, publishing it again every ``resend_sec``.

    For the first step of a lockstep loop: a reader that has not yet matched the writer
    when a sample arrives drops it (and a volatile reader that matches later skips it), so
    the writer cannot know the first sample arrived until the answer comes back. Receivers
    must ignore a sample whose stamp they already handled.

    Returns:
        True when ``done()`` held, False on timeout (wall clock) or shutdown.
    """
    if not resend_sec > 0:
        raise ValueError(f'resend_sec: must be > 0, got {resend_sec!r}')
    deadline = time.monotonic() + timeout_sec
    while node.ok():
        publisher.publish(msg)
        if spin_until(node, done, timeout_sec=min(resend_sec, deadline - time.monotonic())):
            return True
        if time.monotonic() >= deadline:
            return False
    return False
