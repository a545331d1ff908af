"""Options several subcommands share: the scenario and the three parameter files."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Literal

__all__ = ['add_parameter_file_options', 'add_scenario_option']

ParameterFile = Literal['plant', 'estimator', 'controller']

_SHIPPED = {
    'plant': 'boomstab_sim/config/plant_node.yaml',
    'estimator': 'boomstab_estimator/config/estimator_node.yaml',
    'controller': 'boomstab_controller/config/controller_node.yaml',
}


def add_scenario_option(parser: argparse.ArgumentParser, *,
                        default_help: str = 'the paper profile, Figure 14') -> None:
    """``--scenario FILE`` (default None: the command's own default, named in the help)."""
    parser.add_argument('--scenario', type=Path, default=None,
                        help=f'scenario YAML (default: {default_help})')


def add_parameter_file_options(parser: argparse.ArgumentParser,
                               *files: ParameterFile) -> None:
    """``--plant-params``, ``--estimator-params``, ``--controller-params`` (those named).

    Each defaults to None: the shipped file of that package.
    """
    for name in files:
        parser.add_argument(f'--{name}-params', type=Path, default=None,
                            help=f'{name} parameter file (default: the shipped {_SHIPPED[name]})')
