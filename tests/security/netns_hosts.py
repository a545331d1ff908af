"""Node processes on test hosts made of network namespaces (see netns.py)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path

from ci_env import cannot_run_here  # type: ignore[import-not-found]
from netns import VethPair, unavailable  # type: ignore[import-not-found]
from nodes_support import NodeLauncher, NodeProcess  # type: ignore[import-not-found]

__all__ = ['NamespaceLauncher', 'veth_pair']


class NamespaceLauncher(NodeLauncher):  # type: ignore[misc]
    """NodeLauncher whose processes run in one network namespace.

    Args:
        domain_id: ROS_DOMAIN_ID of the processes.
        workdir: Where their logs go.
        prefix: The command prefix that enters the namespace (``VethPair.prefix``).
        discovery_range: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` for the processes (None: default).
    """

    def __init__(self, domain_id: int, workdir: Path, prefix: list[str], *,
                 discovery_range: str | None = None) -> None:
        super().__init__(domain_id, workdir)
        self.prefix = prefix
        if discovery_range is not None:
            self.env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = discovery_range

    def _start(self, argv: list[str]) -> NodeProcess:
        return super()._start([*self.prefix, *argv])


@contextlib.contextmanager
def veth_pair(tag: str, *, subnet: int = 213) -> Iterator[VethPair]:
    """Two namespaces joined by a veth pair; a skip (a failure under CI) where none can be."""
    why = unavailable()
    if why:
        cannot_run_here(f'network namespace test hosts unavailable: {why}')
    with VethPair(tag, subnet=subnet) as pair:
        yield pair
