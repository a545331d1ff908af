"""``boomstab estimator-study {accuracy,sensitivity,drift} --out DIR``: issue 11's tables.

All runs are in process (no middleware), uncontrolled (valve command = operator command), with
work-port transducer noise of 0.25 % of a 250 bar range (0.625 bar std) unless ``--noise-std-bar``
says otherwise, scored against the plant's truth with the estimator parameter file given
(default: the shipped, commissioned one):

* ``accuracy``: the targets on the paper scenario and the evaluation scenarios (half and
  quarter speed, ramp, start-stop, loads 0.5 and 1.5);
* ``sensitivity``: P1, P2 and x RMSE on the paper scenario with one estimator constant
  mismatched at a time by +-3 %, +-10 % and the machine spread;
* ``drift``: the position error along a seeded 10-minute operator-like sequence, its growth
  rate and a PNG; ``--end-stop-share`` sends that share of the moves onto an end stop (where
  the estimator re-references its position).

Each writes ``DIR/<action>.json`` and ``DIR/<action>.md`` (a markdown table).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from boomstab_estimator.core import load_estimator_params
from boomstab_lab.commands.options import add_parameter_file_options
from boomstab_lab.estimator_study import (
    TRANSDUCER_NOISE,
    accuracy_row,
    commissioning_data,
    drift_run,
    run_scenario,
    sensitivity_table,
)
from boomstab_sim.core.params import NoiseParams, load_plant_params
from boomstab_sim.core.scenario import CommandStep, Scenario, load_scenario, scenario_dir

NAME = 'estimator-study'
HELP = ('the estimator against the plant truth: accuracy over scenarios, sensitivity to each '
        'constant, position drift over a 10-minute operator sequence')

EVALUATION = ('paper', 'half_speed', 'quarter_speed', 'ramp', 'start_stop', 'mass_0p5',
              'mass_1p5')
# Mismatches of the sensitivity table: +-3 %, +-10 % for every constant, and the machine
# spread where the issue names one.
COMMON = (0.97, 1.03, 0.9, 1.1)
SPREAD = {'valve_max_flow_m3s': (0.95, 1.05), 'bulk_modulus_piston_pa': (0.85, 1.15),
          'bulk_modulus_rod_pa': (0.85, 1.15), 'bulk_modulus_line_pa': (0.85, 1.15),
          'r_trans_extend_pa_s_m3': (0.5, 2.0), 'r_trans_retract_pa_s_m3': (0.5, 2.0)}
SENSITIVITY = ('valve_max_flow_m3s', 'bulk_modulus_piston_pa', 'bulk_modulus_rod_pa',
               'bulk_modulus_line_pa', 'r_trans_extend_pa_s_m3', 'r_trans_retract_pa_s_m3',
               'r1_pa_s_m3', 'piston_dead_volume_m3', 'rod_dead_volume_m3',
               'line_volume_extend_m3', 'cbv_piston_crack_pa', 'cbv_rod_crack_pa',
               'cbv_flow_gain', 'spool_full_stroke_time_s', 'meter_out_gain_ratio',
               'initial_p_chamber_piston_abs_pa')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab estimator-study``."""
    parser.add_argument('action', choices=('accuracy', 'sensitivity', 'drift'))
    parser.add_argument('--out', type=Path, required=True, help='output folder')
    add_parameter_file_options(parser, 'estimator', 'plant')
    parser.add_argument('--noise-std-bar', type=float, default=None,
                        help='work-port noise std in bar (default 0.625: 0.25 %% of 250 bar)')
    parser.add_argument('--seed', type=int, default=5, help='noise / sequence seed (default 5)')
    parser.add_argument('--duration', type=float, default=600.0,
                        help='drift: length of the operator sequence in s (default 600)')
    parser.add_argument('--end-stop-share', type=float, default=0.0,
                        help='drift: share of the moves that go to an end stop (default 0: '
                             'targets >= 30 mm off the stops only)')


def _scenario(name: str) -> Scenario:
    if name == 'quarter_speed':
        paper = load_scenario(scenario_dir() / 'paper.yaml')
        return dataclasses.replace(paper, name='quarter_speed', command=tuple(
            CommandStep(t=step.t, u=0.25 * step.u) for step in paper.command))
    return load_scenario(scenario_dir() / f'{name}.yaml')


