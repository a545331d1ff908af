"""The ``boomstab`` command line: one subcommand per command module.

The modules are those of :mod:`boomstab_bringup.commands` (bringup, replay, identify, reindex)
and those that other installed packages register under the ``boomstab.commands`` entry-point
group, as ``ros2cli`` finds its verbs: ``boomstab_lab`` registers the in-process research
commands (sim, compare, tune, ...) that way, so this package never imports the lab. Each
command module defines ``NAME`` (the subcommand), ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``. Errors in user-supplied files are
:class:`~boomstab_middleware.paramfile.ConfigError`; they are printed as one line and the
command exits with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.metadata
import logging
import pkgutil
import sys
from collections.abc import Sequence
from types import ModuleType

from boomstab_bringup import commands
from boomstab_middleware.paramfile import ConfigError

#: The entry-point group other packages register their ``boomstab`` commands under.
ENTRY_POINT_GROUP = 'boomstab.commands'


def _command_modules() -> list[ModuleType]:
    names = [f'{commands.__name__}.{info.name}'
             for info in pkgutil.iter_modules(commands.__path__) if not info.name.startswith('_')]
    names += [entry.value for entry in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)]
    modules = [importlib.import_module(name) for name in names]
    found = sorted((m for m in modules if hasattr(m, 'NAME') and hasattr(m, 'run')),
                   key=lambda m: str(m.NAME))
    seen: set[str] = set()
    for module in found:
        if module.NAME in seen:
            raise RuntimeError(f'boomstab: two modules register the command {module.NAME!r}')
        seen.add(module.NAME)
    return found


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
