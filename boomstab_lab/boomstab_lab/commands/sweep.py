"""``boomstab sweep``: every controller over seeded random plant variations.

Runs off and the chosen controllers (default all: pd, fuzzy_pd, pressure_feedback) on
``--samples N`` variants of the scenario's machine, drawn from the ranges file
(``boomstab_lab/config/sweep_ranges.yaml`` by default) with sample i's values from
``(seed, i)`` alone; on every core of this machine (``--workers``) or on a Dask scheduler
(``--scheduler ADDRESS``). Writes ``DIR/table.csv``, ``DIR/sweep.json``, ``DIR/report.md``
and PNG figures; the same seed gives the same files whatever the workers or the scheduler.
Progress and the estimated time left go to stderr.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from boomstab_lab.commands.options import add_scenario_option
from boomstab_lab.compare import MODES
from boomstab_lab.experiments import LoopSetup
from boomstab_lab.sweep import (
    SweepJob,
    SweepProgress,
    default_workers,
    parse_controllers,
    run_sweep,
)
from boomstab_lab.sweep_ranges import load_sweep_ranges
from boomstab_lab.sweep_report import write_report
from boomstab_middleware.paramfile import ConfigError

NAME = 'sweep'
HELP = ('run off and the controllers over N seeded random plant variations (ranges YAML) on '
        'every core or a Dask scheduler: table.csv, sweep.json, report.md, PNG distributions')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab sweep``."""
    add_scenario_option(parser)
    parser.add_argument('--samples', type=int, required=True, help='number of variants N')
    parser.add_argument('--out', type=Path, default=Path('out/sweep'), help='output folder')
    parser.add_argument('--seed', type=int, default=0,
                        help='sample i is drawn from numpy SeedSequence(seed).spawn()[i] '
                             '(default 0)')
    parser.add_argument('--ranges', type=Path, default=None,
                        help='ranges YAML (default: the shipped sweep_ranges.yaml)')
    parser.add_argument('--workers', type=int, default=None,
                        help=f'local processes (default: every core, here {default_workers()};'
                             ' 1 runs in this process)')
    parser.add_argument('--scheduler', default=None, metavar='ADDRESS',
                        help='Dask scheduler address (tcp://host:8786): run the samples there')
    parser.add_argument('--controllers', default=','.join(MODES),
                        help='comma-separated modes (off is always run: the reference); '
                             f'default {",".join(MODES)}')
    parser.add_argument('--plant-params', type=Path, default=None,
                        help='plant parameter file (default: the shipped plant_node.yaml)')
    parser.add_argument('--controller-params', type=Path, default=None,
                        help='controller parameter file (default: the shipped one)')
    parser.add_argument('--estimator-params', type=Path, default=None,
                        help='estimator parameter file (default: the shipped one)')
    parser.add_argument('--no-plots', action='store_true', help='skip the PNG figures')


def run(args: argparse.Namespace) -> int:
    """Run the sweep, write the report, print the summary's location and the wall time."""
    if args.samples < 1:
        raise ConfigError(None, '--samples', f'must be >= 1, got {args.samples}')
    if args.seed < 0:
        raise ConfigError(None, '--seed', f'must be >= 0, got {args.seed}')
    if args.workers is not None and args.workers < 1:
        raise ConfigError(None, '--workers', f'must be >= 1, got {args.workers}')
    try:
        modes = parse_controllers(args.controllers)
    except ValueError as exc:
        raise ConfigError(None, '--controllers', str(exc).partition(': ')[2]) from exc
    setup = LoopSetup.load(args.scenario, plant_params_path=args.plant_params,
                           estimator_params_path=args.estimator_params,
                           controller_params_path=args.controller_params)
    ranges = load_sweep_ranges(args.ranges, scenario=setup.scenario,
                               plant_params=setup.plant_params)
    job = SweepJob(setup=setup, scenario=setup.scenario, ranges=ranges, seed=args.seed,
                   modes=modes)
    start = time.perf_counter()
    try:
        rows = run_sweep(job, args.samples, workers=args.workers, scheduler=args.scheduler,
                         progress=SweepProgress(args.samples, stream=sys.stderr))
    except ValueError as exc:  # a sample that is not a valid machine, or whose run failed
        print(f'boomstab sweep: error: {exc}', file=sys.stderr)
        return 2
    wall = time.perf_counter() - start
    paths = write_report(rows, args.out, scenario=setup.scenario.name, seed=args.seed,
                         ranges=ranges, plots=not args.no_plots)
    where = (f'scheduler {args.scheduler}' if args.scheduler
             else f'{args.workers or default_workers()} local worker(s)')
    print(f'{args.samples} samples in {wall:.1f} s on {where} '
          f'({args.samples / wall:.3g} samples/s)')
    for path in paths:
        print(f'wrote {path}')
    return 0
