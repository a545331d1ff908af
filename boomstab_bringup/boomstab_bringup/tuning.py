"""Closed-loop tuning of the controller against the plant (issue 4): runs, scores and the search.

Everything here chains the real cores through :func:`boomstab_bringup.closed_loop.run_closed_loop`
(plant -> estimator -> controller), so a tuned parameter set behaves the same in ``boomstab sim``,
``boomstab compare`` and the nodes.

The knobs (:class:`Knobs`):

- controller gains: fixed ``kp_fixed``/``kd_fixed`` (mode ``pd``) or the scheduled ranges
  ``kp_min..kp_max``/``kd_min..kd_max`` (mode ``fuzzy_pd``), signed;
- ``command_headroom`` h: the operator's 100 % maps to h of a valve whose rated flow is sized up
  by 1/h (plant ``valve_max_flow_m3s`` / h through the scenario's ``plant_overrides``; the
  estimator is told the same valve and the same operator-to-valve gain h), so the uncontrolled
  flow is unchanged and ``off`` on the sized-up valve is the conventional machine the controlled
  runs are compared with;
- the estimator's high-pass cut-off on ``x_error`` and a scale on the normalisation ranges of
  the fuzzy schedule (the estimator file's ranges, which ``boomstab ranges`` takes from
  uncontrolled runs, the seed's data-driven method of Section 5, times ``range_scale``).

The score of a run (:func:`objective`) compares it with the ``off`` run on the same valve: it
rewards the relative reductions of P1 overshoot and settling time at the four command events of
the paper scenario, adds the shortfall against the paper's own reductions (Table 6) with a
larger weight, and penalises a final-position shift beyond 5 mm and any time the unclipped valve
demand ``h u_operator + correction`` leaves [-1, 1] (the valve command itself is clipped by the
controller and never leaves it).

:func:`search` is a deterministic, bounded, time-boxed search: a coarse grid over signs and
magnitudes (log-spaced), then a compass (pattern) search from the best grid points that halves
its step when no neighbour improves. The same function tunes ``pd`` and ``fuzzy_pd``.
"""

from __future__ import annotations

import dataclasses
import itertools
import logging
import math
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

import numpy as np

from boomstab_bringup.closed_loop import RunRecord, run_closed_loop, summary_metrics
from boomstab_controller.core import Controller, ControllerParams, load_controller_params
from boomstab_estimator.core import Estimator, EstimatorParams, load_estimator_params
from boomstab_estimator.core.ranges import NormalisationRanges
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.scenario import Scenario, load_scenario, paper_scenario_path

__all__ = [
    'EVENT_NAMES',
    'FINAL_SHIFT_LIMIT_M',
    'PAPER_CONTROLLED',
    'PAPER_NO_CONTROL',
    'PAPER_REDUCTIONS',
    'Evaluation',
    'Knobs',
    'LoopSetup',
    'SearchResult',
    'SearchSpace',
    'default_search_space',
    'evaluate',
    'objective',
    'off_knobs',
    'reductions',
    'render_controller_file',
    'render_estimator_overlay',
    'run_knobs',
    'search',
    'sized_scenario',
]

_LOG = logging.getLogger(__name__)

#: The four command events of the paper scenario (Figure 14), in order.
EVENT_NAMES: Final = ('extend_start', 'extend_stop', 'retract_start', 'retract_stop')

#: Seed Table 6, no-control rows: (event, P1 overshoot %, settling time s).
PAPER_NO_CONTROL: Final = (('extend_start', 54.5, 0.34), ('extend_stop', 35.8, 0.73),
                           ('retract_start', 72.0, 0.66), ('retract_stop', 34.0, 0.68))
#: Seed Table 6, proposed-control rows.
PAPER_CONTROLLED: Final = (('extend_start', 45.0, 0.23), ('extend_stop', 25.0, 0.51),
                           ('retract_start', 59.0, 0.46), ('retract_stop', 18.0, 0.49))


def _relative_reduction(before: float, after: float) -> float:
    """100 (before - after) / before; 0 when before is 0 and after is 0, -100 if only after."""
    if before > 0.0 and math.isfinite(before):
        return 100.0 * (before - after) / before
    return 0.0 if after <= 0.0 else -100.0


#: The paper's relative reductions per event: {event: (overshoot %, settling %)}
#: (17.4/30.2/18.1/47.1 % and 32.4/30.1/30.3/27.9 %): the targets, never loosened.
PAPER_REDUCTIONS: Final = {
    name: (_relative_reduction(os_off, os_on), _relative_reduction(ts_off, ts_on))
    for (name, os_off, ts_off), (_, os_on, ts_on) in zip(PAPER_NO_CONTROL, PAPER_CONTROLLED,
                                                         strict=True)}

#: Largest allowed |final position (controlled) - final position (off)|, m (issue 4).
FINAL_SHIFT_LIMIT_M: Final = 5e-3

# Objective weights (reasoning: meeting each of the paper's reductions matters more than
# exceeding another one, so the shortfall weighs 10x the reward; a missed limit outweighs any
# reduction).
_W_REWARD: Final = 0.5  # per % of mean (capped) reduction
_W_SHORTFALL: Final = 5.0  # per % of mean shortfall against the paper's reduction
_W_SHIFT: Final = 20.0  # per mm beyond FINAL_SHIFT_LIMIT_M
_W_SATURATION: Final = 200.0  # per unit fraction of controlled samples with |demand| > 1
_REDUCTION_CAP: Final = 90.0  # % (reasoning: a reduction beyond this is not rewarded further)
_REDUCTION_FLOOR: Final = -200.0  # % (reasoning: a run that is worse is bad; how much worse
# does not matter, and a near-zero P_final can make the percentage explode)