def _bar(value: float) -> str:
    return f'{value / 1e5:.2f}'


def _mm(value: float) -> str:
    return f'{value * 1e3:.2f}'


def accuracy(args: argparse.Namespace, noise: NoiseParams | None) -> list[str]:
    """The accuracy table over the evaluation scenarios."""
    plant = load_plant_params(args.plant_params)
    params = load_estimator_params(args.estimator_params)
    rows = []
    for name in EVALUATION:
        record = run_scenario(_scenario(name), plant, noise=noise, seed=args.seed)
        row = accuracy_row(params, commissioning_data(record, name))
        rows.append({'scenario': name, **row})
        print(f'{name}: {"all met" if row["all_met"] else "MISSED"}')
    _dump(args.out / 'accuracy.json', rows)
    lines = ['| scenario | P1 RMSE bar | P2 RMSE bar | limit (5 % of max P) bar | x RMSE mm | '
             'x final mm | targets met |', '|---|---|---|---|---|---|---|']
    for row in rows:
        met = sum(row['targets_met'].values())
        lines.append(f'| {row["scenario"]} | {_bar(row["p_chamber_piston_rmse_pa"])} | '
                     f'{_bar(row["p_chamber_rod_rmse_pa"])} | {_bar(row["pressure_limit_pa"])} | '
                     f'{_mm(row["position_rmse_m"])} | {_mm(row["position_final_error_m"])} | '
                     f'{met}/4 |')
    return lines


def sensitivity(args: argparse.Namespace, noise: NoiseParams | None) -> list[str]:
    """RMSE on the paper scenario against each constant's mismatch."""
    plant = load_plant_params(args.plant_params)
    params = load_estimator_params(args.estimator_params)
    record = run_scenario(_scenario('paper'), plant, noise=noise, seed=args.seed)
    data = commissioning_data(record, 'paper')
    factors = {name: COMMON + SPREAD.get(name, ()) for name in SENSITIVITY}
    rows = sensitivity_table(params, data, factors)
    _dump(args.out / 'sensitivity.json', rows)
    base = rows[0]
    lines = [f'Paper scenario; matched: P1 {_bar(base["p_chamber_piston_rmse_pa"])} bar, P2 '
             f'{_bar(base["p_chamber_rod_rmse_pa"])} bar, x {_mm(base["position_rmse_m"])} mm '
             f'RMSE (limits {_bar(base["pressure_limit_pa"])} bar, 5 mm). Cells: P1 / P2 bar, '
             'x mm RMSE; * = a target missed.', '',
             '| constant | ' + ' | '.join(_label(f) for f in (*COMMON, 'spread low',
                                                              'spread high')) + ' |',
             '|---|' + '---|' * (len(COMMON) + 2)]
    for name in SENSITIVITY:
        cells = {row['factor']: row for row in rows if row['name'] == name}
        texts = []
        for factor in (*COMMON, *SPREAD.get(name, (None, None))):
            row = cells.get(factor) if factor is not None else None
            if row is None:
                texts.append('')
                continue
            star = '' if row['all_met'] else ' *'
            prefix = '' if factor in COMMON else f'x{factor:g}: '
            texts.append(f'{prefix}{_bar(row["p_chamber_piston_rmse_pa"])} / '
                         f'{_bar(row["p_chamber_rod_rmse_pa"])} / '
                         f'{_mm(row["position_rmse_m"])}{star}')
        lines.append(f'| `{name}` | ' + ' | '.join(texts) + ' |')
    return lines


def _label(factor: float | str) -> str:
    return factor if isinstance(factor, str) else f'{(factor - 1) * 100:+.0f} %'


