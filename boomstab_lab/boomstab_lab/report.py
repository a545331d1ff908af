"""report.md: Table 6 beside the paper's numbers, the seed's Figures 15-20, the bags.

Input: two bringup output folders (no control and fuzzy PD, each with ``bag/`` and
``metrics.json``) and, optionally, their replay folders (``accuracy.json``). Output: the
figures as PNG files in ``figures/`` and ``report.md`` that links them with relative paths.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib
import yaml

matplotlib.use('Agg')
import matplotlib.pyplot as plt

from boomstab_bringup.recording.loopbag import LoopBag, read_loop_bag
from boomstab_sim.core.paper import EVENT_TITLES, PAPER_NO_CONTROL, PAPER_PROPOSED
from boomstab_sim.core.params import load_plant_params

__all__ = ['ReportRun', 'bag_size', 'write_report']

_BAR = 1e5  # Pa per bar (plots and tables only)
_COLORS = {'off': 'tab:blue', 'fuzzy_pd': 'tab:red', 'pd': 'tab:green'}  # Figure 15's colours


@dataclass(frozen=True, kw_only=True)
class ReportRun:
    """One bringup run in the report.

    Attributes:
        label: How the report names it ('No control', 'Fuzzy PD').
        controller: The controller mode of the run.
        run_dir: The bringup's output folder (bag/, metrics.json).
        replay_dir: The replay's output folder (bag/, accuracy.json), if replayed.
    """

    label: str
    controller: str
    run_dir: Path
    replay_dir: Path | None = None


def bag_size(folder: Path) -> int:
    """Bytes of every file in a bag folder."""
    return sum(path.stat().st_size for path in folder.rglob('*') if path.is_file())


def _human(size: int) -> str:
    value = float(size)
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if value < 1024 or unit == 'GiB':
            return f'{value:.1f} {unit}' if unit != 'B' else f'{size} B'
        value /= 1024
    return f'{size} B'


def _read_json(path: Path) -> dict[str, Any] | None:
    if not path.is_file():
        return None
    data: dict[str, Any] = json.loads(path.read_text(encoding='utf-8'))
    return data


def _number(value: Any, fmt: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return '-'
    return format(value, fmt)


def _reduction(before: Any, after: Any) -> str:
    if not isinstance(before, (int, float)) or not isinstance(after, (int, float)) or \
            not before:
        return '-'
    return f'{100.0 * (before - after) / before:.0f} %'


def table6(no_control: dict[str, Any], controlled: dict[str, Any]) -> list[str]:
    """Markdown lines of Table 6: ours beside the paper's, with the reductions."""
    ours_off = {event['name']: event for event in no_control.get('events', [])}
    ours_on = {event['name']: event for event in controlled.get('events', [])}
    lines = [
        '| Condition | Control | P1 overshoot (%) ours | paper | settling (s) ours | paper |',
        '|---|---|---:|---:|---:|---:|',
    ]
    for (name, paper_os_off, paper_st_off), (_, paper_os_on, paper_st_on) in zip(
            PAPER_NO_CONTROL, PAPER_PROPOSED, strict=True):
        off, on = ours_off.get(name, {}), ours_on.get(name, {})
        at = off.get('t_s', on.get('t_s'))
        when = f' ({at:g} s)' if isinstance(at, (int, float)) else ''
        lines.append(f'| {EVENT_TITLES[name]}{when} | No control | '
                     f'{_number(off.get("overshoot_pct"), ".1f")} | {paper_os_off:.1f} | '
                     f'{_number(off.get("settling_time_s"), ".2f")} | {paper_st_off:.2f} |')
        lines.append(f'| | Fuzzy PD | {_number(on.get("overshoot_pct"), ".1f")} | '
                     f'{paper_os_on:.1f} | {_number(on.get("settling_time_s"), ".2f")} | '
                     f'{paper_st_on:.2f} |')
        lines.append(f'| | reduction | '
                     f'{_reduction(off.get("overshoot_pct"), on.get("overshoot_pct"))} | '
                     f'{_reduction(paper_os_off, paper_os_on)} | '
                     f'{_reduction(off.get("settling_time_s"), on.get("settling_time_s"))} | '
                     f'{_reduction(paper_st_off, paper_st_on)} |')
    return lines


