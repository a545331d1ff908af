"""``boomstab identify BAG... --out FILE``: commission the estimator from rig recordings.

Reads one or more bags holding the work-port pressures, the commands and, for commissioning,
the chamber pressures and position (topics mapped by the same YAML as ``boomstab replay``),
fits the estimator's constants (:mod:`boomstab_estimator.core.identify`) and writes an
estimator parameter file in the shipped format: the base file with the identified values, a
95 % interval and the start value beside each, the fit's residuals and the identifiability
table in the header. A PNG per bag shows measured against estimated chamber pressures and
position (``<FILE stem>_<bag>.png`` beside ``FILE`` or in ``--plot-dir``).

A bag without a topic the fit needs is an error naming that topic (exit status 2, one line).
Bags of different lengths and sample rates are fine: every signal is taken on the grid of the
bag's extend-pressure samples, holding the newest value at or before each sample (the valve
command: the newest one *before* it, as the lockstep loop and ``replay`` do).
"""

from __future__ import annotations

import argparse
import datetime
import math
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from boomstab_bringup.recording.bagread import BagReadError, read_bag
from boomstab_bringup.replay import DEFAULT_FIELDS, TopicMap, load_topic_map
from boomstab_estimator.core import EstimatorParams, default_estimator_param_path
from boomstab_estimator.core.identify import (
    BOUNDS,
    FITTED,
    CommissioningData,
    IdentificationResult,
    identify,
)
from boomstab_estimator.core.param_text import rewrite_parameters
from boomstab_estimator.core.params import load_estimator_params
from boomstab_middleware.paramfile import ConfigError
from boomstab_middleware.timeutil import header_stamp_nanoseconds

NAME = 'identify'
HELP = ('fit the estimator constants to commissioning bags (work-port pressures, commands, '
        'chamber pressures, position); write a parameter file and plots')

_UNITS = {'valve_max_flow_m3s': (6e4, 'l/min'), 'r_trans_extend_pa_s_m3': (1.0, 'Pa s/m^3'),
          'r_trans_retract_pa_s_m3': (1.0, 'Pa s/m^3'), 'bulk_modulus_piston_pa': (1e-9, 'GPa'),
          'bulk_modulus_rod_pa': (1e-9, 'GPa'), 'bulk_modulus_line_pa': (1e-9, 'GPa'),
          'cbv_piston_crack_pa': (1e-5, 'bar'), 'cbv_rod_crack_pa': (1e-5, 'bar'),
          'cbv_flow_gain': (1.0, 'm^3/s/sqrt(Pa)'), 'spool_full_stroke_time_s': (1e3, 'ms'),
          'cbv_pilot_time_constant_s': (1e3, 'ms'),
          'cbv_rod_pilot_time_constant_s': (1e3, 'ms')}
_SI_UNITS = {'valve_max_flow_m3s': 'm^3/s', 'r_trans_extend_pa_s_m3': 'Pa s/m^3',
             'r_trans_retract_pa_s_m3': 'Pa s/m^3', 'bulk_modulus_piston_pa': 'Pa',
             'bulk_modulus_rod_pa': 'Pa', 'bulk_modulus_line_pa': 'Pa',
             'cbv_piston_crack_pa': 'Pa', 'cbv_rod_crack_pa': 'Pa',
             'cbv_flow_gain': 'm^3/s/sqrt(Pa)', 'initial_position_m': 'm',
             'spool_full_stroke_time_s': 's', 'cbv_pilot_time_constant_s': 's',
             'cbv_rod_pilot_time_constant_s': 's',
             'initial_p_chamber_piston_abs_pa': 'Pa abs', 'initial_p_chamber_rod_abs_pa': 'Pa abs'}


class BagInputError(ValueError):
    """A bag lacks a topic or holds no usable samples (one line, names the bag and topic)."""


def _field(msg: Any, path: str) -> float:
    value = msg
    for part in path.split('.'):
        value = getattr(value, part)
    return float(value)


