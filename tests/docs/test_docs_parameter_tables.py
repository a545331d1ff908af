"""docs/nodes.md lists every parameter of the three nodes, with the node options' defaults.

A parameter added to a node's options or to a core's parameter dataclass without its row in the
tables of docs/nodes.md (or a row left for one that is gone) fails here.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Any

import pytest

from boomstab_controller.controller_node import ControllerNodeOptions
from boomstab_controller.core.params import ControllerParams
from boomstab_estimator.core.params import EstimatorParams
from boomstab_estimator.estimator_node import EstimatorNodeOptions
from boomstab_sim.core.params import PlantParams
from boomstab_sim.plant_node import PlantNodeOptions

DOC = Path(__file__).resolve().parents[2] / 'docs' / 'nodes.md'

TABLES: list[tuple[str, Any]] = [
    ('plant_node: node options', PlantNodeOptions),
    ('plant_node: plant parameters', PlantParams),
    ('estimator_node: node options', EstimatorNodeOptions),
    ('estimator_node: estimator parameters', EstimatorParams),
    ('controller_node: node options', ControllerNodeOptions),
    ('controller_node: controller parameters', ControllerParams),
]


def _rows(title: str) -> dict[str, list[str]]:
    """Parameter name -> the cells of its row, in the ``### <title>`` section."""
    sections = re.split(r'^### ', DOC.read_text(encoding='utf-8'), flags=re.MULTILINE)
    matching = [s for s in sections if s.startswith(title)]
    assert len(matching) == 1, f'docs/nodes.md: no single section "### {title}"'
    rows: dict[str, list[str]] = {}
    for line in matching[0].splitlines():
        match = re.match(r'\| `([^`]+)` \|', line)
        if match:
            rows[match.group(1)] = [cell.strip() for cell in line.strip('|').split('|')]
    return rows


@pytest.mark.parametrize(('title', 'cls'), TABLES, ids=[t for t, _ in TABLES])
def test_every_parameter_has_its_row(title: str, cls: Any) -> None:
    fields = {f.name for f in dataclasses.fields(cls)}
    rows = set(_rows(title))
    assert not fields - rows, f'{title}: parameters with no row in docs/nodes.md'
    assert not rows - fields, f'{title}: rows for parameters that do not exist'


@pytest.mark.parametrize(('title', 'cls'), [t for t in TABLES if 'node options' in t[0]],
                         ids=[t for t, _ in TABLES if 'node options' in t])
def test_node_option_defaults_are_the_documented_ones(title: str, cls: Any) -> None:
    rows = _rows(title)
    for f in dataclasses.fields(cls):
        documented = rows[f.name][2].strip('`')
        default = f.default
        spelled = {str(default), repr(default), str(default).lower()}
        assert documented in spelled, f'{title}: {f.name} documented {documented!r}, ' \
            f'default {default!r}'
