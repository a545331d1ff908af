"""``boomstab tune``: CMA-ES over every controlled mode's parameters, until it converges.

Runs :func:`boomstab_lab.search.search` (CMA-ES of the ``cma`` package; seeded, so
deterministic; the box of docs/tuning.md: gains, scheduler scales, the estimator's high-pass
corner, the gate) on the **training suite** (``boomstab_sim/config/scenarios/paper.yaml`` and
``train_*.yaml``; the evaluation suite's ``eval_*.yaml`` are never read), for ``pd``,
``pressure_feedback`` and ``fuzzy_pd`` (``--mode all``), or the fuzzy PD's ablations
(``--mode ablations``: the same gains held constant, and the two baselines), each by the same
search on the same machine (the parameter files' plant, estimator and operator mapping).
Nothing stops a search but its convergence, unless ``--max-evaluations`` caps it (a
demonstration: the result then says it did not converge). Writes:

- ``OUT/controller_node.yaml``: the parameter file (every mode; the gate is the fuzzy PD's);
- ``OUT/estimator_overlay.yaml``: the searched high-pass corner, an overlay of the estimator's
  file (``--estimator-overlay`` of the other commands);
- ``OUT/history.jsonl`` and ``OUT/search.md``: every evaluated candidate, with its cost's terms;
- ``OUT/convergence_<variant>.csv``: the best cost against evaluations, per generation;
- ``OUT/best.json``: the best knobs per variant (warm start for ``--start``; the ablation
  table of ``boomstab compare --suite evaluation --ablations``).

``--install`` also writes the controller file over the shipped
``boomstab_controller/config/controller_node.yaml``, and refuses to unless every searched mode
converged. Run it under ``nice``.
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
    Knobs,
    LoopSetup,
    authority_markdown,
    evaluate_many,
)
from boomstab_lab.objective import PAPER_REDUCTIONS
from boomstab_lab.search import (
    VARIANT_MODES,
    VARIANTS,
    SearchResult,
    SearchSpace,
    convergence_csv,
    default_search_space,
    render_controller_file,
    search,
)
from boomstab_sim.core.paper import EVENT_NAMES

NAME = 'tune'
HELP = ('CMA-ES over the parameters of fuzzy_pd, pd and pressure_feedback (or the ablations) on '
        'the training suite until it converges; write the parameter file and the convergence')

#: Search order of ``--mode all`` (every correcting mode, the fuzzy PD last), and the variants
#: of ``--mode ablations``.
MODES = tuple(sorted(CORRECTING_MODES, key=lambda mode: mode == 'fuzzy_pd'))
ABLATIONS = ('fuzzy_pd', 'fuzzy_kp_constant', 'fuzzy_kd_constant', 'fuzzy_both_constant', 'pd',
             'pressure_feedback')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab tune``."""
    parser.add_argument('--mode', choices=('all', 'ablations', *VARIANTS), default='all',
                        help='all = pd, pressure_feedback, then fuzzy_pd (default); ablations = '
                             'the fuzzy PD, its gains held constant, and the two baselines')
    parser.add_argument('--suite', choices=('training',), default='training',
                        help='the shipped suite scored (only training: evaluation is never '
                             'tuned on)')
    parser.add_argument('--scenario', type=Path, default=None,
                        help='score this one scenario instead of the training suite')
    add_parameter_file_options(parser, 'plant', 'estimator')
    parser.add_argument('--controller-params', type=Path, default=None,
                        help='controller file for the values not searched (default: shipped)')
    parser.add_argument('--workers', type=int, default=1,
                        help='processes evaluating a generation in parallel (default 1)')
    parser.add_argument('--max-evaluations', type=int, default=None,
                        help='stop each search after this many evaluations (a demonstration: '
                             'the result is then reported as not converged); default: none')
    parser.add_argument('--popsize', type=int, default=None,
                        help="candidates per generation (default: cma's 4 + 3 ln n)")
    parser.add_argument('--seed', type=int, default=19, help="cma's random seed (default 19)")
    parser.add_argument('--start', type=Path, action='append', default=[],
                        help="a previous run's OUT/best.json: its best points are where the "
                             'search starts (warm start); repeatable')
    parser.add_argument('--out', type=Path, default=Path('out/tune'), help='output folder')
    parser.add_argument('--authority', action='store_true',
                        help='run only the authority experiments (lab.experiments.'
                             'AUTHORITY_VARIANTS) on the paper scenario; write OUT/authority.md')
    parser.add_argument('--install', action='store_true',
                        help='also write the controller file over the shipped '
                             'boomstab_controller/config/controller_node.yaml (only if every '
                             'search converged)')


