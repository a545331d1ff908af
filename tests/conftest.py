"""Fixtures for every test directory: ``tests/`` on ``sys.path`` for the shared helpers
(``domain_ids``), which the directories' own conftest files import."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # domain_ids

from boomstab_bringup.kernels import warm_kernels


def pytest_configure(config) -> None:
    """Compile the plant's, estimator's and controller's kernels once, before any worker starts.

    Node processes started by the tests then load them from numba's cache instead of each
    compiling them between their start and their first answer (on a fresh clone that took
    longer than the nodes' start-up wait on a loaded machine).
    """
    if hasattr(config, 'workerinput'):  # a pytest-xdist worker: the main process did it
        return
    warm_kernels()
