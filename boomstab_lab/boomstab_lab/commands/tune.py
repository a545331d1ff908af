"""``boomstab tune``: the documented search for every controlled mode's parameters.

Runs :func:`boomstab_lab.search.search` (grid, then compass refinement; deterministic,
no random numbers; bounded; time-boxed, the same budget per mode) on the **training suite**
(``boomstab_sim/config/scenarios/paper.yaml`` and ``train_*.yaml``; the evaluation suite's
``eval_*.yaml`` are never read), for ``pd``, ``pressure_feedback`` and ``fuzzy_pd`` (which also
starts from a schedule around the fixed PD's gains) on the same machine (the parameter files'
plant, estimator and operator mapping), and writes:

- ``OUT/controller_node.yaml``: the parameter file (every mode, each value with its source);
- ``OUT/history.jsonl`` and ``OUT/search.md``: every evaluated candidate;
- ``OUT/best.json``: the best knobs per mode (warm start for ``--start``);
- ``OUT/one_gain_constant.md`` (fuzzy_pd): the best schedule beside the same point with Kp,
  then Kd, held constant or scheduled 2:1, scored on the training suite.

``--install`` also writes the controller file over the shipped
``boomstab_controller/config/controller_node.yaml``. Run it under ``nice``.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import shutil
import sys
from pathlib import Path

from boomstab_controller.core.params import CORRECTING_MODES, default_params_path
from boomstab_lab.commands.options import add_parameter_file_options
from boomstab_lab.experiments import (
    AUTHORITY_VARIANTS,
    Evaluation,
    Knobs,
    LoopSetup,
    authority_markdown,
    evaluate_many,
)
from boomstab_lab.objective import PAPER_REDUCTIONS
from boomstab_lab.search import (
    SearchResult,
    SearchSpace,
    default_search_space,
    render_controller_file,
    search,
)
from boomstab_sim.core.paper import EVENT_NAMES

NAME = 'tune'
HELP = ('search the gains of fuzzy_pd, pd and pressure_feedback on the training suite (grid + '
        'compass, time-boxed, same budget each); write the parameter file')

#: Search order: the fixed PD first, so that the fuzzy search can also start from a schedule
#: around its gains (its budget is the same; the baselines lose nothing by it).
MODES = tuple(sorted(CORRECTING_MODES, key=lambda mode: mode == 'fuzzy_pd'))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab tune``."""
    parser.add_argument('--mode', choices=('all', *MODES), default='all',
                        help='all = pd, pressure_feedback, then fuzzy_pd (default)')
    parser.add_argument('--suite', choices=('training',), default='training',
                        help='the shipped suite scored (only training: evaluation is never '
                             'tuned on)')
    parser.add_argument('--scenario', type=Path, default=None,
                        help='score this one scenario instead of the training suite')
    add_parameter_file_options(parser, 'plant', 'estimator')
    parser.add_argument('--controller-params', type=Path, default=None,
                        help='controller file for the values not searched (default: shipped)')
    parser.add_argument('--budget-s', type=float, default=300.0,
                        help='wall-clock budget per mode in seconds (default 300)')
    parser.add_argument('--workers', type=int, default=1,
                        help='processes evaluating candidates in parallel (default 1)')
    parser.add_argument('--min-step-fraction', type=float, default=0.125,
                        help='refinement stops when its steps are this fraction of the initial '
                             'ones (default 0.125)')
    parser.add_argument('--quick', action='store_true',
                        help='a tiny grid and one refinement pass (for tests and smoke runs)')
    parser.add_argument('--start', type=Path, action='append', default=[],
                        help="a previous run's OUT/best.json: its best points are evaluated "
                             'first and may start the refinement (warm start); repeatable')
    parser.add_argument('--refine-only', action='store_true',
                        help='with --start: skip the grid, refine from the start points only')
    parser.add_argument('--out', type=Path, default=Path('out/tune'), help='output folder')
    parser.add_argument('--authority', action='store_true',
                        help='run only the authority experiments (lab.experiments.'
                             'AUTHORITY_VARIANTS) on the paper scenario; write OUT/authority.md')
    parser.add_argument('--install', action='store_true',
                        help='also write the controller file over the shipped '
                             'boomstab_controller/config/controller_node.yaml')


