"""``boomstab poles``: dominant poles of the linearised system, without and with control."""

from __future__ import annotations

import argparse
from pathlib import Path

from boomstab_controller.core.params import CORRECTING_MODES
from boomstab_lab.commands.options import add_parameter_file_options
from boomstab_sim.core.calibration import OPERATING_POINT_S, run_open_loop
from boomstab_sim.core.linearize import dominant_pole_pair, linearize, pole_table
from boomstab_sim.core.paper import PAPER_TABLE5
from boomstab_sim.core.params import load_plant_params, pack_params
from boomstab_sim.core.scenario import load_scenario, paper_scenario_path

NAME = 'poles'
HELP = 'dominant poles and damping of the linearised plant at +100 % extension (Table 5)'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab poles``."""
    parser.add_argument('--scenario', type=Path, default=None,
                        help='scenario YAML (mass_scale and plant_overrides are used; '
                             'default: the paper profile)')
    add_parameter_file_options(parser, 'plant')
    parser.add_argument('--all', action='store_true', help='list every pole')
    parser.add_argument('--controller',
                        choices=('all', 'none', *CORRECTING_MODES),
                        default='all',
                        help="also the closed loop (plant + estimator + this controller, fuzzy "
                             "gains frozen at the operating point) beside 'off', as Table 5's "
                             "two columns; 'all' (default): every controller mode; 'none': the "
                             'plant alone')

def run(args: argparse.Namespace) -> int:
    """Print Table 5's layout: dominant pair, damping, paper's values."""
    scenario = load_scenario(args.scenario if args.scenario is not None
                             else paper_scenario_path())
    params = scenario.plant_params(load_plant_params(args.plant_params))
    steady = type(scenario)(name=f'{scenario.name}_extension', duration_s=OPERATING_POINT_S,
                            command=(type(scenario.command[0])(t=0.0, u=0.0),
                                     type(scenario.command[0])(t=2.0, u=1.0)),
                            mass_scale=scenario.mass_scale)
    _, states, _ = run_open_loop(params, steady)
    lin = linearize(states[-1], 1.0, pack_params(params, mass_scale=scenario.mass_scale))
    pair = dominant_pole_pair(lin, spool_wn_rad_s=params.spool_wn_rad_s)
    paper_pole = PAPER_TABLE5['no_control']
    paper_wn = abs(complex(*paper_pole))
    print(f'Table 5: dominant poles, U_cmd = +100 % (1.5 s into extension), output velocity '
          f'({scenario.name}, mass x{scenario.mass_scale:g})')
    print(f'{"":14s} {"pole":>22s} {"wn rad/s":>9s} {"damping":>8s}')
    print(f'{"model":14s} {pair.real:9.2f} +-{pair.imag:8.2f}i {pair.wn_rad_s:9.1f} '
          f'{pair.zeta:8.4f}')
    print(f'{"paper":14s} {paper_pole[0]:9.2f} +-{paper_pole[1]:8.2f}i {paper_wn:9.1f} '
          f'{-paper_pole[0] / paper_wn:8.4f}')
    if args.all:
        print('all poles:')
        for pole, wn, zeta in pole_table(lin):
            if wn < 1e-6:  # position, and CBV pilots inside their hysteresis band
                print(f'  {pole.real:12.2f} {pole.imag:+12.2f}i  (integrator)')
                continue
            print(f'  {pole.real:12.2f} {pole.imag:+12.2f}i  wn {wn:10.1f}  zeta {zeta:7.4f}')
    if args.controller != 'none':
        from boomstab_lab.compare import CONTROLLED  # noqa: PLC0415 - needs all cores
        from boomstab_lab.experiments import LoopSetup  # noqa: PLC0415 - loaded when this command runs, not for every boomstab call
        from boomstab_lab.poles import (  # noqa: PLC0415 - needs all cores
            pole_table_text,
            table5_poles,
        )

        setup = LoopSetup.load(args.scenario, plant_params_path=args.plant_params)
        modes = (CONTROLLED if args.controller == 'all'
                 else (args.controller,))
        poles = table5_poles(setup, modes=('off', *modes))
        for mode in modes:
            print()
            print(pole_table_text(poles['off'], poles[mode]))
    return 0
