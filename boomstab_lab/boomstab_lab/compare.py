"""The controllers side by side: Table 6 and Table 5 on one scenario, and a suite's table.

Every mode (``off``, ``pd``, ``fuzzy_pd``, ``pressure_feedback``) runs with the shipped
parameter files (or the ones given) on the same machine: the plant file's valve, the controller
file's operator mapping, in every mode (``off`` included). Metrics are on the piston-side
chamber pressure P1 (truth, evaluation only), read as ``boomstab_sim.core.metrics`` defines
Table 6.

- :func:`run_comparison` / :func:`render_report`: one scenario, Table 6 beside the paper, the
  relative reductions against the paper's targets (met / MISSED beside each number), the
  never-worse check, Table 5 per mode and Figures 15-19.
- :func:`suite_rows` / :func:`suite_markdown`: every case of a suite (the evaluation suite is
  never seen by the tuning), one table: per case and controller the mean relative reduction,
  the worst event, and the never-worse check (``WORSE`` beside the number when it fails).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Final

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from boomstab_controller.core.params import CONTROLLER_MODES, CORRECTING_MODES
from boomstab_estimator.core.accuracy import accuracy_from_run
from boomstab_lab.experiments import Knobs, LoopSetup, evaluate_many, run_knobs, run_summary
from boomstab_lab.objective import (
    COST_TERMS,
    FINAL_SHIFT_LIMIT_M,
    NEVER_WORSE_PCT,
    OVERSHOOT_FLOOR_PCT,
    PAPER_REDUCTIONS,
    SETTLING_FLOOR_S,
    case_cost_terms,
    end_stop_events,
    final_shift_m,
    never_worse_violations,
    reductions,
    scored_events,
)
from boomstab_lab.poles import ClosedLoopPoles
from boomstab_sim.core.paper import EVENT_NAMES, EVENT_TITLES, PAPER_NO_CONTROL, PAPER_PROPOSED
from boomstab_sim.core.run_record import RunRecord
from boomstab_sim.core.scenario import Scenario

__all__ = [
    'CONTROLLED',
    'LABELS',
    'MODES',
    'Comparison',
    'ablation_markdown',
    'ablation_rows',
    'cost_terms_markdown',
    'metrics_document',
    'plot_comparison',
    'render_report',
    'run_comparison',
    'suite_job',
    'suite_markdown',
    'suite_summary',
    'targets',
]

MODES: Final = CONTROLLER_MODES
#: The correcting modes, the proposed controller first (tables and suites list it first).
CONTROLLED: Final = ('fuzzy_pd', *(m for m in CORRECTING_MODES if m != 'fuzzy_pd'))
LABELS: Final = {'off': 'no control (off)', 'pd': 'fixed-gain PD', 'fuzzy_pd': 'fuzzy PD',
                 'pressure_feedback': 'load-pressure feedback'}
_BAR: Final = 1e5  # Pa per bar (plots and report only)
#: Reductions enter the suite's means clipped at -200 % (as in the search's cost): a run that
#: does not settle where off settles in 20 ms would otherwise outweigh every other event.
_MEAN_FLOOR_PCT: Final = -200.0


# ------------------------------------------------------------------------------------ runs
@dataclasses.dataclass(frozen=True, kw_only=True)
class Comparison:
    """Every mode's run of one scenario and their summaries."""

    scenario: Scenario
    records: dict[str, RunRecord]
    summaries: dict[str, dict[str, Any]]
    knobs: dict[str, Knobs]


def estimator_block(record: RunRecord) -> dict[str, float] | None:
    """The estimator's accuracy against the truth (its ``accuracy_from_run``), if provided."""
    try:
        block = accuracy_from_run(record)
    except (KeyError, ValueError):
        return None
    return block or None