def _quick(space: SearchSpace) -> SearchSpace:
    """One grid value per dimension (the first), two dimensions: a smoke-test search."""
    dims = tuple(dataclasses.replace(d, grid=d.grid[:1]) for d in space.dimensions[:2])
    return dataclasses.replace(space, dimensions=dims)


def _around(fixed: Knobs) -> dict[str, float]:
    """A fuzzy schedule around a fixed PD's gains: ranges 0.6..1 of 1.25 x its gains.

    At K' = 0.5 (the middle of the surface) the scheduled gains equal the fixed PD's.
    """
    return {'kp_max': 1.25 * fixed.kp_fixed, 'kd_max': 1.25 * fixed.kd_fixed, 'kp_ratio': 0.6,
            'kd_ratio': 0.6, 'x_norm_scale': 1.0, 'dx_norm_scale': 1.0}


def _search_markdown(results: dict[str, SearchResult], setup: LoopSetup) -> str:
    cases = ', '.join(case.name for case in setup.cases)
    lines = ['# boomstab tune: every evaluated candidate', '',
             f'Cases scored (mean cost): {cases}. Columns: reductions (%) against `off` on the '
             'paper case at the 2 / 5 / 10 / 12 s events (paper: overshoot '
             + ' / '.join(f'{PAPER_REDUCTIONS[n][0]:.1f}' for n in EVENT_NAMES)
             + ', settling ' + ' / '.join(f'{PAPER_REDUCTIONS[n][1]:.1f}' for n in EVENT_NAMES)
             + '), final shift, never-worse violations over all cases, cost (lower is better, '
             'boomstab_lab/boomstab_lab/objective.py).', '']
    for mode, result in results.items():
        lines += [f'## {mode}: {len(result.history)} candidates in {result.elapsed_s:.0f} s'
                  f'{" (stopped by the time box)" if result.stopped_by_time else ""}', '',
                  '```']
        lines += [e.row() for e in result.history]
        lines += ['```', '', f'best: `{result.best.row()}`', '']
    return '\n'.join(lines)


def _history_rows(result: SearchResult) -> list[str]:
    return [json.dumps({
        'mode': result.mode, 'knobs': dataclasses.asdict(e.knobs), 'cost': e.cost,
        'reductions': {n: list(v) for n, v in e.reductions().items()},
        'final_shift_m': e.final_shift_m(),
        'never_worse_violations': e.never_worse_violations(),
        'saturated_fraction': e.summary.get('saturated_fraction', 0.0)})
        for e in result.history]


def one_gain_constant(setup: LoopSetup, best: Evaluation, *, workers: int
                      ) -> list[tuple[str, Evaluation]]:
    """The best fuzzy schedule beside it with Kp, then Kd, held constant or scheduled 2:1.

    Each variant changes only the small end of one range (``k_min``): equal to ``k_max``
    (the gain held constant) or half of it (scheduled over 2:1); a variant equal to the best
    point is not run again.
    """
    k = best.knobs
    variants = [
        ('Kp held constant (kp_min = kp_max)', dataclasses.replace(k, kp_min=k.kp_max)),
        ('Kp scheduled 2:1 (kp_min = kp_max / 2)', dataclasses.replace(k, kp_min=k.kp_max / 2)),
        ('Kd held constant (kd_min = kd_max)', dataclasses.replace(k, kd_min=k.kd_max)),
        ('Kd scheduled 2:1 (kd_min = kd_max / 2)', dataclasses.replace(k, kd_min=k.kd_max / 2)),
    ]
    variants = [(label, v) for label, v in variants if v != k]
    evaluations = evaluate_many(setup, [v for _, v in variants], workers=workers)
    return [('searched schedule', best),
            *zip([label for label, _ in variants], evaluations, strict=True)]


def _authority(args: argparse.Namespace) -> int:
    setup = LoopSetup.load(args.scenario, plant_params_path=args.plant_params,
                           estimator_params_path=args.estimator_params,
                           controller_params_path=args.controller_params)
    labels = [label for label, _ in AUTHORITY_VARIANTS]
    evaluations = evaluate_many(setup, [k for _, k in AUTHORITY_VARIANTS], workers=args.workers)
    text = authority_markdown(list(zip(labels, evaluations, strict=True)))
    stamp = datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')
    path = args.out / 'authority.md'
    path.write_text(f'# Authority experiments ({stamp}, {setup.scenario.name})\n\n{text}\n',
                    encoding='utf-8')
    print(text)
    print(f'wrote {path}')
    return 0


