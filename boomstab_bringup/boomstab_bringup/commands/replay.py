"""``boomstab replay BAG --out DIR``: a recorded bag through the estimator core, offline."""

from __future__ import annotations

import argparse

from boomstab_bringup import replay

NAME = 'replay'
HELP = ('feed a bag\'s work-port pressures and commands through the estimator offline; write '
        'DIR/bag with the estimates added and DIR/accuracy.json')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the command's options (the same as the ``replay`` executable's)."""
    replay.add_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Replay; 0 on success, 1 on a bag problem (after replaying what could be read)."""
    return replay.run(args)
