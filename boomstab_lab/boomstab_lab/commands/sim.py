"""``boomstab sim``: run one scenario in this process; metrics.json, a bag and PNG plots.

``DIR/bag`` is a rosbag2 MCAP bag with the topics the bringup records (work-port pressures,
commands, truth, the estimate, and the controller state when a controller runs), written by
:func:`boomstab_bringup.recording.loopbag.write_run_bag`. The estimator runs in every mode
(with ``off`` it only observes, as the estimator node does in the bringup), so ``metrics.json``
always holds its ``estimator`` block (accuracy against the plant's truth).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import shutil
import sys
from pathlib import Path
from typing import Any

from boomstab_controller.core.params import CONTROLLER_MODES
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.commands.options import add_parameter_file_options, add_scenario_option
from boomstab_lab.plots import plot_run
from boomstab_sim.core.paper import EVENT_TIMES_S, EVENT_TITLES, PAPER_TABLE6
from boomstab_sim.core.params import NoiseParams, load_plant_params
from boomstab_sim.core.run_record import summary_metrics, write_metrics
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

NAME = 'sim'
HELP = 'run a scenario in one process (no middleware); write metrics.json and plots'



def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab sim``."""
    add_scenario_option(parser)
    parser.add_argument('--controller', choices=CONTROLLER_MODES, default='off',
                        help="'off' = valve command is the operator command; the others "
                             "need boomstab_controller and boomstab_estimator")
    parser.add_argument('--out', type=Path, default=Path('out/sim'), help='output folder')
    add_parameter_file_options(parser, 'plant', 'estimator')
    parser.add_argument('--noise-std-bar', type=float, default=None,
                        help='white work-port transducer noise, std in bar (default: the '
                             "scenario's own noise, if any)")
    parser.add_argument('--seed', type=int, default=None,
                        help="seed of the transducer noise (default: the scenario's)")
    parser.add_argument('--no-estimator', action='store_true',
                        help="with --controller off: don't run the observing estimator")
    parser.add_argument('--no-bag', action='store_true', help='skip DIR/bag')
    parser.add_argument('--no-plots', action='store_true', help='skip the PNG plots')


def build_controller(mode: str, estimator_params_path: Path | None = None) -> tuple[Any, Any]:
    """Estimator and controller cores from the shipped files, the controller in ``mode``.

    The machine is the parameter files' (nothing is resized): the same one the nodes run.

    Raises:
        RuntimeError: The estimator or controller package (or its API) is missing.
    """
    try:
        estimator_core = importlib.import_module('boomstab_estimator.core')
        controller_core = importlib.import_module('boomstab_controller.core')
        estimator_params = estimator_core.load_estimator_params(estimator_params_path)
        controller_params = controller_core.load_controller_params()
        controller_params = dataclasses.replace(controller_params, mode=mode)
    except (ImportError, AttributeError) as exc:
        raise RuntimeError(
            f"--controller {mode} needs the boomstab_estimator and boomstab_controller cores "
            f'(Estimator, Controller, load_*_params), which are not available here: {exc}'
        ) from exc
    return (estimator_core.Estimator(estimator_params),
            controller_core.Controller(controller_params))


def observing_estimator(path: Path | None) -> Any:
    """The estimator core observing an uncontrolled run (``--controller off``), or None."""
    try:
        estimator_core = importlib.import_module('boomstab_estimator.core')
    except ImportError:
        return None
    return estimator_core.Estimator(estimator_core.load_estimator_params(path))


