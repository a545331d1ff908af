"""Fixtures for the node tests (helpers in nodes_support.py, next to this file)."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))  # nodes_support, inprocess_chain

from node_fixtures import launcher, module_launcher  # type: ignore[import-not-found]  # noqa: F401
from nodes_support import random_domain_id  # type: ignore[import-not-found]

from boomstab_middleware.dds_backend import DdsContext


@pytest.fixture
def context() -> Iterator[DdsContext]:
    """A DDS participant of this test process on a fresh random domain (no peers)."""
    ctx = DdsContext(domain_id=random_domain_id())
    try:
        yield ctx
    finally:
        ctx.close()