def read_bag_signals(bag: str | Path, topic_map: TopicMap, *,
                     need_truth: bool) -> CommissioningData | dict[str, np.ndarray]:
    """The estimator's inputs (and the truth) of a bag on its extend-pressure grid.

    Returns:
        :class:`CommissioningData` when ``need_truth``, else a dict with ``t``,
        ``p_work_extend``, ``p_work_retract``, ``u_operator``, ``u_valve``.

    Raises:
        BagInputError: Unreadable bag, a needed topic missing (named), a type that differs
            from the map, or no sample where every needed signal has a value.
    """
    bag = Path(bag)
    try:
        contents = read_bag(bag)
    except BagReadError as exc:
        raise BagInputError(str(exc)) from exc
    topics = contents.topics()
    wanted = dict(topic_map.inputs)
    if need_truth:
        wanted.update(topic_map.truth)
    needed = ['p_work_extend', 'p_work_retract'] + (
        ['p_chamber_piston', 'p_chamber_rod', 'position'] if need_truth else [])
    for name in needed:
        if wanted[name].topic not in topics:
            raise BagInputError(f'{bag}: no topic {wanted[name].topic} ({name}); map it with '
                                '--topics')
    if wanted['u_operator'].topic not in topics and wanted['u_valve'].topic not in topics:
        raise BagInputError(f'{bag}: no topic {wanted["u_operator"].topic} nor '
                            f'{wanted["u_valve"].topic} (a command); map one with --topics')
    by_topic: dict[str, list[tuple[str, str]]] = {}
    for name, source in wanted.items():
        msgtype = topics.get(source.topic)
        if msgtype is None:
            continue
        if source.type and source.type != msgtype:
            raise BagInputError(f'{bag}: {source.topic} is {msgtype}, the topic map says '
                                f'{source.type}')
        field_name = source.field or DEFAULT_FIELDS.get(msgtype, '')
        if not field_name:
            raise BagInputError(f'{bag}: {source.topic} ({msgtype}): no default field; name '
                                f'one for {name} in --topics')
        by_topic.setdefault(source.topic, []).append((name, field_name))
    series: dict[str, list[tuple[int, float]]] = {name: [] for name in wanted}
    for conn, t_ns, raw in contents.iter_messages():
        targets = by_topic.get(conn.topic)
        if targets is None:
            continue
        msg = contents.typestore.deserialize_cdr(raw, conn.msgtype)
        stamp = header_stamp_nanoseconds(msg, t_ns)
        for name, field_name in targets:
            source = wanted[name]
            series[name].append((stamp, _field(msg, field_name) * source.scale + source.offset))
    grid = np.array(sorted({s for s, _v in series['p_work_extend']}), dtype=np.int64)
    if grid.size == 0:
        raise BagInputError(f'{bag}: no samples on {wanted["p_work_extend"].topic}')

    def hold(name: str, *, strictly_before: bool = False) -> np.ndarray:
        items = sorted(series[name])
        if not items:
            return np.full(grid.size, np.nan)
        stamps = np.array([s for s, _v in items], dtype=np.int64)
        values = np.array([v for _s, v in items])
        index = np.searchsorted(stamps, grid, side='left' if strictly_before else 'right') - 1
        out = np.where(index >= 0, values[np.clip(index, 0, None)], np.nan)
        return out.astype(np.float64)

    columns = {name: hold(name) for name in ('p_work_extend', 'p_work_retract',
                                             'u_operator', *needed[2:])}
    if series['u_valve']:
        u_valve = hold('u_valve', strictly_before=True)
        u_valve = np.where(np.isnan(u_valve), 0.0, u_valve)  # nothing sent yet: valve shut
    else:
        u_valve = np.concatenate(([0.0], columns['u_operator'][:-1]))
    if not series['u_operator']:
        columns['u_operator'] = hold('u_valve')
    columns['u_valve'] = u_valve
    ok = np.all([np.isfinite(v) for v in columns.values()], axis=0)
    if not np.any(ok):
        raise BagInputError(f'{bag}: no sample where every needed signal has a value')
    first = int(np.argmax(ok))
    t = grid[first:].astype(np.float64) * 1e-9
    columns = {name: np.nan_to_num(values[first:]) for name, values in columns.items()}
    if not need_truth:
        return {'t': t, **columns}
    return CommissioningData(name=_bag_label(bag), t=t, **columns)