@dataclass(frozen=True, kw_only=True)
class Knobs:
    """One candidate setting of everything the search may change.

    Attributes:
        mode: ``'off'``, ``'pd'`` or ``'fuzzy_pd'``.
        kp_fixed: Kp of mode pd, 1/m (signed).
        kd_fixed: Kd of mode pd, s/m (signed).
        kp_min: Kp at K'_p = 0, 1/m (fuzzy_pd).
        kp_max: Kp at K'_p = 1, 1/m (fuzzy_pd), ``|kp_max| >= |kp_min|``, same sign.
        kd_min: Kd at K'_d = 0, s/m (fuzzy_pd).
        kd_max: Kd at K'_d = 1, s/m (fuzzy_pd).
        command_headroom: Operator 100 % -> this fraction of a valve sized up by 1/h, (0, 1].
        highpass_cutoff_rad_s: The estimator's high-pass on x_error, rad/s.
        range_scale: The fuzzy schedule's normalisation ranges are the estimator file's times
            this factor (1 = as shipped).
        correction_limit: Largest |correction| (valve fraction), (0, 2].
    """

    mode: str
    kp_fixed: float = 0.0
    kd_fixed: float = 0.0
    kp_min: float = 0.0
    kp_max: float = 0.0
    kd_min: float = 0.0
    kd_max: float = 0.0
    command_headroom: float = 1.0
    highpass_cutoff_rad_s: float = 20.0
    range_scale: float = 1.0
    correction_limit: float = 1.0

    def __post_init__(self) -> None:
        if self.mode not in ('off', 'pd', 'fuzzy_pd'):
            raise ValueError(f'mode: must be off, pd or fuzzy_pd, got {self.mode!r}')
        if not 0.0 < self.command_headroom <= 1.0:
            raise ValueError(f'command_headroom: must be in (0, 1], got {self.command_headroom}')
        if not self.highpass_cutoff_rad_s > 0.0:
            raise ValueError('highpass_cutoff_rad_s: must be > 0')
        if not self.range_scale > 0.0:
            raise ValueError('range_scale: must be > 0')
        if not 0.0 < self.correction_limit <= 2.0:
            raise ValueError('correction_limit: must be in (0, 2]')

    def short(self) -> str:
        """A one-line description for tables."""
        common = f'h={self.command_headroom:.2f} hp={self.highpass_cutoff_rad_s:.0f}'
        if self.correction_limit != 1.0:
            common += f' lim={self.correction_limit:.2f}'
        if self.mode == 'pd':
            return f'pd kp={self.kp_fixed:.4g} kd={self.kd_fixed:.4g} {common}'
        if self.mode == 'fuzzy_pd':
            return (f'fuzzy kp={self.kp_min:.4g}..{self.kp_max:.4g} '
                    f'kd={self.kd_min:.4g}..{self.kd_max:.4g} {common} '
                    f'ranges x{self.range_scale:.2f}')
        return f'off {common}'


def off_knobs(knobs: Knobs) -> Knobs:
    """The conventional machine a candidate is compared with: same valve, headroom, filter."""
    return Knobs(mode='off', command_headroom=knobs.command_headroom,
                 highpass_cutoff_rad_s=knobs.highpass_cutoff_rad_s)


@dataclass(frozen=True, kw_only=True)
class LoopSetup:
    """The fixed parts of a tuning run: scenario and the base parameter sets.

    Attributes:
        scenario: The experiment (its own plant overrides are kept; the valve sizing is added).
        plant_params: Base plant parameters (the shipped file unless told otherwise).
        estimator_params: Base estimator parameters (the shipped file).
        controller_params: Base controller parameters (stale timeout, correction limit).
    """

    scenario: Scenario
    plant_params: PlantParams
    estimator_params: EstimatorParams
    controller_params: ControllerParams

    @classmethod
    def load(cls, scenario_path: str | Path | None = None, *,
             plant_params_path: str | Path | None = None,
             estimator_params_path: str | Path | None = None,
             estimator_overlays: Sequence[str | Path] = (),
             controller_params_path: str | Path | None = None) -> LoopSetup:
        """The setup from files (each default: the shipped one; scenario: the paper's).

        ``estimator_overlays`` are applied on top of the estimator file (e.g. the overlay
        ``boomstab tune`` writes with the searched high-pass and ranges).
        """
        return cls(
            scenario=load_scenario(scenario_path if scenario_path is not None
                                   else paper_scenario_path()),
            plant_params=load_plant_params(plant_params_path),
            estimator_params=load_estimator_params(estimator_params_path,
                                                   overlays=tuple(estimator_overlays)),
            controller_params=load_controller_params(controller_params_path))

    def shipped_ranges(self, scale: float = 1.0) -> NormalisationRanges:
        """The normalisation ranges of the estimator parameters (file plus overlays) x scale."""
        e = self.estimator_params
        return NormalisationRanges(
            x_error_min_m=e.x_error_min_m * scale, x_error_max_m=e.x_error_max_m * scale,
            dx_error_min_m_s=e.dx_error_min_m_s * scale,
            dx_error_max_m_s=e.dx_error_max_m_s * scale)

    def shipped_knobs(self, mode: str) -> Knobs:
        """The knobs the parameter files hold, for ``mode``."""
        c = self.controller_params
        return Knobs(mode=mode, kp_fixed=c.kp_fixed, kd_fixed=c.kd_fixed, kp_min=c.kp_min,
                     kp_max=c.kp_max, kd_min=c.kd_min, kd_max=c.kd_max,
                     command_headroom=c.command_headroom,
                     highpass_cutoff_rad_s=self.estimator_params.highpass_cutoff_rad_s,
                     correction_limit=c.correction_limit)