def _search_markdown(results: dict[str, SearchResult], setup: LoopSetup) -> str:
    cases = ', '.join(case.name for case in setup.cases)
    lines = ['# boomstab tune: every evaluated candidate', '',
             f'Cases scored (mean cost): {cases}. Columns: reductions (%) against `off` on the '
             'paper case at the 2 / 5 / 10 / 12 s events (paper: overshoot '
             + ' / '.join(f'{PAPER_REDUCTIONS[n][0]:.1f}' for n in EVENT_NAMES)
             + ', settling ' + ' / '.join(f'{PAPER_REDUCTIONS[n][1]:.1f}' for n in EVENT_NAMES)
             + '), final shift, never-worse violations over all cases, cost (lower is better, '
             'boomstab_lab/boomstab_lab/objective.py).', '']
    for variant, result in results.items():
        state = ('converged' if result.converged else '**not converged**')
        lines += [f'## {variant}: {len(result.history)} candidates in {result.elapsed_s:.0f} s, '
                  f'{state} ({", ".join(result.stop_reasons)})', '',
                  f'best: `{result.best.row()}`', '', f'cost terms: {result.best.terms_text()}',
                  '', 'Convergence (generation: evaluations, best cost so far):', '', '```']
        lines += [f'{p.generation:3d}: {p.evaluations:4d}  {p.best_cost:9.3f}'
                  for p in result.convergence]
        lines += ['```', '', 'Every candidate:', '', '```']
        lines += [e.row() for e in result.history]
        lines += ['```', '']
    return '\n'.join(lines)


def _history_rows(result: SearchResult) -> list[str]:
    return [json.dumps({
        'variant': result.variant, 'mode': result.mode, 'knobs': dataclasses.asdict(e.knobs),
        'cost': e.cost, 'terms': e.terms,
        'reductions': {n: list(v) for n, v in e.reductions().items()},
        'final_shift_m': e.final_shift_m(),
        'never_worse_violations': e.never_worse_violations(),
        'saturated_fraction': e.summary.get('saturated_fraction', 0.0)})
        for e in result.history]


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


def _starts(paths: list[Path]) -> dict[str, list[dict[str, float]]]:
    """{variant: [point]} from previous OUT/best.json files (raises ValueError, OSError)."""
    starts: dict[str, list[dict[str, float]]] = {}
    for start_path in paths:
        previous = json.loads(start_path.read_text(encoding='utf-8'))
        for variant, knobs in previous.items():
            starts.setdefault(variant, []).append(SearchSpace.point_of(Knobs(**knobs)))
    return starts


def _write_overlay(path: Path, knobs: Knobs, provenance: list[str]) -> None:
    corner = knobs.highpass_cutoff_rad_s
    lines = ['# Estimator overlay written by `boomstab tune` (apply on top of the shipped '
             'estimator_node.yaml):', *(f'#   {line}' for line in provenance),
             '/**/estimator_node:', '  ros__parameters:']
    if corner is not None:
        lines.append(f'    highpass_cutoff_rad_s: {corner:.6g}  # rad/s ; high-pass on x_error. '
                     'Source: boomstab tune (the fuzzy PD\'s search)')
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')