def run(args: argparse.Namespace) -> int:
    """Search, print the best parameters, write the parameter file and the search log."""
    if args.workers < 1 or args.budget_s <= 0:
        print('boomstab tune: error: --workers must be >= 1 and --budget-s > 0',
              file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    if args.authority:
        return _authority(args)
    setup = LoopSetup.load(args.scenario, suite=None if args.scenario else args.suite,
                           plant_params_path=args.plant_params,
                           estimator_params_path=args.estimator_params,
                           controller_params_path=args.controller_params)
    starts: dict[str, list[dict[str, float]]] = {}
    for start_path in args.start:
        try:
            previous = json.loads(start_path.read_text(encoding='utf-8'))
            for mode, knobs in previous.items():
                starts.setdefault(mode, []).append(SearchSpace.point_of(Knobs(**knobs)))
        except (OSError, ValueError, TypeError) as exc:
            print(f'boomstab tune: error: --start {start_path}: {exc}', file=sys.stderr)
            return 2
    base = setup.shipped_knobs('off')
    results: dict[str, SearchResult] = {}
    order = list(MODES) if args.mode == 'all' else [args.mode]
    for mode in order:
        if mode == 'fuzzy_pd' and 'pd' in results:
            starts.setdefault(mode, []).append(_around(results['pd'].best.knobs))
        space = default_search_space(mode, base=base)
        if args.quick:
            space = _quick(space)
        print(f'--- searching {mode}: {", ".join(d.name for d in space.dimensions)} on '
              f'{len(setup.cases)} case(s) (budget {args.budget_s:.0f} s, {args.workers} '
              'worker(s))', flush=True)
        results[mode] = search(setup, space, time_budget_s=args.budget_s,
                               workers=args.workers, refine_from=1 if args.quick else 2,
                               min_step_fraction=0.5 if args.quick else args.min_step_fraction,
                               starts=starts.get(mode, ()),
                               use_grid=not (args.refine_only and mode in starts),
                               log=lambda line: print(line, flush=True))
    stamp = datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')
    flags = ''.join(f' {flag}' for flag, on in (('--quick', args.quick),
                                                ('--refine-only', args.refine_only)) if on)
    start = ''.join(f' --start {path}' for path in args.start)
    where = args.scenario.name if args.scenario else f'the {args.suite} suite'
    provenance = [f'{stamp}: boomstab tune --mode {args.mode} --budget-s {args.budget_s:g}'
                  f'{flags}{start} on {where} ({", ".join(c.name for c in setup.cases)})',
                  f'plant parameters: {args.plant_params or "shipped plant_node.yaml"}',
                  *(f'{mode}: {len(r.history)} candidates, {r.elapsed_s:.0f} s, best cost '
                    f'{r.best.cost:.2f}' for mode, r in results.items())]
    best = {mode: r.best for mode, r in results.items()}
    try:
        controller_text = render_controller_file(best, provenance=provenance,
                                                 base=setup.controller_params)
    except ValueError as exc:
        print(f'boomstab tune: error: {exc}', file=sys.stderr)
        return 1
    controller_path = args.out / 'controller_node.yaml'
    controller_path.write_text(controller_text, encoding='utf-8')
    (args.out / 'history.jsonl').write_text(
        '\n'.join(row for r in results.values() for row in _history_rows(r)) + '\n',
        encoding='utf-8')
    (args.out / 'best.json').write_text(json.dumps(
        {mode: dataclasses.asdict(e.knobs) for mode, e in best.items()}, indent=2) + '\n',
        encoding='utf-8')
    (args.out / 'search.md').write_text(_search_markdown(results, setup), encoding='utf-8')
    if 'fuzzy_pd' in best and not args.quick:
        rows = one_gain_constant(setup, best['fuzzy_pd'], workers=args.workers)
        text = '\n'.join(f'- {label}: cost {e.cost:.2f}: `{e.row()}`' for label, e in rows)
        (args.out / 'one_gain_constant.md').write_text(
            '# fuzzy_pd: is one gain best held constant? (training suite)\n\n' + text + '\n',
            encoding='utf-8')
        print(text)
    for mode, evaluation in best.items():
        print(f'best {mode}: {evaluation.row()}')
    print(f'wrote {controller_path}\nwrote {args.out / "search.md"}')
    if args.install:
        shipped = default_params_path()
        shutil.copyfile(controller_path, shipped)
        print(f'installed {shipped}')
    return 0