def _bag_label(bag: Path) -> str:
    name = bag.name if bag.name not in ('bag', '') else bag.parent.name
    return name.removesuffix('.mcap') or 'bag'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``boomstab identify``."""
    parser.add_argument('bags', type=Path, nargs='+', metavar='BAG',
                        help='commissioning bag folders or .mcap files')
    parser.add_argument('--out', type=Path, required=True,
                        help='estimator parameter file to write (plots beside it)')
    parser.add_argument('--topics', type=Path, default=None,
                        help='YAML topic map as for boomstab replay '
                             '(boomstab_bringup/config/replay_topics.yaml)')
    parser.add_argument('--base', type=Path, default=None,
                        help='estimator parameter file to start from and to keep everything '
                             'else of (default: the shipped estimator_node.yaml)')
    parser.add_argument('--fit', default=','.join(FITTED),
                        help='comma-separated constants to fit (default: '
                             f'{",".join(FITTED)}); each needs bounds in core/identify.py')
    parser.add_argument('--max-iterations', type=int, default=8,
                        help='largest number of Jacobian evaluations (default 8)')
    parser.add_argument('--no-identifiability', action='store_true',
                        help='skip the identifiability check (one estimator run per constant)')
    parser.add_argument('--scenario-note', default='',
                        help='what the bags recorded (written into the file header)')
    parser.add_argument('--plot-dir', type=Path, default=None,
                        help="folder of the PNG plots (default: the --out file's folder)")
    parser.add_argument('--no-plots', action='store_true', help='skip the PNG plots')


def _format(name: str, value: float) -> str:
    scale, unit = _UNITS.get(name, (1.0, ''))
    return f'{value * scale:.4g} {unit}'.strip()


def header_lines(result: IdentificationResult, *, command: str, bags: Sequence[Path],
                 note: str, base: Path) -> list[str]:
    """The comment header of the identified file."""
    stamp = datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')
    lines = [
        'Estimator parameters (seed Section 4, Eqs. 16-37). SI units; pressures *_abs_pa '
        'absolute.',
        f'COMMISSIONED by `boomstab identify` on {stamp}, not copied from a plant model:',
        f'  {command}',
        f'bags: {", ".join(str(b) for b in bags)}' + (f' ({note})' if note else ''),
        f'base file (every value not listed as identified): {base}',
        f'fit: bounded least squares (trust-region reflective), output error of the estimator '
        f'itself; {result.evaluations} estimator runs, {result.wall_time_s:.0f} s; '
        f'{result.message}',
        'Identified (value, 95 % interval from the Jacobian, variance inflated by the largest '
        "AR(1) autocorrelation factor of the residual's channels; start value from the "
        'equation-error step or the base file):',
    ]
    for item in result.fitted:
        bound = '  AT A BOUND OF THE FIT' if item.at_bound else ''
        lines.append(f'  {item.name}: {_format(item.name, item.value)} '
                     f'[{_format(item.name, item.ci_low)}, {_format(item.name, item.ci_high)}] '
                     f'(start {_format(item.name, item.start)}){bound}')
    lines.append('Measured directly (mean +- std over the rest before the first motion):')
    for name, (value, std) in result.measured.items():
        lines.append(f'  {name}: {value:.6g} +- {std:.3g} {_SI_UNITS[name]}')
    lines.append('Residuals per bag (start values -> identified): P1 RMSE, P2 RMSE, x RMSE, '
                 'x final error; limit 5 % of the largest chamber pressure and 5 mm:')
    for name, final in result.residuals_final.items():
        start = result.residuals_start[name]
        lines.append(
            f'  {name}: P1 {start["p_chamber_piston_rmse_pa"] / 1e5:.2f} -> '
            f'{final["p_chamber_piston_rmse_pa"] / 1e5:.2f} bar, P2 '
            f'{start["p_chamber_rod_rmse_pa"] / 1e5:.2f} -> '
            f'{final["p_chamber_rod_rmse_pa"] / 1e5:.2f} bar (limit '
            f'{0.05 * (final["p_chamber_max_abs_pa"] - 101325.0) / 1e5:.2f} bar gauge), x '
            f'{start["position_rmse_m"] * 1e3:.2f} -> {final["position_rmse_m"] * 1e3:.2f} mm, '
            f'final {start["position_final_error_m"] * 1e3:.2f} -> '
            f'{final["position_final_error_m"] * 1e3:.2f} mm')
    if result.identifiability:
        lines.append('Identifiability at the solution (sensitivity = RMS change of the '
                     'normalised residual, 1 bar / 0.5 mm units, per +1 %; collinearity = '
                     '|cos| to the span of the other fitted constants; interval as if fitted '
                     'with them; identifiable = within a factor 1.2):')
        for check in result.identifiability:
            verdict = 'identifiable' if check.identifiable else f'NOT identifiable: {check.reason}'
            lines.append(f'  {check.name}: sensitivity {check.sensitivity:.3g}, collinearity '
                         f'{check.collinearity:.3f}, 95 % within x/ '
                         f'{math.exp(min(check.half_width, 50.0)):.3g}: {verdict}')
    lines += [
        'The normalisation ranges (x_error_*, dx_error_*) are not identified here: '
        '`boomstab ranges --bags ... --into FILE` rewrites them.',
        'Key /**/estimator_node: any namespace (rcl reads a bare estimator_node: as '
        '/estimator_node).',
    ]
    return lines


def render_identified_file(result: IdentificationResult, *, base_text: str,
                           header: Sequence[str]) -> str:
    """The base file with the identified and measured values and their comments."""
    values: dict[str, tuple[float | str, str]] = {}
    for item in result.fitted:
        values[item.name] = (item.value, (
            f'{_SI_UNITS.get(item.name, "SI")}, identified (boomstab identify): 95 % '
            f'[{item.ci_low:.4g}, {item.ci_high:.4g}], start {item.start:.4g}'))
    for name, (value, std) in result.measured.items():
        values[name] = (value, f'{_SI_UNITS[name]}, measured at rest before the first motion '
                               f'(boomstab identify), std {std:.3g}')
    values['initial_pressure_source'] = ('parameter', 'P1(0), P2(0) from the measured values '
                                                      'above (closed CBVs hide them)')
    return rewrite_parameters(base_text, values, header=header)


def run(args: argparse.Namespace) -> int:
    """Read the bags, fit, write the file and the plots; 2 on a bag lacking a topic."""
    topic_map = load_topic_map(args.topics)
    base_path = args.base if args.base is not None else default_estimator_param_path()
    base: EstimatorParams = load_estimator_params(base_path)
    if args.max_iterations < 1:
        print('boomstab identify: error: --max-iterations must be >= 1', file=sys.stderr)
        return 2
    records: list[CommissioningData] = []
    for bag in args.bags:
        try:
            data = read_bag_signals(bag, topic_map, need_truth=True)
        except BagInputError as exc:
            print(f'boomstab identify: error: {exc}', file=sys.stderr)
            return 2
        except ValueError as exc:
            print(f'boomstab identify: error: {bag}: {exc}', file=sys.stderr)
            return 2
        if not isinstance(data, CommissioningData):  # need_truth=True always gives one
            raise TypeError('read_bag_signals returned no CommissioningData')
        labels = {r.name for r in records}
        if data.name in labels:
            data = CommissioningData(**{**data.__dict__, 'name': f'{data.name}_{len(records)}'})
        records.append(data)
        print(f'{bag}: {len(data.t)} samples, {data.t[-1] - data.t[0]:.2f} s')
    fitted = tuple(name.strip() for name in args.fit.split(',') if name.strip())
    unknown = [name for name in fitted if name not in BOUNDS]
    if unknown:
        print(f'boomstab identify: error: --fit: no bounds for {", ".join(unknown)} (known: '
              f'{", ".join(BOUNDS)})', file=sys.stderr)
        return 2
    result = identify(base, records, fitted=fitted, max_iterations=args.max_iterations,
                      check_identifiability=not args.no_identifiability, log=print)
    command = 'boomstab identify ' + ' '.join(shlex.quote(str(b)) for b in args.bags) + \
        f' --out {shlex.quote(str(args.out))}' + \
        (f' --topics {shlex.quote(str(args.topics))}' if args.topics else '') + \
        (f' --base {shlex.quote(str(args.base))}' if args.base else '') + \
        (f' --fit {args.fit}' if args.fit != ','.join(FITTED) else '')
    header = header_lines(result, command=command, bags=args.bags, note=args.scenario_note,
                          base=Path(base_path))
    try:
        text = render_identified_file(result, base_text=Path(base_path).read_text(
            encoding='utf-8'), header=header)
    except ValueError as exc:
        raise ConfigError(base_path, None, str(exc)) from exc
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding='utf-8')
    load_estimator_params(out)  # the written file must load
    for line in header[6:]:
        print(line)
    print(f'wrote {out}')
    if not args.no_plots:
        from boomstab_estimator.plots import plot_identification  # noqa: PLC0415 - matplotlib

        for data in records:
            folder = args.plot_dir if args.plot_dir is not None else out.parent
            png = Path(folder) / f'{out.stem}_{data.name}.png'
            plot_identification(
                data.t, measured={'p_chamber_piston': data.p_chamber_piston,
                                  'p_chamber_rod': data.p_chamber_rod,
                                  'position': data.position},
                estimated=result.estimates[data.name],
                start=result.estimates_start[data.name], path=png,
                title=f'boomstab identify: {data.name}')
            print(f'wrote {png}')
    return 0

