"""``boomstab bringup``: the four nodes as separate processes on one scenario, recorded."""

from __future__ import annotations

import argparse

from boomstab_bringup import bringup

NAME = 'bringup'
HELP = ('run plant, estimator, controller and recorder as separate processes in /boom on a '
        'scenario; write OUT/bag and OUT/metrics.json')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the command's options (the same as the ``bringup`` executable's)."""
    bringup.add_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run the bringup; 0 when the scenario ran to its end and the bag is complete."""
    return bringup.run(args)
