"""The ``boomstab`` command line: one subcommand per module in :mod:`boomstab_bringup.commands`.

Each command module defines ``NAME`` (the subcommand), ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``. Errors in user-supplied files are
:class:`~boomstab_middleware.paramfile.ConfigError`; they are printed as one line and the
command exits with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys
from collections.abc import Callable, Sequence
from types import ModuleType

from boomstab_bringup import commands
from boomstab_middleware.paramfile import ConfigError


def _command_modules() -> list[ModuleType]:
    modules = []
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda item: item.name):
        if info.name.startswith('_'):
            continue
        module = importlib.import_module(f'{commands.__name__}.{info.name}')
        if hasattr(module, 'NAME') and hasattr(module, 'run'):
            modules.append(module)
    return modules


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog='boomstab',
        description='Excavator boom stabilisation: simulate, estimate, control, record, replay.')
    parser.add_argument('-v', '--verbose', action='store_true', help='debug logging')
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND', required=True)
    for module in _command_modules():
        # argparse %-formats help strings: a literal '%' (e.g. '+100 %') must be doubled.
        text = module.HELP.replace('%', '%%')
        sub = subparsers.add_parser(module.NAME, help=text, description=text)
        module.add_arguments(sub)
        sub.set_defaults(_run=module.run)
    return parser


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


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``boomstab``; returns the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format='%(levelname)s %(name)s: %(message)s')
    try:
        status: int = args._run(args)
    except ConfigError as exc:
        print(f'boomstab {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'boomstab {args.command}: interrupted', file=sys.stderr)
        return 130
    return status


if __name__ == '__main__':
    sys.exit(main())