def _figure(path: Path, title: str, ylabel: str,
            series: Sequence[tuple[str, str, Any, Any]]) -> Path:
    fig, axis = plt.subplots(figsize=(9, 4.2))
    for label, color, t, values in series:
        axis.plot(t, values, color=color, linewidth=0.9, label=label)
    axis.set_title(title)
    axis.set_xlabel('time (s)')
    axis.set_ylabel(ylabel)
    axis.grid(True, alpha=0.3)
    if len(series) > 1:
        axis.legend(loc='best', fontsize='small')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_figures(loops: dict[str, tuple[ReportRun, LoopBag]], figures: Path, *,
                  p_atm_pa: float) -> list[tuple[str, Path]]:
    """The seed's Figures 15-20 from the bags: (caption, file)."""
    figures.mkdir(parents=True, exist_ok=True)
    off = loops.get('off')
    on = loops.get('fuzzy_pd') or loops.get('pd')
    both = [item for item in (off, on) if item is not None]
    out: list[tuple[str, Path]] = []

    def lines(name: str, scale: float, offset: float = 0.0) -> list[tuple[str, str, Any, Any]]:
        return [(run.label, _COLORS.get(run.controller, 'black'), loop.t,
                 (loop[name] - offset) * scale) for run, loop in both]

    out.append(('Figure 15: piston-side chamber pressure P1, with and without control',
                _figure(figures / 'fig15_pressure.png', 'Figure 15 - chamber pressure P1',
                        'P1 (bar gauge)', lines('p_chamber_piston', 1 / _BAR, p_atm_pa))))
    out.append(('Figure 16: actuator velocity, with and without control',
                _figure(figures / 'fig16_velocity.png', 'Figure 16 - actuator velocity',
                        'velocity (mm/s)', lines('velocity', 1e3))))
    if on is not None and 'kp' in on[1].controller:
        run, loop = on
        out.append(('Figure 17: the scheduled proportional gain Kp',
                    _figure(figures / 'fig17_kp.png', f'Figure 17 - Kp ({run.label})',
                            'Kp (1/m)', [(run.label, 'tab:red', loop.t, loop['kp'])])))
        out.append(('Figure 18: the scheduled derivative gain Kd',
                    _figure(figures / 'fig18_kd.png', f'Figure 18 - Kd ({run.label})',
                            'Kd (s/m)', [(run.label, 'tab:red', loop.t, loop['kd'])])))
    for number, item, which in ((19, on, 'with control'), (20, off, 'no control')):
        if item is None:
            continue
        run, loop = item
        out.append((f'Figure {number}: actuator position ({which})',
                    _figure(figures / f'fig{number}_position.png',
                            f'Figure {number} - actuator position ({run.label})',
                            'position (mm)', [(run.label, _COLORS.get(run.controller, 'black'),
                                               loop.t, loop['position'] * 1e3)])))
    return out