def sized_scenario(scenario: Scenario, plant_params: PlantParams, headroom: float) -> Scenario:
    """``scenario`` on a valve sized up by 1/headroom (a ``plant_overrides`` entry).

    With the operator's 100 % mapped to ``headroom`` of the bigger valve, the uncontrolled flow
    is the same as the original valve's at 100 %; the remaining opening is the controller's.
    """
    if headroom >= 1.0:
        return scenario
    effective = scenario.plant_params(plant_params)
    overrides = dict(scenario.plant_overrides)
    overrides['valve_max_flow_m3s'] = effective.valve_max_flow_m3s / headroom
    return dataclasses.replace(scenario, plant_overrides=overrides)


def estimator_params_for(base: EstimatorParams, knobs: Knobs,
                         ranges: NormalisationRanges | None) -> EstimatorParams:
    """The estimator told about the sized-up valve, the headroom and the high-pass.

    The estimator's own identified valve flow is scaled by 1/headroom (the valve's rated flow
    is a datasheet number on a rig), its operator-to-valve gain is the headroom (so x_ideal,
    Eq. 35, still asks for the unchanged flow), and the high-pass cut-off and ranges come from
    the knobs.
    """
    changes: dict[str, Any] = {
        'valve_max_flow_m3s': base.valve_max_flow_m3s / knobs.command_headroom,
        'operator_to_valve_gain': knobs.command_headroom,
        'highpass_cutoff_rad_s': knobs.highpass_cutoff_rad_s,
    }
    if ranges is not None:
        changes.update(dataclasses.asdict(ranges))
    return dataclasses.replace(base, **changes)


def controller_params_for(base: ControllerParams, knobs: Knobs) -> ControllerParams:
    """``base`` with the knobs' mode, gains and headroom."""
    return dataclasses.replace(
        base, mode=knobs.mode, kp_fixed=knobs.kp_fixed, kd_fixed=knobs.kd_fixed,
        kp_min=knobs.kp_min, kp_max=knobs.kp_max, kd_min=knobs.kd_min, kd_max=knobs.kd_max,
        command_headroom=knobs.command_headroom, correction_limit=knobs.correction_limit)


def run_knobs(setup: LoopSetup, knobs: Knobs, *,
              ranges: NormalisationRanges | None = None, scenario: Scenario | None = None,
              dt: float = 1e-3) -> RunRecord:
    """One closed-loop run with these knobs (valve sized for the headroom).

    Args:
        setup: Scenario and base parameters.
        knobs: The candidate.
        ranges: Normalisation ranges for the estimator (None: the base file's).
        scenario: Overrides ``setup.scenario`` (e.g. a generalisation case).
        dt: Control period (s).
    """
    base_scenario = scenario if scenario is not None else setup.scenario
    sized = sized_scenario(base_scenario, setup.plant_params, knobs.command_headroom)
    estimator = Estimator(estimator_params_for(setup.estimator_params, knobs, ranges))
    controller = Controller(controller_params_for(setup.controller_params, knobs))
    return run_closed_loop(sized, plant_params=setup.plant_params, estimator=estimator,
                           controller=controller, dt=dt)


def run_summary(record: RunRecord, *, mode: str, command_headroom: float) -> dict[str, Any]:
    """``summary_metrics`` plus the controller's saturation and fallback counts.

    ``unclipped_demand_max_abs`` is the largest ``|h u_operator + correction|`` before the
    controller clips it to the valve's range; ``saturated_fraction`` the fraction of samples
    where that demand left [-1, 1] (only counted for the controlled modes: in ``off`` the
    operator alone drives the valve).
    """
    summary = summary_metrics(record, controller=mode)
    ctl = record.controller
    if ctl:
        demand = ctl['u_operator'] * command_headroom + ctl['correction']
        summary['unclipped_demand_max_abs'] = float(np.max(np.abs(demand)))
        summary['saturated_fraction'] = (float(np.mean(np.abs(demand) > 1.0 + 1e-12))
                                         if mode != 'off' else 0.0)
        summary['fallback_samples'] = int(np.sum(ctl['fallback'] > 0.5))
    return summary


