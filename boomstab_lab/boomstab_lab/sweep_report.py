"""A sweep's report: the per-sample table, the per-controller summary, the figures.

The reductions are the ones ``boomstab compare --suite`` reports
(:func:`boomstab_lab.compare.suite_summary`): per scored event (a start or a stop held
>= 0.5 s) the relative reduction of the P1 overshoot and of the settling time against ``off``
on the same variant (:func:`boomstab_lab.objective.relative_reduction`, %, positive =
better than no control), and per sample their mean (each clipped to [-200, 100] %) and worst.
"Worse than off" is the project's never-worse check (some scored event worse than off by more
than 2 % relative). Nothing here depends on the worker count or the scheduler: the same seed
gives byte-identical ``table.csv``, ``sweep.json`` and ``report.md``.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Final

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from boomstab_lab.compare import CONTROLLED, LABELS
from boomstab_lab.objective import NEVER_WORSE_PCT
from boomstab_lab.sweep_ranges import SweepRanges

__all__ = [
    'event_labels',
    'plot_sweep',
    'reduction_metrics',
    'render_markdown',
    'summarise',
    'table_columns',
    'table_csv',
    'table_rows',
    'write_report',
]

_MEAN: Final = 'mean'
#: Plot floor (%): the suite's clip of a reduction; a worse worst case is written beside it.
_PLOT_FLOOR_PCT: Final = -200.0


def _modes(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    return [m for m in CONTROLLED if m in rows[0]['modes']]


def event_labels(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The scored events, ``name@t s`` (the same in every sample: same command profile)."""
    first = rows[0]['modes'][_modes(rows)[0]]['events']
    return [f'{e["name"]}@{e["t_s"]:g}s' for e in first]