def run_comparison(setup: LoopSetup, *, scenario: Scenario | None = None,
                   modes: Sequence[str] = MODES) -> Comparison:
    """Run every mode with the setup's (shipped) parameters on the same machine."""
    use = scenario if scenario is not None else setup.scenario
    records: dict[str, RunRecord] = {}
    summaries: dict[str, dict[str, Any]] = {}
    knobs: dict[str, Knobs] = {}
    for mode in modes:
        knob = setup.shipped_knobs(mode)
        record = run_knobs(setup, knob, scenario=use)
        summary = run_summary(record, mode=mode, command_headroom=knob.command_headroom)
        block = estimator_block(record)
        if block is not None:
            summary['estimator'] = block
        records[mode], summaries[mode], knobs[mode] = record, summary, knob
    return Comparison(scenario=use, records=records, summaries=summaries, knobs=knobs)


# ------------------------------------------------------------------------------------ text
def _first_events(summary: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    table: dict[str, dict[str, Any]] = {}
    for event in summary['events']:
        table.setdefault(event['name'], event)
    return table


def targets(comparison: Comparison) -> dict[str, Any]:
    """Per controlled mode: the paper's reductions met or missed, shift, range, never worse."""
    off = comparison.summaries['off']
    result: dict[str, Any] = {}
    for mode in (m for m in CONTROLLED if m in comparison.summaries):
        run = comparison.summaries[mode]
        red = reductions(off, run)
        per_event = {}
        for name, (os_target, ts_target) in PAPER_REDUCTIONS.items():
            got_os, got_ts = red.get(name, (math.nan, math.nan))
            per_event[name] = {
                'overshoot_reduction_pct': got_os, 'overshoot_target_pct': os_target,
                'overshoot_met': bool(got_os >= os_target),
                'settling_reduction_pct': got_ts, 'settling_target_pct': ts_target,
                'settling_met': bool(got_ts >= ts_target)}
        shift = final_shift_m(off, run)
        worse = never_worse_violations(off, run)
        result[mode] = {
            'events': per_event,
            'final_position_shift_m': shift,
            'final_position_met': bool(shift <= FINAL_SHIFT_LIMIT_M),
            'valve_command_in_range': bool(run['max_abs_valve_command'] <= 1.0),
            'never_worse_violations': worse,
            'all_met': bool(all(e['overshoot_met'] and e['settling_met']
                                for e in per_event.values())
                            and shift <= FINAL_SHIFT_LIMIT_M
                            and run['max_abs_valve_command'] <= 1.0)}
    return result


def _mark(ok: bool) -> str:
    return 'met' if ok else '**MISSED**'


def table6_markdown(comparison: Comparison) -> str:
    """Table 6's layout: per event our rows beside the paper's two."""
    paper_off = {name: (os_, ts) for name, os_, ts in PAPER_NO_CONTROL}
    paper_on = {name: (os_, ts) for name, os_, ts in PAPER_PROPOSED}
    events = {mode: _first_events(s) for mode, s in comparison.summaries.items()}
    lines = ['| Condition | Control method | P1 overshoot (%) | Settling time (s) | '
             'Paper overshoot (%) | Paper settling (s) |',
             '|---|---|---|---|---|---|']
    for name in EVENT_NAMES:
        t_s = events['off'].get(name, {}).get('t_s', math.nan)
        title = f'{EVENT_TITLES[name]} ({t_s:g} s)'
        for index, mode in enumerate(m for m in MODES if m in events):
            event = events[mode].get(name)
            ours = ((f'{event["overshoot_pct"]:.1f}', f'{event["settling_time_s"]:.3f}')
                    if event else ('-', '-'))
            paper = {'off': paper_off[name], 'fuzzy_pd': paper_on[name]}.get(mode)
            paper_text = (f'{paper[0]:.1f}', f'{paper[1]:.2f}') if paper else ('', '')
            lines.append(f'| {title if index == 0 else ""} | {LABELS[mode]} | {ours[0]} | '
                         f'{ours[1]} | {paper_text[0]} | {paper_text[1]} |')
    return '\n'.join(lines)


def reductions_markdown(met: Mapping[str, Any]) -> str:
    """Relative reductions against off per controller, the paper's targets, met / MISSED."""
    modes = [m for m in CONTROLLED if m in met]
    head = ' | '.join(LABELS[m] for m in modes)
    lines = [f'| Event | metric | paper (target) | {head} |',
             '|---|---|---|' + '---|' * len(modes)]
    for name in EVENT_NAMES:
        for metric, title in (('overshoot', 'overshoot'), ('settling', 'settling')):
            target = met[modes[0]]['events'][name][f'{metric}_target_pct']
            cells = []
            for mode in modes:
                event = met[mode]['events'][name]
                cells.append(f'{event[f"{metric}_reduction_pct"]:.1f} % '
                             f'({_mark(event[f"{metric}_met"])})')
            lines.append(f'| {EVENT_TITLES[name]} | {title} | {target:.1f} % | '
                         + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def table5_markdown(poles: Mapping[str, ClosedLoopPoles]) -> str:
    """Table 5: the model's dominant pair per mode beside the paper's."""
    def row(label: str, real: float, imag: float) -> str:
        wn = math.hypot(real, imag)
        return f'| {label} | {real:.2f} ± {imag:.2f}i | {wn:.1f} | {-real / wn:.4f} |'

    lines = ['| | dominant pole (1/s) | ωn (rad/s) | damping ζ |', '|---|---|---|---|',
             row('paper, without control', -5.36, 100.0),
             row('paper, with control', -5.51, 101.0)]
    for mode in MODES:
        if mode in poles:
            p = poles[mode]
            gains = (f', kp {p.kp:.4g} 1/m, kd {p.kd:.4g} s/m frozen' if mode == 'fuzzy_pd'
                     else '')
            lines.append(row(f'model, {LABELS[mode]}{gains}', p.real, p.imag))
    return '\n'.join(lines)


def render_report(comparison: Comparison, met: Mapping[str, Any], *,
                  poles: Mapping[str, ClosedLoopPoles] | None,
                  figures: Sequence[Path], setup: LoopSetup) -> str:
    """The whole report.md of one scenario."""
    ctl = setup.controller_params
    est = setup.estimator_params
    lines = [
        f'# Closed-loop comparison: {comparison.scenario.name}', '',
        'Every controller on the same scenario, plant, estimator and valve (the parameter '
        f'files\' machine; operator mapping {ctl.command_headroom:g} in every mode, off '
        'included). Metrics on the piston-side chamber pressure P1 (truth, evaluation only).',
        '',
        f'- fuzzy PD: kp {ctl.kp_min:g} .. {ctl.kp_max:g} 1/m, kd {ctl.kd_min:g} .. '
        f'{ctl.kd_max:g} s/m, scheduler input scales x{ctl.x_error_norm_scale:g} / '
        f'x{ctl.dx_error_norm_scale:g}',
        f'- fixed PD: kp {ctl.kp_fixed:g} 1/m, kd {ctl.kd_fixed:g} s/m',
        f'- load-pressure feedback: {1e5 * ctl.pressure_feedback_gain:.4g} per bar of '
        f'high-passed P1 - {ctl.load_pressure_area_ratio:g} P2, corner '
        f'{ctl.pressure_feedback_corner_rad_s:g} rad/s',
        f'- estimator: high-pass {est.highpass_cutoff_rad_s:g} rad/s, ranges x_error '
        f'[{est.x_error_min_m:.3g}, {est.x_error_max_m:.3g}] m, dx_error '
        f'[{est.dx_error_min_m_s:.3g}, {est.dx_error_max_m_s:.3g}] m/s', '',
        '## Table 6: pressure overshoot and settling time', '',
        table6_markdown(comparison), '',
        '## Relative reductions against no control (targets: the paper\'s reductions)', '',
        reductions_markdown(met), '']
    for mode in (m for m in CONTROLLED if m in met):
        m = met[mode]
        run = comparison.summaries[mode]
        worse = m['never_worse_violations']
        lines.append(f'- {LABELS[mode]}: final position shift '
                     f'{1e3 * m["final_position_shift_m"]:.2f} mm (limit 5 mm: '
                     f'{_mark(m["final_position_met"])}), max |u_valve| '
                     f'{run["max_abs_valve_command"]:.3f} ({_mark(m["valve_command_in_range"])}),'
                     f' saturated {100 * run.get("saturated_fraction", 0.0):.1f} % of samples; '
                     f'never worse than off by > {NEVER_WORSE_PCT:g} %: '
                     + ('met' if not worse else '**WORSE**: ' + '; '.join(worse)))
    off = comparison.summaries['off']
    controlled = [m for m in CONTROLLED if m in met]
    lines += ['', '## The cost on this case, term by term', '',
              'boomstab_lab/boomstab_lab/objective.py (`case_cost_terms`; lower is better; the '
              f'floors: {OVERSHOOT_FLOOR_PCT:g} point of overshoot, '
              f'{1e3 * SETTLING_FLOOR_S:g} ms of settling):', '',
              cost_terms_markdown({LABELS[m]: case_cost_terms(off, comparison.summaries[m])
                                   for m in controlled}), '']
    stops = [f'- {LABELS[m]}: {e.name} at {e.t_s:g} s: {e.added_pa / _BAR:.1f} bar of P1 '
             'added against the stop' for m in controlled
             for e in end_stop_events(off, comparison.summaries[m])]
    if stops:
        lines += ['End-stop events (not Table 6 events, scored apart):', '', *stops, '']
    fz = met.get('fuzzy_pd')
    if fz is not None:
        missed = [f'{EVENT_TITLES[n]}: {q}' for n, e in fz['events'].items()
                  for q, ok in (('overshoot', e['overshoot_met']),
                                ('settling', e['settling_met'])) if not ok]
        if not fz['final_position_met']:
            missed.append(f'final position shift {1e3 * fz["final_position_shift_m"]:.1f} mm')
        if not fz['valve_command_in_range']:
            missed.append('valve command left [-1, 1]')
        lines += ['', ('**All paper targets met by the fuzzy PD.**' if fz['all_met'] else
                       '**Paper targets missed by the fuzzy PD:** ' + '; '.join(missed) + '.'),
                  '']
    if poles:
        lines += ['## Table 5: dominant poles, +100 % extension, output boom velocity', '',
                  table5_markdown(poles), '',
                  'Discrete closed loop (plant + estimator + controller, 1 ms) linearised at '
                  f'{poles["off"].t_operating_s:.2f} s; fuzzy gains frozen at their scheduled '
                  'value there (boomstab_lab/boomstab_lab/poles.py).', '']
    if figures:
        lines += ['## Figures', '']
        lines += [f'![{path.stem}]({path.name})' for path in figures]
        lines.append('')
    return '\n'.join(lines)


# ----------------------------------------------------------------------------------- suite
def mode_row(off: Mapping[str, Any], run: Mapping[str, Any]) -> dict[str, Any]:
    """One controller on one case: its scored events' reductions, end stops, violations, cost.

    ``mean_reduction_pct`` is the mean of the floored relative reductions (overshoot and
    settling, each clipped to [-200, 100] %) over the Table 6 events; the end-stop events are
    listed apart with the P1 the controller added there.
    """
    events = scored_events(off, run)
    values = [min(max(v, _MEAN_FLOOR_PCT), 100.0) for e in events
              for v in (e.overshoot_reduction_pct, e.settling_reduction_pct)]
    return {
        'events': [{'name': e.name, 't_s': e.t_s, 'off_overshoot_pct': e.off_overshoot_pct,
                    'overshoot_pct': e.overshoot_pct, 'off_settling_s': e.off_settling_s,
                    'settling_s': e.settling_s,
                    'overshoot_reduction_pct': e.overshoot_reduction_pct,
                    'settling_reduction_pct': e.settling_reduction_pct} for e in events],
        'end_stop_events': [{'name': e.name, 't_s': e.t_s, 'added_pa': e.added_pa}
                            for e in end_stop_events(off, run)],
        'mean_reduction_pct': float(np.mean(values)) if values else math.nan,
        'worst_reduction_pct': float(np.min(values)) if values else math.nan,
        'final_shift_m': final_shift_m(off, run),
        'max_abs_valve_command': float(run['max_abs_valve_command']),
        'never_worse_violations': never_worse_violations(off, run),
        'cost_terms': case_cost_terms(off, run)}


def suite_summary(comparison: Comparison) -> dict[str, Any]:
    """One case's row: per controlled mode the scored events' reductions and violations."""
    off = comparison.summaries['off']
    row: dict[str, Any] = {'scenario': comparison.scenario.name,
                           'source': comparison.scenario.source, 'modes': {}}
    for mode in (m for m in CONTROLLED if m in comparison.summaries):
        row['modes'][mode] = mode_row(off, comparison.summaries[mode])
    return row


def suite_job(job: tuple[LoopSetup, Scenario]) -> dict[str, Any]:
    """One case of a suite (a picklable job for a process pool)."""
    setup, scenario = job
    return suite_summary(run_comparison(setup, scenario=scenario))


def suite_markdown(rows: Sequence[Mapping[str, Any]], *, suite: str) -> str:
    """The suite's one table, the totals and the evaluation target (fuzzy PD beats both)."""
    modes = [m for m in CONTROLLED if m in rows[0]['modes']]
    head = ' | '.join(f'{LABELS[m]}: mean / worst (%)' for m in modes)
    lines = [f'| case | scored events | {head} | never worse (all) |',
             '|---|---|' + '---|' * len(modes) + '---|']
    for row in rows:
        cells = []
        for mode in modes:
            m = row['modes'][mode]
            flag = ' **WORSE**' if m['never_worse_violations'] else ''
            cells.append(f'{m["mean_reduction_pct"]:.1f} / {m["worst_reduction_pct"]:.1f}{flag}')
        n_events = len(row['modes'][modes[0]]['events'])
        ok = all(not row['modes'][m]['never_worse_violations'] for m in modes)
        lines.append(f'| {row["scenario"]} | {n_events} | ' + ' | '.join(cells)
                     + f' | {"yes" if ok else "**no**"} |')
    totals = {m: (float(np.mean([r['modes'][m]['mean_reduction_pct'] for r in rows])),
                  float(np.min([r['modes'][m]['mean_reduction_pct'] for r in rows])))
              for m in modes}
    lines.append('| **mean over cases / worst case** | | ' + ' | '.join(
        f'**{totals[m][0]:.1f} / {totals[m][1]:.1f}**' for m in modes) + ' | |')
    lines += ['', f'Per case: "mean" is the mean of the relative reductions (overshoot and '
              'settling, %, each clipped to [-200, 100]) over its scored events (starts and '
              'stops held >= 0.5 s, none on an end stop), "worst" the smallest of them; '
              'positive = better than no control; a difference below the floors '
              f'({OVERSHOOT_FLOOR_PCT:g} point of overshoot, {1e3 * SETTLING_FLOOR_S:g} ms of '
              'settling) counts as none. **WORSE**: some event is worse than no control by '
              f'more than {NEVER_WORSE_PCT:g} % (relative) and the floor; the list follows. '
              'Last row: the mean of the per-case means, and the worst per-case mean.', '']
    stops = [f'- {row["scenario"]}, {LABELS[m]}: {e["name"]} at {e["t_s"]:g} s: '
             f'{e["added_pa"] / _BAR:.1f} bar of P1 added against the stop'
             for row in rows for m in modes
             for e in row['modes'][m].get('end_stop_events', [])]
    if stops:
        lines += ['End-stop events (not Table 6 events; scored apart on the P1 added beyond '
                  'no control\'s, floor 1 bar):', '', *stops, '']
    lines += ['Cost terms (mean over the cases, boomstab_lab/boomstab_lab/objective.py):', '',
              cost_terms_markdown({LABELS[m]: _mean_terms([r['modes'][m]['cost_terms']
                                                           for r in rows]) for m in modes}),
              '']
    violations = [f'- {row["scenario"]}, {LABELS[m]}: {text}' for row in rows for m in modes
                  for text in row['modes'][m]['never_worse_violations']]
    lines += (['Never-worse violations:', '', *violations, ''] if violations
              else ['Never-worse violations: none.', ''])
    if 'fuzzy_pd' in totals and len(modes) > 1:
        others = [m for m in modes if m != 'fuzzy_pd']
        beats_mean = all(totals['fuzzy_pd'][0] > totals[m][0] for m in others)
        beats_worst = all(totals['fuzzy_pd'][1] > totals[m][1] for m in others)
        lines += [f'Target ({suite} suite): the fuzzy PD beats '
                  + ' and '.join(LABELS[m] for m in others)
                  + f' on the mean over cases: {_mark(beats_mean)}; on the worst case: '
                  f'{_mark(beats_worst)}.', '']
    return '\n'.join(lines)


def _mean_terms(rows: Sequence[Mapping[str, float]]) -> dict[str, float]:
    return {name: float(np.mean([r.get(name, 0.0) for r in rows])) for name in COST_TERMS}


def cost_terms_markdown(terms: Mapping[str, Mapping[str, float]]) -> str:
    """One row per controller: each term of the cost and their sum (lower is better)."""
    lines = ['| controller | ' + ' | '.join(COST_TERMS) + ' | cost |',
             '|---|' + '---|' * (len(COST_TERMS) + 1)]
    for label, row in terms.items():
        lines.append(f'| {label} | ' + ' | '.join(f'{row.get(n, 0.0):.2f}' for n in COST_TERMS)
                     + f' | {sum(row.get(n, 0.0) for n in COST_TERMS):.2f} |')
    return '\n'.join(lines)


# ------------------------------------------------------------------------------- ablations
def ablation_rows(setup: LoopSetup, variants: Mapping[str, Knobs], *, workers: int = 1
                  ) -> dict[str, dict[str, Any]]:
    """Each variant (e.g. ``boomstab tune --mode ablations``' best.json) on the setup's cases.

    Returns per variant: the suite's cost and terms, the mean over the cases of the per-case
    mean reduction, the worst per-case mean, and the never-worse violations.
    """
    names = list(variants)
    evaluations = evaluate_many(setup, [variants[n] for n in names], workers=workers)
    out: dict[str, dict[str, Any]] = {}
    for name, evaluation in zip(names, evaluations, strict=True):
        per_case = [mode_row(off, run) for off, run in zip(evaluation.off_summaries,
                                                          evaluation.summaries, strict=True)]
        means = [row['mean_reduction_pct'] for row in per_case]
        out[name] = {'knobs': variants[name].short(), 'cost': evaluation.cost,
                     'terms': evaluation.terms,
                     'mean_reduction_pct': float(np.mean(means)),
                     'worst_case_mean_pct': float(np.min(means)),
                     'never_worse_violations': evaluation.never_worse_violations()}
    return out


def ablation_markdown(rows: Mapping[str, Mapping[str, Any]], *, suite: str) -> str:
    """The ablation table: per variant the suite's mean reduction, worst case, cost."""
    lines = [f'| variant | mean reduction over the {suite} cases (%) | worst case mean (%) | '
             'never-worse violations | cost | knobs |', '|---|---|---|---|---|---|']
    for name, row in rows.items():
        lines.append(f'| {name} | {row["mean_reduction_pct"]:.1f} | '
                     f'{row["worst_case_mean_pct"]:.1f} | {len(row["never_worse_violations"])} '
                     f'| {row["cost"]:.2f} | `{row["knobs"]}` |')
    fuzzy = rows.get('fuzzy_pd')
    if fuzzy is not None and len(rows) > 1:
        margins = {n: fuzzy['mean_reduction_pct'] - r['mean_reduction_pct']
                   for n, r in rows.items() if n != 'fuzzy_pd'}
        ok = all(m >= 3.0 for m in margins.values())
        lines += ['', 'Target: the fuzzy PD beats every other variant by at least 3 points on '
                  'the mean: ' + ', '.join(f'{n} {m:+.1f}' for n, m in margins.items())
                  + f': {_mark(ok)}.']
    lines += ['', cost_terms_markdown({n: r['terms'] for n, r in rows.items()})]
    return '\n'.join(lines) + '\n'


# --------------------------------------------------------------------------------- figures
def _gauge_bar(record: RunRecord, name: str) -> Any:
    return (record[name] - record.plant_params.atmospheric_pressure_abs_pa) / _BAR


def _save(fig: Any, ax: Any, *, ylabel: str, title: str, path: Path, legend: bool) -> Path:
    ax.set_xlabel('time (s)')
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(loc='best', fontsize='small')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_comparison(comparison: Comparison, out_dir: Path) -> list[Path]:
    """Figures like the seed's 15-19: P1, velocity, position per mode; Kp, Kd over time."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    recs = comparison.records
    name = comparison.scenario.name
    styles = {'off': ('tab:blue', '-'), 'pd': ('tab:green', ':'), 'fuzzy_pd': ('tab:red', '-'),
              'pressure_feedback': ('tab:purple', '--')}
    for filename, ylabel, signal, scale in (
            ('fig15_chamber_pressure.png', 'P1 piston-side chamber pressure (bar gauge)',
             'p_chamber_piston', None),
            ('fig16_velocity.png', 'boom cylinder velocity (mm/s)', 'velocity', 1e3),
            ('fig19_position.png', 'position (mm)', 'position', 1e3)):
        fig, ax = plt.subplots(figsize=(9, 4.5))
        for mode in (m for m in MODES if m in recs):
            values = (_gauge_bar(recs[mode], signal) if scale is None
                      else recs[mode][signal] * scale)
            color, style = styles[mode]
            ax.plot(recs[mode].t, values, style, color=color, linewidth=0.8,
                    label=LABELS[mode])
        written.append(_save(fig, ax, ylabel=ylabel, path=out_dir / filename, legend=True,
                             title=f'{name}: {ylabel.split(" (")[0]} with and without control'))
    if 'fuzzy_pd' in recs:
        fuzzy = recs['fuzzy_pd'].controller
        for filename, key, ylabel in (('fig17_kp.png', 'kp', 'Kp (1/m)'),
                                      ('fig18_kd.png', 'kd', 'Kd (s/m)')):
            fig, ax = plt.subplots(figsize=(9, 3.5))
            ax.plot(recs['fuzzy_pd'].t, fuzzy[key], color='tab:red', linewidth=0.8)
            written.append(_save(fig, ax, ylabel=ylabel, path=out_dir / filename,
                                 legend=False, title=f'{name}: scheduled '
                                 f'{key.capitalize()} of the fuzzy PD over time'))
    return written


# ------------------------------------------------------------------------------------- run
def metrics_document(comparison: Comparison, met: Mapping[str, Any], setup: LoopSetup,
                     poles: Mapping[str, ClosedLoopPoles] | None) -> dict[str, Any]:
    """The metrics.json document of a comparison."""
    knob = comparison.knobs['off']
    out: dict[str, Any] = {
        'scenario': comparison.scenario.name,
        'command_headroom': knob.command_headroom,
        'valve_max_flow_m3s': comparison.scenario.plant_params(
            setup.plant_params).valve_max_flow_m3s,
        'runs': comparison.summaries,
        'reductions': {mode: {name: {'overshoot_pct': v[0], 'settling_pct': v[1]}
                              for name, v in reductions(comparison.summaries['off'],
                                                        comparison.summaries[mode]).items()}
                       for mode in CONTROLLED if mode in comparison.summaries},
        'paper_reductions': {name: {'overshoot_pct': v[0], 'settling_pct': v[1]}
                             for name, v in PAPER_REDUCTIONS.items()},
        'targets': met,
    }
    if poles:
        out['poles'] = {mode: {'real': p.real, 'imag': p.imag, 'wn_rad_s': p.wn_rad_s,
                               'zeta': p.zeta, 'kp': p.kp, 'kd': p.kd,
                               't_operating_s': p.t_operating_s}
                        for mode, p in poles.items()}
    return out
