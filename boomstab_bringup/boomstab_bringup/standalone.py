"""One ``boomstab`` command as an executable of its own, with the command line's error rule."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from boomstab_middleware.paramfile import ConfigError

__all__ = ['standalone_main']


def standalone_main(
    prog: str,
    description: str,
    add_arguments: Callable[[argparse.ArgumentParser], None],
    run: Callable[[argparse.Namespace], int],
    argv: Sequence[str] | None = None,
) -> int:
    """One command as its own executable (``ros2 run boomstab_bringup bringup``, ``replay``).

    Same error rule as ``boomstab``: a bad file is one line on stderr and exit status 2.
    """
    parser = argparse.ArgumentParser(prog=prog, description=description)
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except ConfigError as exc:
        print(f'{prog}: error: {exc}', file=sys.stderr)
        return 2
