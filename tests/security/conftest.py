"""The security tests start node processes with the node tests' helpers and fixtures."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'nodes'))  # nodes_support
sys.path.insert(0, str(Path(__file__).resolve().parent))  # netns, netns_hosts

from node_fixtures import launcher  # type: ignore[import-not-found]  # noqa: F401
