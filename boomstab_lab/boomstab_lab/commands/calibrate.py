"""``boomstab calibrate``: refit the plant to the seed's Tables 5-6 (no control) and report."""

from __future__ import annotations

import argparse
import dataclasses
import re
import time
from pathlib import Path

from boomstab_middleware.paramfile import ConfigError
from boomstab_sim.core.calibration import (
    CalibrationResult,
    FitParameter,
    calibrate,
    default_fit_parameters,
    evaluate,
    residual_table,
    short_summary,
)
from boomstab_sim.core.params import PlantParams, default_plant_param_path, load_plant_params

NAME = 'calibrate'
HELP = 'refit the plant parameters to Tables 5-6 from a starting point, print residuals'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab calibrate``."""
    parser.add_argument('--start', default=None,
                        help="starting parameter file, or 'defaults' for the reasoned "
                             'starting point in PlantParams (default: the shipped '
                             'plant_node.yaml)')
    parser.add_argument('--method', choices=('cma', 'nelder-mead', 'differential-evolution'),
                        default='cma', help='optimiser (bounded, log-scaled; default CMA-ES)')
    parser.add_argument('--time-limit', type=float, default=600.0,
                        help='wall-clock budget in seconds (default 600)')
    parser.add_argument('--fit', default=None,
                        help='comma-separated parameter names to fit (default: the 14 the '
                             'seed leaves open); NAME:LOW:HIGH overrides the bounds')
    parser.add_argument('--seed', type=int, default=0,
                        help='seed of CMA-ES and differential evolution')
    parser.add_argument('--out', type=Path, default=None,
                        help='write the fitted parameter file here (comments kept)')
    parser.add_argument('--evaluate-only', action='store_true',
                        help='only print the starting point\'s residuals')


def _parse_fit(text: str | None) -> tuple[FitParameter, ...]:
    defaults = {p.name: p for p in default_fit_parameters()}
    if text is None:
        return tuple(defaults.values())
    names = {f.name for f in dataclasses.fields(PlantParams)}
    out = []
    for item in text.split(','):
        parts = item.strip().split(':')
        name = parts[0]
        if name not in names:
            raise ConfigError(None, name, '--fit: not a PlantParams field')
        if len(parts) == 3:
            try:
                out.append(FitParameter(name=name, low=float(parts[1]), high=float(parts[2])))
            except ValueError as exc:
                raise ConfigError(None, name, f'--fit: bad bounds ({exc})') from exc
        elif name in defaults:
            out.append(defaults[name])
        else:
            raise ConfigError(None, name, '--fit: no default bounds, give NAME:LOW:HIGH')
    return tuple(out)


def format_double(value: float) -> str:
    """A float literal that YAML and rcl read as a double (never as an integer)."""
    text = f'{value:.6g}'
    if not any(mark in text for mark in ('.', 'e', 'n', 'i')):
        text += '.0'
    return text


def write_param_file(source: Path, target: Path, params: PlantParams,
                     names: list[str]) -> None:
    """Copy ``source`` to ``target`` with the values of ``names`` replaced (comments kept)."""
    text = source.read_text(encoding='utf-8')
    for name in names:
        value = getattr(params, name)
        pattern = re.compile(rf'^(\s+{re.escape(name)}:\s*)([^#\n]+?)(\s*#.*)?$', re.MULTILINE)

        def replacement(match: re.Match[str], number: float = value) -> str:
            return f'{match.group(1)}{format_double(number)}{match.group(3) or ""}'

        text, count = pattern.subn(replacement, text)
        if count == 0:
            text = text.rstrip('\n') + f'\n    {name}: {format_double(value)}  # calibration\n'
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text, encoding='utf-8')


def run(args: argparse.Namespace) -> int:
    """Evaluate the start, refit within the time box, print residuals, optionally save."""
    if args.start == 'defaults':
        start_path = default_plant_param_path()  # its comments are kept in --out
        start = PlantParams()
        print('starting point: the PlantParams defaults (reasoned values)')
    else:
        start_path = Path(args.start) if args.start is not None else default_plant_param_path()
        start = load_plant_params(start_path)
        print(f'starting point: {start_path}')
    fit = _parse_fit(args.fit)
    names = [p.name for p in fit] + ['static_friction_n']
    result = evaluate(start)
    print(residual_table(result))
    print(f'cost {result.cost():.4f}')
    if args.evaluate_only:
        return 0
    began = time.monotonic()

    def progress(cost: float, params: PlantParams, step: CalibrationResult) -> None:
        print(f'  [{time.monotonic() - began:6.0f} s] cost {cost:.4f}: {short_summary(step)}',
              flush=True)
        if args.out is not None:  # keep the best point so far on disk
            write_param_file(start_path, args.out, params, names)

    convergence: list[tuple[int, float]] = []
    fitted, result = calibrate(start, fit=fit, method=args.method,
                               time_limit_s=args.time_limit, seed=args.seed, progress=progress,
                               convergence=convergence)
    print('convergence (evaluations: best cost): '
          + ', '.join(f'{n}: {cost:.4f}' for n, cost in convergence))
    print('fitted parameters:')
    for p in fit:
        print(f'  {p.name:34s} {getattr(start, p.name):12.5g} -> {getattr(fitted, p.name):12.5g}')
    print(residual_table(result))
    print(f'cost {result.cost():.4f}')
    if args.out is not None:
        write_param_file(start_path, args.out, fitted, names)
        print(f'wrote {args.out}')
    return 0
