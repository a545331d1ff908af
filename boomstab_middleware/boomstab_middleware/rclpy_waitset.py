"""A lean spin for rclpy nodes: rclpy's own wait-set API, built once, subscriptions taken directly.

``SingleThreadedExecutor.spin_once(timeout)`` creates an rcl timer for the timeout, gathers
every entity of its nodes, enters each handle's context manager, allocates a new
``_rclpy.WaitSet``, waits, and then runs one callback through a Task and a coroutine. In a
lockstep loop that waits once per hop this was most of every node's CPU (docs/nodes.md).

:class:`LeanSpinner` keeps one ``_rclpy.WaitSet`` for the nodes it serves (rebuilt only when
an entity is added or removed), waits on it with the timeout given to rcl directly, and takes
every ready subscription's message and calls its callback in the same pass. Anything else that
is ready (a timer, a guard condition, the SIGINT guard) is handed to the nodes' ordinary
executor for one ``spin_once(0)``, so the standard semantics of those stay rclpy's own. The
services (the parameter services, six per node) and the QoS event handlers (waitables that only
log) are left out of the lean wait: that executor pass, which also runs every ``SWEEP_S``, serves
them (a ``ros2 param set`` is answered within ``SWEEP_S``).
``BOOMSTAB_RCLPY_SPIN=executor`` spins on the executor alone (the A/B baseline of
bench/bench_lockstep.py).
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from typing import Any

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

__all__ = ['SPIN_ENV', 'LeanSpinner', 'lean_spin_enabled']

SPIN_ENV = 'BOOMSTAB_RCLPY_SPIN'  # 'lean' (default) or 'executor'
_NS_PER_S = 1_000_000_000  # [ns/s] definition
SWEEP_S = 0.1  # [s] wall, the executor's full wait at least this often (QoS events)


def lean_spin_enabled() -> bool:
    """True unless ``$BOOMSTAB_RCLPY_SPIN`` is ``executor``.

    Raises:
        RuntimeError: An unknown value.
    """
    wanted = os.environ.get(SPIN_ENV, '').strip().lower() or 'lean'
    if wanted not in ('lean', 'executor'):
        raise RuntimeError(f"{SPIN_ENV}='{wanted}': expected 'lean' or 'executor'")
    return wanted == 'lean'


class LeanSpinner:
    """One wait set over the entities of ``nodes``; ready subscriptions served directly.

    Args:
        nodes: The nodes (one for a node alone, several for nodes composed into one process).
        executor: The executor the nodes are added to (services, timers, guards, shutdown).
    """

    def __init__(self, nodes: Sequence[Any], executor: Any) -> None:
        self.nodes = list(nodes)
        self.executor = executor
        self._signature: tuple[int, ...] = ()
        self._wait_set: Any = None
        self._subscriptions: dict[int, Any] = {}
        self._adds: list[tuple[Any, Any]] = []  # (wait set's add method, handle), built once
        self._other_kinds: tuple[str, ...] = ()
        self._next_sweep = 0.0

    def _rebuild_if_changed(self) -> None:
        # Entities are only added and removed (never swapped in place): their counts tell.
        # (rclpy's Node keeps them in lists; its properties hand out iterators.)
        signature = tuple(len(group) for node in self.nodes for group in (
            node._subscriptions, node._timers, node._clients, node._guards))
        if signature == self._signature and self._wait_set is not None:
            return
        subscriptions = [sub for node in self.nodes for sub in node.subscriptions]
        timers = [timer for node in self.nodes for timer in node.timers]
        clients = [client for node in self.nodes for client in node.clients]
        guards = [gc for node in self.nodes for gc in node.guards]
        guards += [gc for gc in (getattr(self.executor, '_guard', None),
                                 getattr(self.executor, '_sigint_gc', None)) if gc is not None]
        self._signature = signature
        wait_set = _rclpy.WaitSet(len(subscriptions), len(guards), len(timers), len(clients),
                                  0, 0, self.nodes[0].context.handle)
        self._wait_set = wait_set
        self._subscriptions = {sub.handle.pointer: sub for sub in subscriptions}
        self._adds = ([(wait_set.add_subscription, sub.handle) for sub in subscriptions]
                      + [(wait_set.add_timer, timer.handle) for timer in timers]
                      + [(wait_set.add_client, client.handle) for client in clients]
                      + [(wait_set.add_guard_condition, gc.handle) for gc in guards])
        self._other_kinds = tuple(kind for kind, group in (
            ('timer', timers), ('client', clients), ('guard_condition', guards)) if group)

    def spin_once(self, timeout_sec: float | None) -> bool:
        """Wait up to ``timeout_sec`` (None: forever), serve what is ready.

        Returns:
            True when something other than a subscription was ready (then handed to the
            executor, which may raise rclpy's shutdown exceptions).
        """
        self._rebuild_if_changed()
        wait_set = self._wait_set
        wait_set.clear_entities()
        for add, handle in self._adds:
            add(handle)
        timeout_ns = -1 if timeout_sec is None else max(0, round(timeout_sec * _NS_PER_S))
        wait_set.wait(timeout_ns)
        for pointer in wait_set.get_ready_entities('subscription'):
            sub = self._subscriptions[pointer]
            taken = sub.handle.take_message(sub.msg_type, sub.raw)
            if taken is None:
                continue
            if sub._callback_type is sub.CallbackType.MessageOnly:
                sub.callback(taken[0])
            else:
                sub.callback(*taken)
        other = any(wait_set.get_ready_entities(kind) for kind in self._other_kinds)
        now = time.monotonic()
        if other or now >= self._next_sweep:
            # The rest, and every SWEEP_S the services (parameter services: a request waits
            # at most SWEEP_S) and the QoS event handlers (waitables that only log): the
            # executor's own wait sees them.
            self._next_sweep = now + SWEEP_S
            self.executor.spin_once(timeout_sec=0)
        return other