def write_report(out_dir: str | Path, runs: Sequence[ReportRun], *,
                 scenario_name: str = 'paper', notes: Sequence[str] = ()) -> Path:
    """Write ``out_dir/report.md`` and ``out_dir/figures/*.png``; returns the report's path.

    Raises:
        BagReadError: A run's bag cannot be read.
        ValueError: A run's bag has no work-port samples.
    """
    out_dir = Path(out_dir)
    p_atm = load_plant_params().atmospheric_pressure_abs_pa
    loops = {run.controller: (run, read_loop_bag(run.run_dir / 'bag')) for run in runs}
    metrics = {run.controller: _read_json(run.run_dir / 'metrics.json') or {} for run in runs}
    figures = write_figures(loops, out_dir / 'figures', p_atm_pa=p_atm)
    off = metrics.get('off', {})
    on = metrics.get('fuzzy_pd', metrics.get('pd', {}))
    lines = [f'# boomstab: {scenario_name} scenario, no control vs fuzzy PD', '']
    bringup = off.get('bringup', {})
    where = ('composed into one process on one executor' if bringup.get('composed')
             else 'as separate processes')
    lines += [f'Both runs: the four nodes (plant, estimator, controller, recorder) {where} '
              f'on the {bringup.get("backend", "dds")} backend, '
              f'{bringup.get("mode", "lockstep")}, recorded into rosbag2 MCAP '
              'bags; the numbers below are computed from the bags.', '']
    lines += ['## Table 6: pressure overshoot and settling time', '',
              'P1 = piston-side chamber pressure (truth topic). Overshoot = the largest '
              'excursion of P1 beyond its final value on the far side from where it started, '
              'over the final value (a monotonic rise scores 0; at a stop, where the level '
              'changes by less than 5 %, the ring both ways); settling = last exit from a +-5 % '
              'band around the final value (boomstab_sim.core.metrics). Paper: Jose et al. '
              '2025, Table 6.', '']
    lines += table6(off, on)
    lines += ['']
    lines += ['## Estimator accuracy (offline replay of each bag)', '',
              '| Run | P1 RMSE (bar) | P2 RMSE (bar) | position RMSE (mm) | final position '
              'error (mm) | replay vs live x_hat max diff (m) |', '|---|---:|---:|---:|---:|---:|']
    for run in runs:
        accuracy = _read_json(run.replay_dir / 'accuracy.json') if run.replay_dir else None
        block = (accuracy or {}).get('estimator')
        if block is None:
            lines.append(f'| {run.label} | - | - | - | - | - |')
            continue
        diff = (accuracy or {}).get('recorded_estimate_max_abs_diff', {}).get('x_hat')
        lines.append(f'| {run.label} | {block["p_chamber_piston_rmse_pa"] / _BAR:.2f} | '
                     f'{block["p_chamber_rod_rmse_pa"] / _BAR:.2f} | '
                     f'{block["position_rmse_m"] * 1e3:.2f} | '
                     f'{block["position_final_error_m"] * 1e3:.2f} | {_number(diff, ".1e")} |')
    lines += ['', '## Figures (the seed\'s Figures 15-20)', '']
    for caption, path in figures:
        relative = path.relative_to(out_dir)
        lines += [f'### {caption}', '', f'![{caption}]({relative.as_posix()})', '']
    lines += ['## Bags', '', '| Bag | Messages | Size |', '|---|---:|---:|']
    folders = [run.run_dir / 'bag' for run in runs]
    folders += [run.replay_dir / 'bag' for run in runs if run.replay_dir is not None]
    for folder in folders:
        if not folder.is_dir():
            continue
        count = _message_count(folder)
        lines.append(f'| `{_relative(folder, out_dir)}` | {count} | {_human(bag_size(folder))} |')
    lines += ['', 'Inspect with `ros2 bag info <bag>` or Foxglove; replay with '
              '`boomstab replay <bag> --out <dir>`.', '']
    for note in notes:
        lines.append(f'- {note}')
    report = out_dir / 'report.md'
    report.write_text('\n'.join(lines).rstrip() + '\n', encoding='utf-8')
    return report


def _message_count(folder: Path) -> int | str:
    meta = folder / 'metadata.yaml'
    if not meta.is_file():
        return '?'
    info = yaml.safe_load(meta.read_text())['rosbag2_bagfile_information']
    return int(info['message_count'])


def _relative(path: Path, base: Path) -> str:
    try:
        return path.relative_to(base).as_posix()
    except ValueError:
        return str(path)
