"""The launcher fixtures of the node tests, shared with the security tests' conftest."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from nodes_support import NodeLauncher, random_domain_id  # type: ignore[import-not-found]

__all__ = ['launcher', 'module_launcher']


@pytest.fixture
def launcher(tmp_path: Path) -> Iterator[NodeLauncher]:
    """A launcher on a fresh random domain."""
    nodes = NodeLauncher(random_domain_id(), tmp_path)
    try:
        yield nodes
    finally:
        nodes.close()


@pytest.fixture(scope='module')
def module_launcher(tmp_path_factory: pytest.TempPathFactory) -> Iterator[NodeLauncher]:
    """A launcher for a module-scoped run (one fresh random domain)."""
    nodes = NodeLauncher(random_domain_id(), tmp_path_factory.mktemp('nodes'))
    try:
        yield nodes
    finally:
        nodes.close()