def event_table(summary: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    """{event name: (overshoot %, settling s)} of a run summary (first of each name)."""
    table: dict[str, tuple[float, float]] = {}
    for event in summary['events']:
        table.setdefault(event['name'], (float(event['overshoot_pct']),
                                         float(event['settling_time_s'])))
    return table


def event_reductions(off: Mapping[str, Any], run: Mapping[str, Any]
                     ) -> list[tuple[str, float, float, float]]:
    """Per event, paired by index (repeated names work): name, time, reductions in %.

    Returns:
        ``(name, t_s, overshoot reduction %, settling reduction %)`` in event order.
    """
    rows = []
    for ev_off, ev_run in zip(off['events'], run['events'], strict=False):
        rows.append((ev_off['name'], float(ev_off['t_s']),
                     _relative_reduction(ev_off['overshoot_pct'], ev_run['overshoot_pct']),
                     _relative_reduction(ev_off['settling_time_s'], ev_run['settling_time_s'])))
    return rows


def reductions(off: Mapping[str, Any], run: Mapping[str, Any]
               ) -> dict[str, tuple[float, float]]:
    """{event: (overshoot reduction %, settling reduction %)} of ``run`` against ``off``."""
    before = event_table(off)
    after = event_table(run)
    return {name: (_relative_reduction(before[name][0], after[name][0]),
                   _relative_reduction(before[name][1], after[name][1]))
            for name in before if name in after}


def final_shift_m(off: Mapping[str, Any], run: Mapping[str, Any]) -> float:
    """|final position of ``run`` - final position of ``off``| (m)."""
    return abs(float(run['final_position_m']) - float(off['final_position_m']))


def objective(off: Mapping[str, Any], run: Mapping[str, Any],
              *, targets: Mapping[str, tuple[float, float]] | None = None) -> float:
    """Cost of a run against ``off`` on the same valve (lower is better).

    ``-0.5 mean(capped reductions) + 5 mean(shortfall against the paper's reductions)
    + 20 per mm of final shift beyond 5 mm + 200 x fraction of samples whose unclipped valve
    demand leaves [-1, 1]``; the reductions are those of overshoot and settling at the events
    named in ``targets`` (default: the paper's four, with the paper's reductions).
    """
    goal = PAPER_REDUCTIONS if targets is None else targets
    red = reductions(off, run)
    gains: list[float] = []
    shortfall: list[float] = []
    for name, (target_os, target_ts) in goal.items():
        got_os, got_ts = (max(v, _REDUCTION_FLOOR) for v in red.get(name, (-100.0, -100.0)))
        gains += [min(got_os, _REDUCTION_CAP), min(got_ts, _REDUCTION_CAP)]
        shortfall += [max(0.0, target_os - got_os), max(0.0, target_ts - got_ts)]
    cost = -_W_REWARD * float(np.mean(gains)) + _W_SHORTFALL * float(np.mean(shortfall))
    cost += _W_SHIFT * max(0.0, (final_shift_m(off, run) - FINAL_SHIFT_LIMIT_M) * 1e3)
    cost += _W_SATURATION * float(run.get('saturated_fraction', 0.0))
    if float(run['max_abs_valve_command']) > 1.0:
        cost += 1e3
    if int(run.get('fallback_samples', 0)) > 0:
        cost += 10.0
    return cost


@dataclass(frozen=True, kw_only=True)
class Evaluation:
    """A candidate's run, its ``off`` reference and its score."""

    knobs: Knobs
    summary: dict[str, Any]
    off_summary: dict[str, Any]
    ranges: NormalisationRanges | None
    cost: float

    def reductions(self) -> dict[str, tuple[float, float]]:
        """{event: (overshoot reduction %, settling reduction %)} against ``off``."""
        return reductions(self.off_summary, self.summary)

    def final_shift_m(self) -> float:
        """|final position - off's final position| (m)."""
        return final_shift_m(self.off_summary, self.summary)

    def targets_met(self) -> dict[str, tuple[bool, bool]]:
        """{event: (overshoot target met, settling target met)} against the paper."""
        red = self.reductions()
        return {name: (red.get(name, (-1e9, 0))[0] >= target[0] - 1e-9,
                       red.get(name, (0, -1e9))[1] >= target[1] - 1e-9)
                for name, target in PAPER_REDUCTIONS.items()}

    def row(self) -> str:
        """Overshoot and settling reductions at the four events, shift, cost: one line."""
        red = self.reductions()
        os_part = ' / '.join(f'{red.get(n, (math.nan, math.nan))[0]:5.1f}' for n in EVENT_NAMES)
        ts_part = ' / '.join(f'{red.get(n, (math.nan, math.nan))[1]:5.1f}' for n in EVENT_NAMES)
        return (f'{self.knobs.short():62s} | {os_part} | {ts_part} | '
                f'{1e3 * self.final_shift_m():5.1f} mm | {self.cost:7.2f}')


@dataclass(frozen=True, kw_only=True)
class OffReference:
    """What a candidate needs of its ``off`` run: the summary."""

    summary: dict[str, Any]


def off_reference(setup: LoopSetup, knobs: Knobs, *, scenario: Scenario | None = None
                  ) -> OffReference:
    """Run ``off`` on the candidate's valve (same headroom and high-pass) and keep its results."""
    ref_knobs = off_knobs(knobs)
    record = run_knobs(setup, ref_knobs, scenario=scenario)
    return OffReference(
        summary=run_summary(record, mode='off', command_headroom=ref_knobs.command_headroom))


def evaluate(setup: LoopSetup, knobs: Knobs, *, off: OffReference | None = None,
             scenario: Scenario | None = None, ranges: NormalisationRanges | None = None,
             ) -> Evaluation:
    """Run ``knobs`` (and its ``off`` reference unless given) and score the run.

    Args:
        setup: Scenario and base parameters.
        knobs: The candidate.
        off: Its ``off`` reference (same valve, headroom, high-pass); run here if None.
        scenario: Overrides ``setup.scenario`` (generalisation cases).
        ranges: Normalisation ranges; default the estimator file's times
            ``knobs.range_scale``.
    """
    ref = off if off is not None else off_reference(setup, knobs, scenario=scenario)
    use_ranges = ranges if ranges is not None else setup.shipped_ranges(knobs.range_scale)
    if knobs.mode == 'off':
        summary = ref.summary
    else:
        record = run_knobs(setup, knobs, ranges=use_ranges, scenario=scenario)
        summary = run_summary(record, mode=knobs.mode, command_headroom=knobs.command_headroom)
    return Evaluation(knobs=knobs, summary=summary, off_summary=ref.summary, ranges=use_ranges,
                      cost=objective(ref.summary, summary))


# ---------------------------------------------------------------------------------- search
@dataclass(frozen=True, kw_only=True)
class Dimension:
    """One searched knob: grid values (signs included), bounds and the initial compass step."""

    name: str
    grid: tuple[float, ...]
    low: float
    high: float
    step: float


@dataclass(frozen=True, kw_only=True)
class SearchSpace:
    """The dimensions for one mode and the fixed knobs they modify."""

    @staticmethod
    def point_of(knobs: Knobs) -> dict[str, float]:
        """The search coordinates of ``knobs`` (inverse of :meth:`knobs` for either mode)."""
        point = {'kp_fixed': knobs.kp_fixed, 'kd_fixed': knobs.kd_fixed,
                 'kp_max': knobs.kp_max, 'kd_max': knobs.kd_max,
                 'kp_ratio': knobs.kp_min / knobs.kp_max if knobs.kp_max else 0.0,
                 'kd_ratio': knobs.kd_min / knobs.kd_max if knobs.kd_max else 0.0,
                 'range_scale': knobs.range_scale,
                 'command_headroom': knobs.command_headroom,
                 'highpass_cutoff_rad_s': knobs.highpass_cutoff_rad_s,
                 'correction_limit': knobs.correction_limit}
        return point

    mode: str
    dimensions: tuple[Dimension, ...]
    fixed: Mapping[str, float] = field(default_factory=dict)

    def knobs(self, values: Mapping[str, float]) -> Knobs:
        """Turn a point into :class:`Knobs` (fuzzy ranges: ``*_ratio`` = min / max)."""
        merged = {**self.fixed, **values}
        if self.mode == 'fuzzy_pd':
            kp_max = merged.pop('kp_max', 0.0)
            kd_max = merged.pop('kd_max', 0.0)
            kp_ratio = merged.pop('kp_ratio', 0.0)
            kd_ratio = merged.pop('kd_ratio', 0.0)
            merged.update(kp_max=kp_max, kp_min=kp_ratio * kp_max,
                          kd_max=kd_max, kd_min=kd_ratio * kd_max)
        return Knobs(mode=self.mode, **merged)


def default_search_space(mode: str) -> SearchSpace:
    """The documented search ranges (docs/tuning.md) for ``pd`` or ``fuzzy_pd``.

    Grid: both signs of the gains (the authority experiments found damping only with negative
    ones), log-spaced magnitudes, headroom 0.8 (prototype: 0.7-0.9); the compass then moves
    every dimension inside its bounds: headroom 0.6-1.0, high-pass 5-60 rad/s (the boom mode
    is ~100 rad/s), the fuzzy ranges' min/max ratios 0-1 and the normalisation-range scale
    0.1-3, the correction limit 0.05-1. The grid is small because one candidate costs two to
    three 15 s runs.
    """
    common = (
        Dimension(name='correction_limit', grid=(1.0,), low=0.05, high=1.0, step=0.2),
        Dimension(name='command_headroom', grid=(0.8,), low=0.6, high=1.0, step=0.1),
        Dimension(name='highpass_cutoff_rad_s', grid=(20.0,), low=5.0, high=60.0, step=10.0),
    )
    gains: tuple[Dimension, ...]
    if mode == 'pd':
        gains = (
            Dimension(name='kd_fixed', grid=(-6.0, -3.0, -1.5, 3.0), low=-40.0, high=40.0,
                      step=1.0),
            Dimension(name='kp_fixed', grid=(-200.0, -100.0, 50.0), low=-800.0, high=800.0,
                      step=50.0),
        )
        return SearchSpace(mode=mode, dimensions=gains + common)
    if mode == 'fuzzy_pd':
        gains = (
            Dimension(name='kd_max', grid=(-6.0, -3.0, -1.5, 3.0), low=-40.0, high=40.0,
                      step=1.0),
            Dimension(name='kp_max', grid=(-200.0, -100.0, 50.0), low=-800.0, high=800.0,
                      step=50.0),
            Dimension(name='kd_ratio', grid=(0.0,), low=0.0, high=1.0, step=0.25),
            Dimension(name='kp_ratio', grid=(0.0,), low=0.0, high=1.0, step=0.25),
            Dimension(name='range_scale', grid=(1.0,), low=0.1, high=3.0, step=0.3),
        )
        return SearchSpace(mode=mode, dimensions=gains + common)
    raise ValueError(f'mode: the search tunes pd or fuzzy_pd, got {mode!r}')


@dataclass(frozen=True, kw_only=True)
class SearchResult:
    """The best candidate and everything evaluated on the way (in evaluation order)."""

    mode: str
    best: Evaluation
    history: tuple[Evaluation, ...]
    elapsed_s: float
    stopped_by_time: bool


def _evaluate_point(args: tuple[LoopSetup, Knobs, OffReference]) -> Evaluation:
    setup, knobs, off = args
    return evaluate(setup, knobs, off=off)


def _off_point(args: tuple[LoopSetup, Knobs]) -> OffReference:
    setup, knobs = args
    return off_reference(setup, knobs)


def _map(function: Callable[[Any], Any], jobs: Sequence[Any], workers: int) -> list[Any]:
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
            return list(pool.map(function, jobs))
    return [function(job) for job in jobs]


def _valid(space: SearchSpace, values: Mapping[str, float]) -> bool:
    try:
        space.knobs(values)
    except ValueError:
        return False
    return True


def search(setup: LoopSetup, space: SearchSpace, *, time_budget_s: float = 600.0,
           workers: int = 1, refine_from: int = 2, min_step_fraction: float = 0.125,
           starts: Sequence[Mapping[str, float]] = (), use_grid: bool = True,
           log: Callable[[str], None] | None = None) -> SearchResult:
    """Grid, then compass refinement of the best ``refine_from`` grid points, within a time box.

    Deterministic: the grid is the Cartesian product of every dimension's ``grid`` values in
    order; the refinement tries +-step on each dimension in order, moves to the best improving
    neighbour, and halves every step when none improves, down to ``min_step_fraction`` of the
    initial step. The time box is checked between batches; the best point so far is returned.

    Args:
        setup: Scenario and base parameters.
        space: The dimensions and fixed knobs.
        time_budget_s: Wall-clock budget (s).
        workers: Processes for evaluating a batch (1 = in this process).
        refine_from: How many of the best grid points start a refinement.
        min_step_fraction: Refinement stops when the steps have shrunk to this fraction.
        starts: Points evaluated before the grid (e.g. the previous best); they compete with
            the grid points for the refinement starts. Missing dimensions take the first grid
            value, values are clipped to the bounds.
        use_grid: False skips the grid: only ``starts`` are evaluated and refined (a warm
            re-tune after a small change of the plant).
        log: Called with one line per evaluation (e.g. ``print``).
    """
    started = time.monotonic()
    history: list[Evaluation] = []
    seen: dict[tuple[tuple[str, float], ...], Evaluation] = {}
    offs: dict[tuple[float, float], OffReference] = {}
    say = log if log is not None else _LOG.info
    timed_out = False

    def key_of(values: Mapping[str, float]) -> tuple[tuple[str, float], ...]:
        return tuple(sorted((k, round(v, 9)) for k, v in values.items()))

    def run_batch(points: Sequence[dict[str, float]]) -> list[Evaluation]:
        nonlocal timed_out
        todo = [p for p in points if key_of(p) not in seen and _valid(space, p)]
        todo = list({key_of(p): p for p in todo}.values())
        if time.monotonic() - started > time_budget_s:
            timed_out = True
            return [seen[key_of(p)] for p in points if key_of(p) in seen]
        candidates = [space.knobs(p) for p in todo]
        missing = list({(k.command_headroom, k.highpass_cutoff_rad_s): k for k in candidates
                        if (k.command_headroom, k.highpass_cutoff_rad_s) not in offs}.items())
        for (ref_key, _), ref in zip(missing, _map(_off_point, [(setup, k) for _, k in missing],
                                                   workers), strict=True):
            offs[ref_key] = ref
        jobs = [(setup, k, offs[(k.command_headroom, k.highpass_cutoff_rad_s)])
                for k in candidates]
        results = _map(_evaluate_point, jobs, workers)
        for point, result in zip(todo, results, strict=True):
            seen[key_of(point)] = result
            history.append(result)
            say(f'[{time.monotonic() - started:6.0f} s] {result.row()}')
        return [seen[key_of(p)] for p in points if key_of(p) in seen]

    names = [d.name for d in space.dimensions]
    seeds = [{d.name: float(np.clip(start.get(d.name, d.grid[0]), d.low, d.high))
              for d in space.dimensions} for start in starts]
    grid = seeds + ([dict(zip(names, combo, strict=True))
                     for combo in itertools.product(*(d.grid for d in space.dimensions))]
                    if use_grid or not seeds else [])
    # Evaluate the grid in chunks so the time box is honoured within it too.
    chunk = max(workers, 1) * 2
    for start in range(0, len(grid), chunk):
        run_batch(grid[start:start + chunk])
        if timed_out:
            break
    ranked = sorted(((seen[key_of(p)], p) for p in grid if key_of(p) in seen),
                    key=lambda item: item[0].cost)
    ranked = list({key_of(p): (e, p) for e, p in ranked}.values())
    for _, start_point in ranked[:refine_from]:
        if timed_out:
            break
        _compass(space, dict(start_point), seen=seen, key_of=key_of, run_batch=run_batch,
                 timed_out=lambda: timed_out, min_step_fraction=min_step_fraction)
    best = min(history, key=lambda e: e.cost)
    return SearchResult(mode=space.mode, best=best, history=tuple(history),
                        elapsed_s=time.monotonic() - started, stopped_by_time=timed_out)


def _compass(space: SearchSpace, point: dict[str, float], *,
             seen: Mapping[tuple[tuple[str, float], ...], Evaluation],
             key_of: Callable[[Mapping[str, float]], tuple[tuple[str, float], ...]],
             run_batch: Callable[[Sequence[dict[str, float]]], list[Evaluation]],
             timed_out: Callable[[], bool], min_step_fraction: float) -> None:
    steps = {d.name: d.step for d in space.dimensions}
    dims = {d.name: d for d in space.dimensions}
    current = seen[key_of(point)]
    while not timed_out():
        neighbours = []
        for name, dim in dims.items():
            for sign in (1.0, -1.0):
                value = float(np.clip(point[name] + sign * steps[name], dim.low, dim.high))
                if value != point[name]:
                    neighbours.append({**point, name: value})
        results = run_batch(neighbours)
        better = [r for r in results if r.cost < current.cost - 1e-9]
        if better:
            best = min(better, key=lambda r: r.cost)
            point = next(p for p in neighbours if key_of(p) in seen and seen[key_of(p)] is best)
            current = best
            continue
        if all(steps[n] <= dims[n].step * min_step_fraction + 1e-12 for n in dims):
            return
        steps = {n: s / 2.0 for n, s in steps.items()}


# ---------------------------------------------------------------------------------- output
def _fmt(value: float) -> str:
    text = f'{value + 0.0:.6g}'  # + 0.0 turns -0.0 into 0.0
    return text if any(c in text for c in '.e') else f'{text}.0'


def render_controller_file(best: Mapping[str, Evaluation], *, provenance: Iterable[str],
                           base: ControllerParams | None = None,
                           shipped_mode: str = 'fuzzy_pd') -> str:
    """A ``controller_node`` parameter file with the searched values and their source.

    Args:
        best: ``{'pd': evaluation, 'fuzzy_pd': evaluation}`` (either may be missing: the
            base's values are kept for it). Their headrooms must agree when both are given.
        provenance: Comment lines (command, plant file, date, budget).
        base: Values not searched (stale timeout, correction limit); default the shipped file.
        shipped_mode: The mode the file selects.

    Raises:
        ValueError: The two evaluations use different headrooms.
    """
    params = base if base is not None else load_controller_params()
    fuzzy = best.get('fuzzy_pd')
    fixed = best.get('pd')
    headrooms = {e.knobs.command_headroom for e in (fuzzy, fixed) if e is not None}
    if len(headrooms) > 1:
        raise ValueError('command_headroom: pd and fuzzy_pd were tuned to different headrooms '
                         f'{sorted(headrooms)}; tune them on one valve')
    limits = {e.knobs.correction_limit for e in (fuzzy, fixed) if e is not None}
    if len(limits) > 1:
        raise ValueError('correction_limit: pd and fuzzy_pd were tuned to different limits '
                         f'{sorted(limits)}; the file holds one')
    headroom = headrooms.pop() if headrooms else params.command_headroom

    def source(evaluation: Evaluation | None, mode: str) -> str:
        if evaluation is None:
            return f'not searched here (kept from the previous file) for {mode}'
        red = evaluation.reductions()
        os_ = '/'.join(f'{red[n][0]:.0f}' for n in EVENT_NAMES if n in red)
        ts_ = '/'.join(f'{red[n][1]:.0f}' for n in EVENT_NAMES if n in red)
        return (f'boomstab tune --mode {mode} (cost {evaluation.cost:.2f}; reductions vs off '
                f'on the same valve at 2/5/10/12 s: overshoot {os_} %, settling {ts_} %)')

    fz = fuzzy.knobs if fuzzy is not None else None
    fx = fixed.knobs if fixed is not None else None
    fz_src = source(fuzzy, 'fuzzy_pd')
    fx_src = source(fixed, 'pd')
    lines = ['# Parameters of boomstab_controller\'s controller_node (ControllerParams in '
             'core/params.py).',
             '# Gains act on the estimator\'s physical high-passed x_error (m) and dx_error '
             '(m/s): kp in 1/m, kd in s/m.',
             '# Written by `boomstab tune` (boomstab_bringup/tuning.py, docs/tuning.md):']
    lines += [f'#   {line}' for line in provenance]
    lines += [
        '# Key /**/controller_node: any namespace (rcl reads a bare key as the root one).',
        '/**/controller_node:',
        '  ros__parameters:',
        f'    mode: {shipped_mode}  # - ; off | pd | fuzzy_pd. Source: seed Section 5 '
        '(fuzzy gain-scheduled PD)',
        f'    kp_min: {_fmt(fz.kp_min if fz else params.kp_min)}  # 1/m ; Kp at K\'p = 0. '
        f'Source: {fz_src}',
        f'    kp_max: {_fmt(fz.kp_max if fz else params.kp_max)}  # 1/m ; Kp at K\'p = 1. '
        f'Source: {fz_src}',
        f'    kd_min: {_fmt(fz.kd_min if fz else params.kd_min)}  # s/m ; Kd at K\'d = 0. '
        f'Source: {fz_src}',
        f'    kd_max: {_fmt(fz.kd_max if fz else params.kd_max)}  # s/m ; Kd at K\'d = 1. '
        f'Source: {fz_src}',
        f'    kp_fixed: {_fmt(fx.kp_fixed if fx else params.kp_fixed)}  # 1/m ; mode pd. '
        f'Source: {fx_src}',
        f'    kd_fixed: {_fmt(fx.kd_fixed if fx else params.kd_fixed)}  # s/m ; mode pd. '
        f'Source: {fx_src}',
        f'    command_headroom: {_fmt(headroom)}  # - ; operator 100 % -> this fraction of a '
        'valve sized up by 1/headroom (boomstab compare/tune size it, docs/tuning.md). Source: '
        f'boomstab tune, both modes on one valve; {fz_src}',
        f'    correction_limit: {_fmt(fz.correction_limit if fz else params.correction_limit)}'
        f'  # - ; max |correction| as valve fraction, both modes. Source: {fz_src}',
        f'    stale_timeout_s: {_fmt(params.stale_timeout_s)}  # s ; inputs older/newer than '
        'this fall back. Source: reasoning: 5 control periods of 1 ms (not searched)',
    ]
    return '\n'.join(lines) + '\n'


def render_estimator_overlay(evaluation: Evaluation, *, provenance: Iterable[str]) -> str:
    """An ``estimator_node`` overlay with the searched high-pass and normalisation ranges.

    ``operator_to_valve_gain`` and ``valve_max_flow_m3s`` are not written: the tuning code
    derives them from the headroom (:func:`estimator_params_for`), the file describes the
    rig's valve at headroom 1.
    """
    knobs = evaluation.knobs
    lines = ['# Estimator values found by `boomstab tune` (overlay on estimator_node.yaml).']
    lines += [f'#   {line}' for line in provenance]
    lines += ['/**/estimator_node:', '  ros__parameters:',
              f'    highpass_cutoff_rad_s: {_fmt(knobs.highpass_cutoff_rad_s)}  # rad/s, '
              f'boomstab tune --mode {knobs.mode}']
    if evaluation.ranges is not None:
        for name, value in dataclasses.asdict(evaluation.ranges).items():
            unit = 'm' if name.startswith('x_') else 'm/s'
            lines.append(f'    {name}: {value!r}  # {unit}, estimator file value x '
                         f'{knobs.range_scale:.4g} (boomstab tune range_scale)')
    return '\n'.join(lines) + '\n'


def default_workers() -> int:
    """Processes to use: 1, or 2 on a machine with more than 2 cores idle (reasoning)."""
    return 2 if (os.cpu_count() or 1) > 2 else 1


# ------------------------------------------------------------------------------- authority
#: The authority experiments (docs/tuning.md): what gives the correction authority over the
#: boom. Each is scored against ``off`` on its own valve (same headroom and high-pass).
AUTHORITY_VARIANTS: Final = (
    ('seed scheme as written: positive gains, high-pass 10, no headroom',
     Knobs(mode='fuzzy_pd', kp_max=100.0, kd_max=5.0, highpass_cutoff_rad_s=10.0)),
    ('fuzzy, negative gains, high-pass 20, no headroom',
     Knobs(mode='fuzzy_pd', kp_max=-100.0, kd_max=-10.0, highpass_cutoff_rad_s=20.0)),
    ('fuzzy, negative gains, high-pass 20, headroom 0.8',
     Knobs(mode='fuzzy_pd', kp_max=-100.0, kd_max=-10.0, command_headroom=0.8)),
    ('fixed PD kd -3, high-pass 20, no headroom', Knobs(mode='pd', kd_fixed=-3.0)),
    ('fixed PD kd +3 (positive), headroom 0.8',
     Knobs(mode='pd', kd_fixed=3.0, command_headroom=0.8)),
    ('fixed PD kd -3, headroom 0.9', Knobs(mode='pd', kd_fixed=-3.0, command_headroom=0.9)),
    ('fixed PD kd -3, headroom 0.8', Knobs(mode='pd', kd_fixed=-3.0, command_headroom=0.8)),
    ('fixed PD kd -3, headroom 0.7', Knobs(mode='pd', kd_fixed=-3.0, command_headroom=0.7)),
    ('fixed PD kd -3, headroom 0.8, high-pass 10',
     Knobs(mode='pd', kd_fixed=-3.0, command_headroom=0.8, highpass_cutoff_rad_s=10.0)),
    ('fixed PD kd -3, headroom 0.8, high-pass 40',
     Knobs(mode='pd', kd_fixed=-3.0, command_headroom=0.8, highpass_cutoff_rad_s=40.0)),
    ('fixed PD kp -100 only (no D), headroom 0.8',
     Knobs(mode='pd', kp_fixed=-100.0, command_headroom=0.8)),
    ('fixed PD kp -100, kd -3, headroom 0.8',
     Knobs(mode='pd', kp_fixed=-100.0, kd_fixed=-3.0, command_headroom=0.8)),
    ('fixed PD kp -100, kd -3, headroom 0.8, correction limit 0.2',
     Knobs(mode='pd', kp_fixed=-100.0, kd_fixed=-3.0, command_headroom=0.8,
           correction_limit=0.2)),
)


def evaluate_many(setup: LoopSetup, candidates: Sequence[Knobs], *, workers: int = 1
                  ) -> list[Evaluation]:
    """Evaluate candidates, running each distinct ``off`` reference once."""
    keys = {(k.command_headroom, k.highpass_cutoff_rad_s): k for k in candidates}
    refs = dict(zip(keys, _map(_off_point, [(setup, k) for k in keys.values()], workers),
                    strict=True))
    jobs = [(setup, k, refs[(k.command_headroom, k.highpass_cutoff_rad_s)]) for k in candidates]
    return list(_map(_evaluate_point, jobs, workers))


def authority_markdown(rows: Sequence[tuple[str, Evaluation]]) -> str:
    """The evidence table: per variant the 8 reductions, the final shift and saturation."""
    paper_os = ' / '.join(f'{PAPER_REDUCTIONS[n][0]:.0f}' for n in EVENT_NAMES)
    paper_ts = ' / '.join(f'{PAPER_REDUCTIONS[n][1]:.0f}' for n in EVENT_NAMES)
    lines = ['| variant | overshoot reduction % (2 / 5 / 10 / 12 s) | settling reduction % '
             '| final shift (mm) | saturated (%) |', '|---|---|---|---|---|',
             f'| paper (targets) | {paper_os} | {paper_ts} | < 5 | - |']
    for label, evaluation in rows:
        red = evaluation.reductions()
        os_ = ' / '.join(f'{max(red[n][0], -999):.0f}' for n in EVENT_NAMES if n in red)
        ts_ = ' / '.join(f'{max(red[n][1], -999):.0f}' for n in EVENT_NAMES if n in red)
        sat = 100.0 * float(evaluation.summary.get('saturated_fraction', 0.0))
        lines.append(f'| {label} | {os_} | {ts_} | {1e3 * evaluation.final_shift_m():.1f} | '
                     f'{sat:.1f} |')
    lines.append('')
    lines.append('Reductions below -999 % are shown as -999 (the run did not settle, or '
                 'P_final was near zero).')
    return '\n'.join(lines)
