"""``boomstab ranges``: data-driven normalisation ranges of x_error and dx_error (seed Sec. 5).

The seed takes the ranges "by operating the actuator at different input signals, actuator
positions, and under maximum load conditions". This command does that on the uncontrolled
plant (valve command = operator command): for every command level (both signs), start position
and mass scale it runs rest -> step -> stop, feeds the measured work-port pressures to the
estimator, and takes the extremes of the high-passed x_error and of dx_error over all runs
(times a margin). It writes them as an ``estimator_node`` parameter file that overlays the
shipped one; ``--into FILE`` instead rewrites the four range keys of a full estimator file in
place (how the shipped ``estimator_node.yaml`` gets them).

With ``--bags BAG...`` the runs are recordings of the machine instead of simulations (the
seed's way: the rig operated at different commands, positions and loads): each bag's work-port
pressures and commands (topics mapped as for ``boomstab replay``) go through the estimator.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import logging
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from boomstab_estimator.core import Estimator, EstimatorParams, load_estimator_params
from boomstab_estimator.core.param_text import rewrite_parameters
from boomstab_estimator.core.ranges import (
    NormalisationRanges,
    ranges_from_signals,
    render_ranges_file,
)
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.commands.options import add_parameter_file_options
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.scenario import CommandStep, Scenario

NAME = 'ranges'
HELP = ('run the uncontrolled plant over command levels, start positions and loads; write '
        'the x_error / dx_error normalisation ranges as an estimator parameter file')

_LOG = logging.getLogger(__name__)

REST_BEFORE_S = 0.5  # s, at rest before the step (reasoning: pressures settled)
REST_AFTER_S = 1.5  # s, after the stop: Table 6 settles within 0.73 s (seed)
STROKE_MARGIN_M = 0.01  # m, keep 10 mm off the end stops (reasoning)


def _floats(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(item) for item in text.split(',') if item.strip())
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f'expected comma-separated numbers, got {text!r}') \
            from exc
    if not values:
        raise argparse.ArgumentTypeError('expected at least one number')
    return values


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab ranges``."""
    target = parser.add_mutually_exclusive_group(required=True)
    target.add_argument('--out', type=Path, help='overlay parameter file to write')
    target.add_argument('--into', type=Path,
                        help='full estimator parameter file whose four range keys are rewritten')
    parser.add_argument('--bags', type=Path, nargs='+', default=None, metavar='BAG',
                        help='recordings to take the ranges from instead of simulations')
    parser.add_argument('--topics', type=Path, default=None,
                        help='YAML topic map for --bags (as for boomstab replay)')
    parser.add_argument('--levels', type=_floats, default=(0.25, 0.5, 0.75, 1.0),
                        help='command levels, fractions; each is run both ways '
                             '(default 0.25,0.5,0.75,1)')
    parser.add_argument('--positions', type=_floats, default=(0.1, 0.5, 0.9),
                        help='start positions as fractions of the stroke (default 0.1,0.5,0.9)')
    parser.add_argument('--mass-scales', type=_floats, default=(0.5, 1.0, 1.5),
                        help='load scales; the last is the maximum load (default 0.5,1,1.5)')
    parser.add_argument('--hold', type=float, default=2.0,
                        help='longest time a command is held (s, default 2); shorter where the '
                             'stroke would run out')
    parser.add_argument('--margin', type=float, default=1.1,
                        help='factor on the extremes (default 1.1)')
    add_parameter_file_options(parser, 'plant', 'estimator')


