"""Fixtures for the node tests (helpers in nodes_support.py, next to this file)."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))  # nodes_support, inprocess_chain

from nodes_support import NodeLauncher, random_domain_id  # type: ignore[import-not-found]

from boomstab_middleware.dds_backend import DdsContext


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


@pytest.fixture
def context() -> Iterator[DdsContext]:
    """A DDS participant of this test process on a fresh random domain (no peers)."""
    ctx = DdsContext(domain_id=random_domain_id())
    try:
        yield ctx
    finally:
        ctx.close()