def table6_text(metrics: dict[str, Any]) -> str:
    """Table 6's layout: one row per command event, the paper's numbers beside the model's.

    The paper's numbers appear on the rows that are the paper's own events (same name at the
    same time as in Figure 14); other scenarios get the model's numbers only.
    """
    rows_key = 'proposed' if metrics['controller'] != 'off' else 'no_control'
    paper = {name: (overshoot, settling)
             for name, overshoot, settling in PAPER_TABLE6[rows_key]}
    rows = '"Proposed Control"' if metrics['controller'] != 'off' else '"No Control"'
    lines = [f'Table 6 ({metrics["scenario"]}, controller {metrics["controller"]}): '
             f'P1 overshoot and 5 % settling time; paper = its {rows} rows',
             f'{"condition":34s} {"overshoot %":>12s} {"paper":>7s} {"settling s":>11s} '
             f'{"paper":>7s}']
    for event in metrics['events']:
        name, t_s = event['name'], event['t_s']
        label, paper_time = EVENT_TITLES.get(name, name), EVENT_TIMES_S.get(name)
        paper_os = paper_st = ''
        if paper_time is not None and abs(t_s - paper_time) < 1e-9 and name in paper:
            paper_os, paper_st = (f'{value:.2f}' if index else f'{value:.1f}'
                                  for index, value in enumerate(paper[name]))
        lines.append(f'{label + " (" + format(t_s, "g") + " s)":34s} '
                     f'{event["overshoot_pct"]:12.1f} {paper_os:>7s} '
                     f'{event["settling_time_s"]:11.2f} {paper_st:>7s}')
    lines.append(f'final position {1e3 * metrics["final_position_m"]:.1f} mm, '
                 f'max |valve command| {metrics["max_abs_valve_command"]:.2f}')
    return '\n'.join(lines)


def run(args: argparse.Namespace) -> int:
    """Run the scenario, write DIR/metrics.json and plots, print Table 6."""
    scenario_path = args.scenario if args.scenario is not None else paper_scenario_path()
    scenario = load_scenario(scenario_path)
    plant_params = load_plant_params(args.plant_params)
    if args.noise_std_bar is not None or args.seed is not None:
        noise = scenario.noise
        if args.noise_std_bar is not None:
            if not args.noise_std_bar >= 0.0:
                print('boomstab sim: error: --noise-std-bar must be >= 0', file=sys.stderr)
                return 2
            noise = dataclasses.replace(noise or NoiseParams(),
                                        pressure_std_pa=args.noise_std_bar * 1e5)
        scenario = dataclasses.replace(
            scenario, noise=noise, seed=scenario.seed if args.seed is None else args.seed)
    estimator = controller = None
    if args.controller != 'off':
        try:
            estimator, controller = build_controller(args.controller, args.estimator_params)
        except RuntimeError as exc:
            print(f'boomstab sim: error: {exc}', file=sys.stderr)
            return 1
    elif not args.no_estimator:
        estimator = observing_estimator(args.estimator_params)
    record = run_closed_loop(scenario, plant_params=plant_params, estimator=estimator,
                             controller=controller)
    metrics = summary_metrics(record, controller=args.controller)
    if estimator is not None:
        from boomstab_estimator.core.accuracy import accuracy_from_run  # noqa: PLC0415 - loaded when this command runs, not for every boomstab call

        metrics['estimator'] = accuracy_from_run(record)
    path = write_metrics(args.out / 'metrics.json', metrics)
    print(table6_text(metrics))
    if metrics.get('estimator'):
        block = metrics['estimator']
        print(f'estimator: P1 RMSE {block["p_chamber_piston_rmse_pa"] / 1e5:.2f} bar, P2 RMSE '
              f'{block["p_chamber_rod_rmse_pa"] / 1e5:.2f} bar, x RMSE '
              f'{block["position_rmse_m"] * 1e3:.2f} mm, final '
              f'{block["position_final_error_m"] * 1e3:.2f} mm')
    print(f'wrote {path}')
    if not args.no_bag:
        from boomstab_bringup.recording.loopbag import write_run_bag  # noqa: PLC0415 - loaded when this command runs, not for every boomstab call

        bag = args.out / 'bag'
        if bag.exists():
            shutil.rmtree(bag)
        print(f'wrote {write_run_bag(record, bag)}')
    if not args.no_plots:
        for png in plot_run(record, args.out, label=f'controller {args.controller}'):
            print(f'wrote {png}')
    return 0