def drift(args: argparse.Namespace, noise: NoiseParams | None) -> list[str]:
    """The position error along the seeded operator sequence, with a PNG."""
    plant = load_plant_params(args.plant_params)
    params = load_estimator_params(args.estimator_params)
    result = drift_run(params, plant, seed=args.seed, duration_s=args.duration, noise=noise,
                       end_stop_share=args.end_stop_share)
    moves = result['moves']
    summary = {'duration_s': args.duration, 'seed': args.seed, 'moves': moves,
               'end_stop_share': args.end_stop_share,
               'end_stop_moves': result['end_stop_moves'],
               'end_stop_recognition': params.end_stop_recognition,
               'end_stops_recognised': result['end_stops_recognised'],
               'drift_rate_m_s': result['drift_rate_m_s'],
               'drift_rate_mm_per_min': result['drift_rate_m_s'] * 6e4,
               'max_abs_error_m': result['max_abs_error_m'],
               'final_error_m': result['final_error_m'],
               'stop_t_s': result['stop_t'].tolist(),
               'stop_error_m': result['stop_error'].tolist()}
    _dump(args.out / 'drift.json', summary)
    png = _plot_drift(result, args.out / 'drift.png')
    print(f'wrote {png}')
    if args.end_stop_share > 0.0:
        targets = (f'({result["end_stop_moves"]} of them onto an end stop, held 0.3-1 s '
                   f'against it, the others to targets >= 30 mm off the stops; end-stop '
                   f'recognition {"on" if params.end_stop_recognition else "off"}, '
                   f'{result["end_stops_recognised"]} end stops recognised)')
    else:
        targets = 'to targets >= 30 mm off the end stops'
    return [f'{args.duration:g} s seeded operator sequence (seed {args.seed}, {moves} moves at '
            f'25-100 % {targets}, stops 0.5-3 s): largest '
            f'|x_hat - x| {_mm(result["max_abs_error_m"])} mm, '
            f'final {_mm(result["final_error_m"])} mm, least-squares drift of the error at the '
            f'end of each stop {result["drift_rate_m_s"] * 6e4:+.3f} mm/min.']


def _plot_drift(result: dict[str, Any], path: Path) -> Path:
    import matplotlib  # noqa: PLC0415 - loaded when this command runs, not for every boomstab call

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt  # noqa: PLC0415 - loaded when this command runs, not for every boomstab call

    t = result['t']
    error = (result['x_hat'] - result['x_true']) * 1e3
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    axes[0].plot(t, result['x_true'] * 1e3, color='k', lw=0.6, label='x (truth)')
    axes[0].set_ylabel('position [mm]')
    axes[0].grid(True, alpha=0.3)
    axes[0].legend(loc='upper right', fontsize=8)
    stride = max(1, len(t) // 20000)
    axes[1].plot(t[::stride], error[::stride], color='tab:red', lw=0.5, label='x_hat - x')
    axes[1].plot(result['stop_t'], result['stop_error'] * 1e3, 'o', color='tab:blue', ms=3,
                 label='at the end of each stop')
    if math.isfinite(result['drift_rate_m_s']):
        fit = np.polyfit(result['stop_t'], result['stop_error'] * 1e3, 1)
        axes[1].plot(t[[0, -1]], np.polyval(fit, t[[0, -1]]), color='tab:blue', lw=1.0,
                     label=f'drift {fit[0] * 60:+.3f} mm/min')
    axes[1].set_ylabel('position error [mm]')
    axes[1].set_xlabel('t [s]')
    axes[1].grid(True, alpha=0.3)
    axes[1].legend(loc='upper left', fontsize=8)
    axes[0].set_title('Estimator position along a seeded operator-like sequence')
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _dump(path: Path, content: Any) -> None:
    def clean(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        if isinstance(value, (np.floating, float)):
            return float(value) if math.isfinite(value) else None
        if isinstance(value, np.bool_):
            return bool(value)
        return value

    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(clean(content), indent=2) + '\n', encoding='utf-8')


def run(args: argparse.Namespace) -> int:
    """Run one study and write its JSON and markdown."""
    std = 0.0025 * 250.0 if args.noise_std_bar is None else args.noise_std_bar
    noise = None if std == 0.0 else dataclasses.replace(TRANSDUCER_NOISE,
                                                        pressure_std_pa=std * 1e5)
    action = {'accuracy': accuracy, 'sensitivity': sensitivity, 'drift': drift}[args.action]
    lines = action(args, noise)
    header = (f'Estimator file: {args.estimator_params or "shipped estimator_node.yaml"}; '
              f'plant: {args.plant_params or "shipped plant_node.yaml"}; noise '
              f'{std:g} bar std; seed {args.seed}.')
    text = '\n'.join([header, '', *lines]) + '\n'
    out = args.out / f'{args.action}.md'
    out.write_text(text, encoding='utf-8')
    print(text)
    print(f'wrote {out}')
    return 0