def grid_scenarios(*, levels: Sequence[float], positions: Sequence[float],
                   mass_scales: Sequence[float], hold_s: float,
                   estimator_params: EstimatorParams) -> list[tuple[Scenario, float]]:
    """(scenario, start position in m) for every run of the grid.

    The hold time is cut where the stroke would run out, using the estimator's own idea of the
    speed (Q_max u / A), so the runs never reach an end stop.

    Raises:
        ValueError: A level outside (0, 1], a position fraction outside [0, 1] or hold <= 0.
    """
    if hold_s <= 0:
        raise ValueError(f'hold: must be > 0, got {hold_s!r}')
    stroke = estimator_params.stroke_m
    runs: list[tuple[Scenario, float]] = []
    for mass_scale in mass_scales:
        for fraction in positions:
            if not 0.0 <= fraction <= 1.0:
                raise ValueError(f'positions: {fraction!r} is not a fraction of the stroke')
            x0 = min(max(fraction * stroke, STROKE_MARGIN_M), stroke - STROKE_MARGIN_M)
            for level in levels:
                if not 0.0 < level <= 1.0:
                    raise ValueError(f'levels: {level!r} must lie in (0, 1]')
                for sign in (1.0, -1.0):
                    area = (estimator_params.piston_area_m2 if sign > 0
                            else estimator_params.rod_side_area_m2)
                    speed = estimator_params.valve_max_flow_m3s * level / area
                    room = (stroke - STROKE_MARGIN_M - x0) if sign > 0 else (x0 - STROKE_MARGIN_M)
                    hold = min(hold_s, room / speed)
                    if hold < 0.05:  # s, too little stroke left for a meaningful run
                        continue
                    name = f'ranges_u{sign * level:+.2f}_x{x0 * 1e3:.0f}mm_m{mass_scale:g}'
                    command = (CommandStep(t=0.0, u=0.0),
                               CommandStep(t=REST_BEFORE_S, u=sign * level),
                               CommandStep(t=REST_BEFORE_S + hold, u=0.0))
                    runs.append((Scenario(name=name, duration_s=REST_BEFORE_S + hold
                                          + REST_AFTER_S, command=command,
                                          mass_scale=mass_scale), x0))
    return runs


