"""What CI means to a test that cannot run here: a skip with the reason elsewhere, a failure
under ``CI=true`` (CI must run every test)."""

from __future__ import annotations

import os
from typing import NoReturn

import pytest

__all__ = ['cannot_run_here', 'in_ci']


def in_ci() -> bool:
    """True under ``CI=true`` (also ``1`` or ``yes``)."""
    return os.environ.get('CI', '').strip().lower() in ('true', '1', 'yes')


def cannot_run_here(why: str) -> NoReturn:
    """Skip the test with ``why``; under CI fail it instead."""
    if in_ci():
        pytest.fail(f'CI=true and this test cannot run: {why}', pytrace=False)
    pytest.skip(why)
