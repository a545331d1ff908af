"""Fixtures for the speed golden test (the cases are in golden_cases.py, next to this file)."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # golden_cases