def run(args: argparse.Namespace) -> int:
    """Search, print the best parameters and convergence, write the files."""
    if args.workers < 1 or (args.max_evaluations is not None and args.max_evaluations < 1):
        print('boomstab tune: error: --workers and --max-evaluations must be >= 1',
              file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    if args.authority:
        return _authority(args)
    setup = LoopSetup.load(args.scenario, suite=None if args.scenario else args.suite,
                           plant_params_path=args.plant_params,
                           estimator_params_path=args.estimator_params,
                           controller_params_path=args.controller_params)
    try:
        starts = _starts(args.start)
    except (OSError, ValueError, TypeError) as exc:
        print(f'boomstab tune: error: --start: {exc}', file=sys.stderr)
        return 2
    order = {'all': list(MODES), 'ablations': list(ABLATIONS)}.get(args.mode, [args.mode])
    results: dict[str, SearchResult] = {}
    for variant in order:
        space = default_search_space(
            variant, base=setup.shipped_knobs(VARIANT_MODES[variant]),
            highpass_start_rad_s=setup.estimator_params.highpass_cutoff_rad_s)
        print(f'--- searching {variant} ({VARIANTS[variant]}): '
              f'{", ".join(d.name for d in space.dimensions)} on {len(setup.cases)} case(s), '
              f'{args.workers} worker(s), '
              + (f'at most {args.max_evaluations} evaluations' if args.max_evaluations
                 else 'until converged'), flush=True)
        results[variant] = search(setup, space, workers=args.workers,
                                  max_evaluations=args.max_evaluations, popsize=args.popsize,
                                  seed=args.seed, starts=starts.get(variant, ()),
                                  log=lambda line: print(line, flush=True))
        result = results[variant]
        (args.out / f'convergence_{variant}.csv').write_text(convergence_csv(result),
                                                             encoding='utf-8')
        print(f'{variant}: {"converged" if result.converged else "NOT converged"} '
              f'({", ".join(result.stop_reasons)}) after {len(result.history)} evaluations; '
              f'best cost {result.best.cost:.3f}; terms: {result.best.terms_text()}',
              flush=True)
    stamp = datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')
    cap = f' --max-evaluations {args.max_evaluations}' if args.max_evaluations else ''
    start = ''.join(f' --start {path}' for path in args.start)
    where = args.scenario.name if args.scenario else f'the {args.suite} suite'
    provenance = [f'{stamp}: boomstab tune --mode {args.mode}{cap} --seed {args.seed}{start} '
                  f'on {where} ({", ".join(c.name for c in setup.cases)})',
                  f'plant parameters: {args.plant_params or "shipped plant_node.yaml"}',
                  *(f'{variant}: {len(r.history)} evaluations, {r.elapsed_s:.0f} s, best cost '
                    f'{r.best.cost:.2f}, {"converged" if r.converged else "NOT converged"} '
                    f'({", ".join(r.stop_reasons)})' for variant, r in results.items())]
    best = {variant: r.best for variant, r in results.items()}
    shipped = {mode: best[mode] for mode in MODES if mode in best}
    try:
        controller_text = render_controller_file(shipped, provenance=provenance,
                                                 base=setup.controller_params)
    except ValueError as exc:
        print(f'boomstab tune: error: {exc}', file=sys.stderr)
        return 1
    controller_path = args.out / 'controller_node.yaml'
    controller_path.write_text(controller_text, encoding='utf-8')
    if 'fuzzy_pd' in best:
        _write_overlay(args.out / 'estimator_overlay.yaml', best['fuzzy_pd'].knobs, provenance)
    (args.out / 'history.jsonl').write_text(
        '\n'.join(row for r in results.values() for row in _history_rows(r)) + '\n',
        encoding='utf-8')
    (args.out / 'best.json').write_text(json.dumps(
        {variant: dataclasses.asdict(e.knobs) for variant, e in best.items()}, indent=2) + '\n',
        encoding='utf-8')
    (args.out / 'search.md').write_text(_search_markdown(results, setup), encoding='utf-8')
    for variant, evaluation in best.items():
        print(f'best {variant}: {evaluation.row()}')
        print(f'  cost terms: {evaluation.terms_text()}')
    print(f'wrote {controller_path}\nwrote {args.out / "search.md"}')
    if args.install:
        unconverged = [v for v, r in results.items() if not r.converged]
        if unconverged:
            print('boomstab tune: not installed: the search of '
                  f'{", ".join(unconverged)} did not converge', file=sys.stderr)
            return 1
        shipped_path = default_params_path()
        shutil.copyfile(controller_path, shipped_path)
        print(f'installed {shipped_path}')
    return 0
