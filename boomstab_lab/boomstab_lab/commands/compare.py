"""``boomstab compare``: every controller on one scenario (Tables 5-6), or on a whole suite.

All modes (off, pd, fuzzy_pd, pressure_feedback) run with the shipped parameter files (or the
ones given) on the same machine; nothing is resized. One scenario (default the paper's) writes
``DIR/metrics.json`` (``runs.<mode>``: the fields ``boomstab sim`` writes plus the estimator's
accuracy block), ``DIR/report.md`` (Table 6 beside the paper's, the relative reductions with
met / MISSED beside each, the never-worse check, Table 5 per mode) and Figures 15-19.
``--suite evaluation`` runs every case of that shipped suite and writes ``DIR/suite.md`` (one
table, never-worse marks, the evaluation target, the cost's terms) and ``DIR/suite.json``.
``--ablations BEST_JSON`` (with ``--suite``) instead scores every variant of a ``boomstab tune
--mode ablations`` run's ``best.json`` (each with its own searched knobs) on the suite and
writes ``DIR/ablations.md`` and ``DIR/ablations.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from boomstab_lab.commands.options import add_parameter_file_options, add_scenario_option
from boomstab_lab.compare import (
    ablation_markdown,
    ablation_rows,
    metrics_document,
    plot_comparison,
    render_report,
    run_comparison,
    suite_job,
    suite_markdown,
    targets,
)
from boomstab_lab.experiments import SUITES, Knobs, LoopSetup, map_jobs
from boomstab_lab.poles import table5_poles
from boomstab_sim.core.run_record import write_metrics

NAME = 'compare'
HELP = ('run off, pd, fuzzy_pd and pressure_feedback on one scenario (report.md with Tables 5-6 '
        'beside the paper, Figures 15-19) or on a suite (--suite: one table)')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab compare``."""
    add_scenario_option(parser)
    parser.add_argument('--suite', choices=tuple(SUITES), default=None,
                        help='run every case of this shipped suite instead and write '
                             'DIR/suite.md (evaluation: the cases tuning never sees)')
    parser.add_argument('--out', type=Path, default=Path('out/compare'), help='output folder')
    add_parameter_file_options(parser, 'plant', 'controller', 'estimator')
    parser.add_argument('--workers', type=int, default=1,
                        help='processes for the cases of a suite (default 1)')
    parser.add_argument('--no-plots', action='store_true', help='skip the PNG figures')
    parser.add_argument('--no-poles', action='store_true', help='skip Table 5')
    parser.add_argument('--ablations', type=Path, default=None,
                        help="with --suite: score every variant of this `boomstab tune --mode "
                             "ablations` best.json on the suite (DIR/ablations.md)")


def _ablations(setup: LoopSetup, args: argparse.Namespace) -> int:
    try:
        best = json.loads(args.ablations.read_text(encoding='utf-8'))
        variants = {name: Knobs(**knobs) for name, knobs in best.items()}
    except (OSError, ValueError, TypeError) as exc:
        print(f'boomstab compare: error: --ablations {args.ablations}: {exc}', file=sys.stderr)
        return 2
    rows = ablation_rows(setup, variants, workers=max(args.workers, 1))
    text = ablation_markdown(rows, suite=args.suite)
    args.out.mkdir(parents=True, exist_ok=True)
    md = args.out / 'ablations.md'
    md.write_text(f'# boomstab compare --suite {args.suite} --ablations {args.ablations}\n\n'
                  f'{text}', encoding='utf-8')
    js = args.out / 'ablations.json'
    js.write_text(json.dumps(rows, indent=2) + '\n', encoding='utf-8')
    print(text)
    print(f'wrote {md}\nwrote {js}')
    return 0


def _suite(setup: LoopSetup, args: argparse.Namespace) -> int:
    rows = map_jobs(suite_job, [(setup, case) for case in setup.cases], max(args.workers, 1))
    text = suite_markdown(rows, suite=args.suite)
    args.out.mkdir(parents=True, exist_ok=True)
    md = args.out / 'suite.md'
    md.write_text(f'# boomstab compare --suite {args.suite}\n\n{text}', encoding='utf-8')
    js = args.out / 'suite.json'
    js.write_text(json.dumps({'suite': args.suite, 'cases': rows}, indent=2) + '\n',
                  encoding='utf-8')
    print(text)
    print(f'wrote {md}\nwrote {js}')
    return 0


def run(args: argparse.Namespace) -> int:
    """Run the modes, write the report (or the suite's table), print it."""
    setup = LoopSetup.load(args.scenario, suite=args.suite,
                           plant_params_path=args.plant_params,
                           estimator_params_path=args.estimator_params,
                           controller_params_path=args.controller_params)
    if args.ablations is not None:
        if args.suite is None:
            print('boomstab compare: error: --ablations needs --suite', file=sys.stderr)
            return 2
        return _ablations(setup, args)
    if args.suite is not None:
        return _suite(setup, args)
    comparison = run_comparison(setup)
    met = targets(comparison)
    poles = None if args.no_poles else table5_poles(setup)
    figures = [] if args.no_plots else plot_comparison(comparison, args.out)
    metrics_path = write_metrics(args.out / 'metrics.json',
                                 metrics_document(comparison, met, setup, poles))
    report = render_report(comparison, met, poles=poles, figures=figures, setup=setup)
    report_path = args.out / 'report.md'
    report_path.write_text(report, encoding='utf-8')
    print(report.split('## Figures')[0].rstrip())
    print(f'wrote {metrics_path}')
    print(f'wrote {report_path}')
    for path in figures:
        print(f'wrote {path}')
    return 0