def run_grid(runs: Sequence[tuple[Scenario, float]], *, plant_params: PlantParams,
             estimator_params: EstimatorParams) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Run every scenario uncontrolled; return the x_error and dx_error arrays per run."""
    x_errors: list[np.ndarray] = []
    dx_errors: list[np.ndarray] = []
    for index, (scenario, x0) in enumerate(runs):
        plant = dataclasses.replace(plant_params, initial_position_m=x0)
        estimator = Estimator(dataclasses.replace(estimator_params, initial_position_m=x0))
        record = run_closed_loop(scenario, plant_params=plant, estimator=estimator)
        x_errors.append(record.estimator['x_error'])
        dx_errors.append(record.estimator['dx_error'])
        _LOG.info('%d/%d %s: |x_error| <= %.3g m, |dx_error| <= %.3g m/s', index + 1,
                  len(runs), scenario.name, float(np.max(np.abs(x_errors[-1]))),
                  float(np.max(np.abs(dx_errors[-1]))))
    return x_errors, dx_errors


def bag_signals(bags: Sequence[Path], *, topic_map: Any,
                estimator_params: EstimatorParams) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """x_error and dx_error of the estimator over each bag's work-port pressures and commands.

    Raises:
        BagInputError: A bag without the pressures or a command (names the topic).
    """
    from boomstab_bringup.commands.identify import read_bag_signals  # noqa: PLC0415 - loaded when this command runs, not for every boomstab call

    x_errors: list[np.ndarray] = []
    dx_errors: list[np.ndarray] = []
    for bag in bags:
        columns = read_bag_signals(bag, topic_map, need_truth=False)
        if not isinstance(columns, dict):  # need_truth=False always gives a dict
            raise TypeError('read_bag_signals returned no dict')
        estimator = Estimator(estimator_params)
        x_error = np.empty(len(columns['t']))
        dx_error = np.empty(len(columns['t']))
        for k, row in enumerate(zip(columns['t'].tolist(), columns['p_work_extend'].tolist(),
                                    columns['p_work_retract'].tolist(),
                                    columns['u_operator'].tolist(),
                                    columns['u_valve'].tolist(), strict=True)):
            estimate = estimator.update(*row)
            x_error[k], dx_error[k] = estimate.x_error, estimate.dx_error
        x_errors.append(x_error)
        dx_errors.append(dx_error)
        _LOG.info('%s: |x_error| <= %.3g m, |dx_error| <= %.3g m/s', bag,
                  float(np.max(np.abs(x_error))), float(np.max(np.abs(dx_error))))
    return x_errors, dx_errors


def _write(args: argparse.Namespace, ranges: NormalisationRanges,
           provenance: list[str]) -> Path:
    if args.into is not None:
        values = {
            'x_error_min_m': (ranges.x_error_min_m,
                              'm, min of x_error x margin (boomstab ranges)'),
            'x_error_max_m': (ranges.x_error_max_m,
                              'm, max of x_error x margin (boomstab ranges)'),
            'dx_error_min_m_s': (ranges.dx_error_min_m_s,
                                 'm/s, min of dx_error x margin (boomstab ranges)'),
            'dx_error_max_m_s': (ranges.dx_error_max_m_s,
                                 'm/s, max of dx_error x margin (boomstab ranges)'),
        }
        path = Path(args.into)
        text = path.read_text(encoding='utf-8')
        lines = text.splitlines()
        marker = '# --- normalisation ranges'
        kept = [line for line in lines if not line.startswith(marker)]
        text = rewrite_parameters('\n'.join(kept) + '\n', values)
        text += ''.join(f'{marker}: {line}\n' for line in provenance)
        path.write_text(text, encoding='utf-8')
        load_estimator_params(path)  # still a valid estimator file
        return path
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(render_ranges_file(ranges, provenance=provenance), encoding='utf-8')
    return out


def run(args: argparse.Namespace) -> int:
    """Run the grid (or replay the bags) and write the ranges."""
    estimator_params = load_estimator_params(args.estimator_params or args.into)
    stamp = datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')
    if args.bags:
        from boomstab_bringup.commands.identify import BagInputError  # noqa: PLC0415 - loaded when this command runs, not for every boomstab call
        from boomstab_bringup.replay import load_topic_map  # noqa: PLC0415 - loaded when this command runs, not for every boomstab call

        try:
            x_errors, dx_errors = bag_signals(args.bags, topic_map=load_topic_map(args.topics),
                                              estimator_params=estimator_params)
        except BagInputError as exc:
            print(f'boomstab ranges: error: {exc}', file=sys.stderr)
            return 2
        ranges = ranges_from_signals(x_errors, dx_errors, margin=args.margin)
        provenance = [f'Written by `boomstab ranges --bags` on {stamp} from {len(args.bags)} '
                      f'bags: {", ".join(str(b) for b in args.bags)}; margin {args.margin:g}; '
                      f'estimator: {args.estimator_params or args.into or "shipped"}.']
        path = _write(args, ranges, provenance)
        print(f'x_error  [{ranges.x_error_min_m:.4g}, {ranges.x_error_max_m:.4g}] m')
        print(f'dx_error [{ranges.dx_error_min_m_s:.4g}, {ranges.dx_error_max_m_s:.4g}] m/s')
        print(f'wrote {path}')
        return 0
    plant_params = load_plant_params(args.plant_params)
    try:
        runs = grid_scenarios(levels=args.levels, positions=args.positions,
                              mass_scales=args.mass_scales, hold_s=args.hold,
                              estimator_params=estimator_params)
    except ValueError as exc:
        print(f'boomstab ranges: error: {exc}', file=sys.stderr)
        return 2
    if not runs:
        print('boomstab ranges: error: the grid has no run (no stroke left anywhere)',
              file=sys.stderr)
        return 2
    x_errors, dx_errors = run_grid(runs, plant_params=plant_params,
                                   estimator_params=estimator_params)
    ranges = ranges_from_signals(x_errors, dx_errors, margin=args.margin)
    provenance = [
        f'Written by `boomstab ranges` on {stamp}: {len(runs)} uncontrolled runs.',
        f'levels +-{", ".join(f"{v:g}" for v in args.levels)}; start positions '
        f'{", ".join(f"{v:g}" for v in args.positions)} x stroke; mass scales '
        f'{", ".join(f"{v:g}" for v in args.mass_scales)} (last = maximum load); '
        f'hold <= {args.hold:g} s; margin {args.margin:g}.',
        f'plant: {args.plant_params or "shipped plant_node.yaml"}; estimator: '
        f'{args.estimator_params or args.into or "shipped estimator_node.yaml"}.',
    ]
    out = _write(args, ranges, provenance)
    print(f'x_error  [{ranges.x_error_min_m:.4g}, {ranges.x_error_max_m:.4g}] m')
    print(f'dx_error [{ranges.dx_error_min_m_s:.4g}, {ranges.dx_error_max_m_s:.4g}] m/s')
    print(f'wrote {out}')
    return 0