def reduction_metrics(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The relative reductions summarised: per event overshoot and settling, then the mean."""
    return [f'{label} {kind}' for label in event_labels(rows)
            for kind in ('overshoot', 'settling')] + [_MEAN]


def _reduction(mode_row: Mapping[str, Any], metric: str) -> float:
    if metric == _MEAN:
        return float(mode_row['mean_reduction_pct'])
    label, kind = metric.rsplit(' ', 1)
    name, _, t_text = label.partition('@')
    for event in mode_row['events']:
        if event['name'] == name and f'{event["t_s"]:g}s' == t_text:
            return float(event[f'{kind}_reduction_pct'])
    return math.nan


def table_columns(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Column names of the per-sample table."""
    labels = event_labels(rows)
    columns = ['sample', *rows[0]['values']]
    columns += [f'off.{label}.{q}' for label in labels for q in ('overshoot_pct', 'settling_s')]
    for mode in _modes(rows):
        for label in labels:
            columns += [f'{mode}.{label}.{q}' for q in (
                'overshoot_pct', 'settling_s', 'overshoot_reduction_pct',
                'settling_reduction_pct')]
        columns += [f'{mode}.{q}' for q in ('mean_reduction_pct', 'worst_reduction_pct',
                                           'worse_than_off', 'final_shift_m',
                                           'max_abs_valve_command')]
    return columns


def table_rows(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One flat dict per sample (keys: :func:`table_columns`)."""
    labels = event_labels(rows)
    modes = _modes(rows)
    flat_rows = []
    for row in rows:
        flat: dict[str, Any] = {'sample': int(row['sample'])}
        for name, value in row['values'].items():
            flat[name] = int(value) if name == 'noise_seed' else float(value)
        reference = row['modes'][modes[0]]['events']
        for label, event in zip(labels, reference, strict=True):
            flat[f'off.{label}.overshoot_pct'] = float(event['off_overshoot_pct'])
            flat[f'off.{label}.settling_s'] = float(event['off_settling_s'])
        for mode in modes:
            m = row['modes'][mode]
            for label, event in zip(labels, m['events'], strict=True):
                flat[f'{mode}.{label}.overshoot_pct'] = float(event['overshoot_pct'])
                flat[f'{mode}.{label}.settling_s'] = float(event['settling_s'])
                flat[f'{mode}.{label}.overshoot_reduction_pct'] = float(
                    event['overshoot_reduction_pct'])
                flat[f'{mode}.{label}.settling_reduction_pct'] = float(
                    event['settling_reduction_pct'])
            flat[f'{mode}.mean_reduction_pct'] = float(m['mean_reduction_pct'])
            flat[f'{mode}.worst_reduction_pct'] = float(m['worst_reduction_pct'])
            flat[f'{mode}.worse_than_off'] = int(bool(m['never_worse_violations']))
            flat[f'{mode}.final_shift_m'] = float(m['final_shift_m'])
            flat[f'{mode}.max_abs_valve_command'] = float(m['max_abs_valve_command'])
        flat_rows.append(flat)
    return flat_rows


def table_csv(rows: Sequence[Mapping[str, Any]]) -> str:
    """The per-sample table as CSV (floats in Python's shortest round-trip form)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=table_columns(rows), lineterminator='\n')
    writer.writeheader()
    for flat in table_rows(rows):
        writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in flat.items()})
    return buffer.getvalue()


def summarise(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per controlled mode: per reduction its mean, median, 5th percentile and worst (%).

    Also per mode the fraction of samples worse than off (never-worse check) and the fraction
    whose mean reduction is below 0.
    """
    out: dict[str, Any] = {}
    for mode in _modes(rows):
        metrics: dict[str, Any] = {}
        for metric in reduction_metrics(rows):
            values = np.array([_reduction(row['modes'][mode], metric) for row in rows])
            worst = int(np.nanargmin(values)) if np.any(np.isfinite(values)) else 0
            metrics[metric] = {
                'mean_pct': float(np.nanmean(values)),
                'median_pct': float(np.nanmedian(values)),
                'p5_pct': float(np.nanpercentile(values, 5)),
                'worst_pct': float(np.nanmin(values)),
                'worst_sample': int(rows[worst]['sample'])}
        worse = [bool(row['modes'][mode]['never_worse_violations']) for row in rows]
        negative = [float(row['modes'][mode]['mean_reduction_pct']) < 0.0 for row in rows]
        out[mode] = {'reductions': metrics,
                     'fraction_worse_than_off': float(np.mean(worse)),
                     'fraction_mean_reduction_negative': float(np.mean(negative))}
    return out


def _ranges_markdown(ranges: SweepRanges) -> list[str]:
    lines = ['| sampled value | fields | min | max | distribution |', '|---|---|---|---|---|']
    for item in ranges.ranges:
        fields = ', '.join(item.fields) if item.fields else '-'
        lines.append(f'| {item.name} | {fields} | {item.low:g} | {item.high:g} | '
                     f'{item.distribution} |')
    return lines


def render_markdown(rows: Sequence[Mapping[str, Any]], summary: Mapping[str, Any], *,
                    scenario: str, seed: int, ranges: SweepRanges,
                    figures: Sequence[Path]) -> str:
    """The report.md of a sweep (nothing in it depends on workers, scheduler or timing)."""
    ranges_name = Path(ranges.source).name if ranges.source else '(in memory)'
    lines = [f'# Sweep: {scenario}, {len(rows)} samples, seed {seed}', '',
             f'Every controller on {len(rows)} seeded random variants of the scenario\'s machine '
             f'(ranges: `{ranges_name}`; sample i from numpy SeedSequence({seed}).spawn()[i]). '
             'Reductions: relative reduction of the P1 overshoot and of the settling time '
             'against no control on the same variant, per scored event (%, positive = better '
             'than off); "mean": the per-sample mean of those (each clipped to [-200, 100] %), '
             'as `boomstab compare --suite` reports. Worse than off: some scored event worse '
             f'than off by more than {NEVER_WORSE_PCT:g} % (the never-worse check).', '',
             '## Ranges', '', *_ranges_markdown(ranges), '']
    for mode, block in summary.items():
        lines += [f'## {LABELS[mode]} (`{mode}`)', '',
                  f'Worse than off: {100 * block["fraction_worse_than_off"]:.1f} % of samples; '
                  f'mean reduction below 0: '
                  f'{100 * block["fraction_mean_reduction_negative"]:.1f} %.', '',
                  '| reduction | mean (%) | median (%) | 5th percentile (%) | worst (%) | '
                  'worst sample |', '|---|---|---|---|---|---|']
        for metric, s in block['reductions'].items():
            lines.append(f'| {metric} | {s["mean_pct"]:.1f} | {s["median_pct"]:.1f} | '
                         f'{s["p5_pct"]:.1f} | {s["worst_pct"]:.1f} | {s["worst_sample"]} |')
        lines.append('')
    if figures:
        lines += ['## Figures', '', *[f'![{path.stem}]({path.name})' for path in figures], '']
    lines += ['Per-sample table: `table.csv` (one row per sample: the sampled values, off\'s '
              'Table 6 metrics, per controller its metrics and reductions); everything in '
              '`sweep.json`.', '']
    return '\n'.join(lines)


def plot_sweep(rows: Sequence[Mapping[str, Any]], summary: Mapping[str, Any], out_dir: Path
               ) -> list[Path]:
    """Per controller the distribution of each reduction with its worst case; the means."""
    out_dir.mkdir(parents=True, exist_ok=True)
    metrics = reduction_metrics(rows)
    written: list[Path] = []
    for mode, block in summary.items():
        data = [np.array([_reduction(row['modes'][mode], m) for row in rows]) for m in metrics]
        fig, ax = plt.subplots(figsize=(11, 5))
        shown = [np.clip(d[np.isfinite(d)], _PLOT_FLOOR_PCT, None) for d in data]
        ax.boxplot(shown, whis=(5, 95), showfliers=True)
        ax.set_xticks(range(1, len(metrics) + 1), [m.replace(' ', '\n') for m in metrics],
                      fontsize='small')
        for position, metric in enumerate(metrics, start=1):
            worst = block['reductions'][metric]['worst_pct']
            ax.plot(position, max(worst, _PLOT_FLOOR_PCT), 'x', color='tab:red', markersize=9,
                    label='worst case' if position == 1 else None)
            ax.annotate(f'{worst:.0f}', (position, max(worst, _PLOT_FLOOR_PCT)),
                        textcoords='offset points', xytext=(6, -4), color='tab:red',
                        fontsize='small')
        ax.axhline(0.0, color='black', linewidth=0.8)
        ax.set_ylabel('relative reduction against off (%)')
        ax.set_title(f'{LABELS[mode]}: distribution of each relative reduction over '
                     f'{len(rows)} samples (box 25-75 %, whiskers 5-95 %; values below '
                     f'{_PLOT_FLOOR_PCT:.0f} % drawn at it)', fontsize='medium')
        ax.grid(True, axis='y', alpha=0.3)
        ax.legend(loc='lower left', fontsize='small')
        fig.tight_layout()
        path = out_dir / f'reductions_{mode}.png'
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    colors = {'fuzzy_pd': 'tab:red', 'pd': 'tab:green', 'pressure_feedback': 'tab:purple'}
    all_means = [float(row['modes'][m]['mean_reduction_pct']) for m in summary for row in rows]
    bins = [float(b) for b in np.linspace(min(all_means), max(*all_means, min(all_means) + 1.0),
                                          30)]
    for mode in summary:
        means = np.array([float(row['modes'][mode]['mean_reduction_pct']) for row in rows])
        ax.hist(means, bins=bins, histtype='step', linewidth=1.5, color=colors[mode],
                label=f'{LABELS[mode]} (worst {np.min(means):.1f} %)')
        ax.axvline(float(np.min(means)), color=colors[mode], linestyle='--', linewidth=1.0)
    ax.axvline(0.0, color='black', linewidth=0.8)
    ax.set_xlabel('per-sample mean relative reduction against off (%); dashed: worst case')
    ax.set_ylabel('samples')
    ax.set_title(f'Mean relative reduction per sample ({len(rows)} samples)')
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize='small')
    fig.tight_layout()
    path = out_dir / 'mean_reduction.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)
    return written


def _clean(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def write_report(rows: Sequence[Mapping[str, Any]], out_dir: Path, *, scenario: str,
                 seed: int, ranges: SweepRanges, plots: bool = True) -> list[Path]:
    """Write ``table.csv``, ``sweep.json``, ``report.md`` and the PNGs; return their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = summarise(rows)
    figures = plot_sweep(rows, summary, out_dir) if plots else []
    table = out_dir / 'table.csv'
    table.write_text(table_csv(rows), encoding='utf-8')
    document = {
        'scenario': scenario, 'seed': seed, 'samples': len(rows),
        'ranges': [{'name': r.name, 'fields': list(r.fields), 'min': r.low, 'max': r.high,
                    'distribution': r.distribution} for r in ranges.ranges],
        'summary': summary, 'rows': list(rows)}
    js = out_dir / 'sweep.json'
    js.write_text(json.dumps(_clean(document), indent=1) + '\n', encoding='utf-8')
    md = out_dir / 'report.md'
    md.write_text(render_markdown(rows, summary, scenario=scenario, seed=seed, ranges=ranges,
                                  figures=figures), encoding='utf-8')
    return [table, js, md, *figures]
