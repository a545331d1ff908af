"""Closed-loop experiments: one candidate setting (:class:`Knobs`) run and scored.

Everything here chains the real cores through :func:`boomstab_lab.closed_loop.
run_closed_loop` (plant -> estimator -> controller), so a tuned parameter set behaves the same
in ``boomstab sim``, ``boomstab compare`` and the nodes. :class:`LoopSetup` holds the fixed
parts (scenario, parameter files), :func:`run_knobs` runs one candidate, :func:`evaluate`
scores it against ``off`` on the same machine (:mod:`.objective`), and the authority
experiments (:data:`AUTHORITY_VARIANTS`) are the evidence docs/tuning.md cites.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np

from boomstab_controller.core import Controller, ControllerParams, load_controller_params
from boomstab_controller.core.params import CONTROLLER_MODES
from boomstab_estimator.core import Estimator, EstimatorParams, load_estimator_params
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.objective import (
    PAPER_REDUCTIONS,
    final_shift_m,
    never_worse_violations,
    reductions,
    suite_cost_terms,
)
from boomstab_sim.core.metrics import command_events, end_stop_flags
from boomstab_sim.core.paper import EVENT_NAMES
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.run_record import RunRecord, summary_metrics
from boomstab_sim.core.scenario import Scenario, load_scenario, paper_scenario_path, scenario_dir

__all__ = [
    'AUTHORITY_VARIANTS',
    'SUITES',
    'Evaluation',
    'Knobs',
    'LoopSetup',
    'OffReference',
    'authority_markdown',
    'controller_params_for',
    'estimator_params_for',
    'evaluate',
    'evaluate_many',
    'evaluate_point',
    'map_jobs',
    'off_key',
    'off_knobs',
    'off_point',
    'off_reference',
    'pre_start_pressures',
    'run_knobs',
    'run_summary',
    'suite_paths',
]


#: The shipped suites (boomstab_sim/config/scenarios): the training suite is what
#: ``boomstab tune`` scores, the evaluation suite what ``boomstab compare --suite`` reports;
#: their files are disjoint (the evaluation files are never read by the search).
SUITES: Final = {'training': ('paper.yaml', 'train_*.yaml'), 'evaluation': ('eval_*.yaml',)}


def suite_paths(name: str) -> list[Path]:
    """The scenario files of a shipped suite, in a fixed order (``paper.yaml`` first).

    Raises:
        ValueError: Unknown suite name.
    """
    if name not in SUITES:
        raise ValueError(f'suite: must be one of {", ".join(SUITES)}, got {name!r}')
    folder = scenario_dir()
    paths: list[Path] = []
    for pattern in SUITES[name]:
        paths += sorted(p for p in folder.glob(pattern) if p not in paths)
    return paths


@dataclass(frozen=True, kw_only=True)
class Knobs:
    """One candidate setting of everything the search may change.

    Attributes:
        mode: ``'off'``, ``'pd'``, ``'fuzzy_pd'`` or ``'pressure_feedback'``.
        kp_fixed: Kp of mode pd, 1/m (signed).
        kd_fixed: Kd of mode pd, s/m (signed).
        kp_min: Kp at K'_p = 0, 1/m (fuzzy_pd).
        kp_max: Kp at K'_p = 1, 1/m (fuzzy_pd), ``|kp_max| >= |kp_min|``, same sign.
        kd_min: Kd at K'_d = 0, s/m (fuzzy_pd).
        kd_max: Kd at K'_d = 1, s/m (fuzzy_pd).
        x_error_norm_scale: The fuzzy scheduler sees ``clip(x_error_norm_scale * x_error_norm)``.
        dx_error_norm_scale: Likewise for ``dx_error_norm``.
        pressure_feedback_gain: Mode pressure_feedback: valve fraction per Pa of high-passed load
            pressure (signed).
        pressure_feedback_corner_rad_s: Its high-pass corner (rad/s).
        command_headroom: The operator mapping: operator 100 % -> this fraction of the valve,
            (0, 1], in every mode (``off`` too), the valve itself unchanged.
        highpass_cutoff_rad_s: The estimator's high-pass on x_error (rad/s); None: the
            estimator file's.
        correction_limit: Largest |correction| (valve fraction), (0, 2].
        correction_lowpass_rad_s: First-order low-pass on the correction (rad/s, 0 = none).
        gate_enabled, gate_extend_delay_s, gate_retract_delay_s, gate_fade_s,
        gate_ring_threshold_m, gate_stop_max_s: The correction's gate
            (``boomstab_controller.core.gate``); None: the controller file's value.
    """

    mode: str
    kp_fixed: float = 0.0
    kd_fixed: float = 0.0
    kp_min: float = 0.0
    kp_max: float = 0.0
    kd_min: float = 0.0
    kd_max: float = 0.0
    x_error_norm_scale: float = 1.0
    dx_error_norm_scale: float = 1.0
    pressure_feedback_gain: float = 0.0
    pressure_feedback_corner_rad_s: float = 50.0
    command_headroom: float = 1.0
    highpass_cutoff_rad_s: float | None = None
    correction_limit: float = 1.0
    correction_lowpass_rad_s: float = 0.0
    gate_enabled: bool | None = None
    gate_extend_delay_s: float | None = None
    gate_retract_delay_s: float | None = None
    gate_fade_s: float | None = None
    gate_ring_threshold_m: float | None = None
    gate_stop_max_s: float | None = None

    def gate_changes(self) -> dict[str, Any]:
        """The gate fields this candidate sets (the rest are the controller file's)."""
        return {name: getattr(self, name) for name in _GATE_FIELDS
                if getattr(self, name) is not None}

    def __post_init__(self) -> None:
        if self.mode not in CONTROLLER_MODES:
            raise ValueError(f'mode: must be one of {", ".join(CONTROLLER_MODES)}, got '
                             f'{self.mode!r}')
        if not 0.0 < self.command_headroom <= 1.0:
            raise ValueError(f'command_headroom: must be in (0, 1], got {self.command_headroom}')
        if self.highpass_cutoff_rad_s is not None and not self.highpass_cutoff_rad_s > 0.0:
            raise ValueError('highpass_cutoff_rad_s: must be > 0')
        if not 0.0 < self.correction_limit <= 2.0:
            raise ValueError('correction_limit: must be in (0, 2]')
        if not (0.0 < self.x_error_norm_scale <= 100.0
                and 0.0 < self.dx_error_norm_scale <= 100.0):
            raise ValueError('x_error_norm_scale, dx_error_norm_scale: must be in (0, 100]')
        if not self.pressure_feedback_corner_rad_s > 0.0:
            raise ValueError('pressure_feedback_corner_rad_s: must be > 0')
        for name in _GATE_FIELDS[1:]:
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'{name}: must be finite and >= 0')

    def short(self) -> str:
        """A one-line description for tables."""
        common = f'h={self.command_headroom:.2f}'
        if self.highpass_cutoff_rad_s is not None:
            common += f' hp={self.highpass_cutoff_rad_s:.0f}'
        if self.correction_limit != 1.0:
            common += f' lim={self.correction_limit:.2f}'
        if self.correction_lowpass_rad_s > 0.0:
            common += f' lp={self.correction_lowpass_rad_s:.0f}'
        if self.gate_enabled is False:
            common += ' ungated'
        elif self.gate_changes():
            common += (f' gate {1e3 * (self.gate_retract_delay_s or 0.0):.0f}ms/'
                       f'{1e3 * (self.gate_ring_threshold_m or 0.0):.2f}mm/'
                       f'{self.gate_stop_max_s or 0.0:.2f}s')
        if self.mode == 'pd':
            return f'pd kp={self.kp_fixed:.4g} kd={self.kd_fixed:.4g} {common}'
        if self.mode == 'fuzzy_pd':
            return (f'fuzzy kp={self.kp_min:.4g}..{self.kp_max:.4g} '
                    f'kd={self.kd_min:.4g}..{self.kd_max:.4g} '
                    f'norm x{self.x_error_norm_scale:.2g}/x{self.dx_error_norm_scale:.2g} '
                    f'{common}')
        if self.mode == 'pressure_feedback':
            return (f'pf {1e5 * self.pressure_feedback_gain:.4g}/bar corner '
                    f'{self.pressure_feedback_corner_rad_s:.0f} rad/s {common}')
        return f'off {common}'


_GATE_FIELDS: Final = ('gate_enabled', 'gate_extend_delay_s', 'gate_retract_delay_s',
                       'gate_fade_s', 'gate_ring_threshold_m', 'gate_stop_max_s')


def off_knobs(knobs: Knobs) -> Knobs:
    """The conventional machine a candidate is compared with: same operator mapping, filter."""
    return Knobs(mode='off', command_headroom=knobs.command_headroom,
                 highpass_cutoff_rad_s=knobs.highpass_cutoff_rad_s)


def _off_key(knobs: Knobs) -> tuple[float, float | None]:
    # The off run's plant sees only the mapped operator command: the estimator's high-pass
    # changes none of off's summary, so candidates that differ only in it share their off runs.
    return (knobs.command_headroom, None)


@dataclass(frozen=True, kw_only=True)
class LoopSetup:
    """The fixed parts of a tuning run: the cases and the base parameter sets.

    Attributes:
        scenario: The headline case (the first of ``cases``; the paper's by default).
        plant_params: Base plant parameters (the shipped file unless told otherwise).
        estimator_params: Base estimator parameters (the shipped file).
        controller_params: Base controller parameters (stale timeout, correction limit).
        cases: Every case a candidate is scored on (default: ``scenario`` alone).
    """

    scenario: Scenario
    plant_params: PlantParams
    estimator_params: EstimatorParams
    controller_params: ControllerParams
    cases: tuple[Scenario, ...] = ()

    def __post_init__(self) -> None:
        if not self.cases:
            object.__setattr__(self, 'cases', (self.scenario,))

    @classmethod
    def load(cls, scenario_path: str | Path | None = None, *,
             suite: str | None = None,
             plant_params_path: str | Path | None = None,
             estimator_params_path: str | Path | None = None,
             estimator_overlays: Sequence[str | Path] = (),
             controller_params_path: str | Path | None = None) -> LoopSetup:
        """The setup from files (each default: the shipped one; scenario: the paper's).

        ``suite`` (``'training'`` or ``'evaluation'``) scores every case of that shipped
        suite; the headline scenario is then its first case unless ``scenario_path`` is given.
        """
        cases: tuple[Scenario, ...] = ()
        if suite is not None:
            cases = tuple(load_scenario(path) for path in suite_paths(suite))
        if scenario_path is not None or not cases:
            headline = load_scenario(scenario_path if scenario_path is not None
                                     else paper_scenario_path())
        else:
            headline = cases[0]
        return cls(
            scenario=headline, cases=cases,
            plant_params=load_plant_params(plant_params_path),
            estimator_params=load_estimator_params(estimator_params_path,
                                                   overlays=tuple(estimator_overlays)),
            controller_params=load_controller_params(controller_params_path))

    def shipped_knobs(self, mode: str) -> Knobs:
        """The knobs the parameter files hold, for ``mode``."""
        c = self.controller_params
        return Knobs(mode=mode, kp_fixed=c.kp_fixed, kd_fixed=c.kd_fixed, kp_min=c.kp_min,
                     kp_max=c.kp_max, kd_min=c.kd_min, kd_max=c.kd_max,
                     x_error_norm_scale=c.x_error_norm_scale,
                     dx_error_norm_scale=c.dx_error_norm_scale,
                     pressure_feedback_gain=c.pressure_feedback_gain,
                     pressure_feedback_corner_rad_s=c.pressure_feedback_corner_rad_s,
                     command_headroom=c.command_headroom, correction_limit=c.correction_limit,
                     correction_lowpass_rad_s=c.correction_lowpass_rad_s,
                     **{name: getattr(c, name) for name in _GATE_FIELDS})


def estimator_params_for(base: EstimatorParams, knobs: Knobs) -> EstimatorParams:
    """The estimator told the operator mapping (and the high-pass, when the knobs set one).

    The valve is the plant file's: only ``operator_to_valve_gain`` follows the headroom, so
    ``x_ideal`` (Eq. 35) asks for the flow the operator's command gives on this machine.
    """
    changes: dict[str, Any] = {'operator_to_valve_gain': knobs.command_headroom}
    if knobs.highpass_cutoff_rad_s is not None:
        changes['highpass_cutoff_rad_s'] = knobs.highpass_cutoff_rad_s
    return dataclasses.replace(base, **changes)


def controller_params_for(base: ControllerParams, knobs: Knobs) -> ControllerParams:
    """``base`` with the knobs' mode, gains, normalisation scales and operator mapping."""
    return dataclasses.replace(
        base, mode=knobs.mode, kp_fixed=knobs.kp_fixed, kd_fixed=knobs.kd_fixed,
        kp_min=knobs.kp_min, kp_max=knobs.kp_max, kd_min=knobs.kd_min, kd_max=knobs.kd_max,
        x_error_norm_scale=knobs.x_error_norm_scale, dx_error_norm_scale=knobs.dx_error_norm_scale,
        pressure_feedback_gain=knobs.pressure_feedback_gain,
        pressure_feedback_corner_rad_s=knobs.pressure_feedback_corner_rad_s,
        command_headroom=knobs.command_headroom, correction_limit=knobs.correction_limit,
        correction_lowpass_rad_s=knobs.correction_lowpass_rad_s, **knobs.gate_changes())


def run_knobs(setup: LoopSetup, knobs: Knobs, *, scenario: Scenario | None = None,
              dt: float = 1e-3) -> RunRecord:
    """One closed-loop run with these knobs on the machine of the parameter files.

    Args:
        setup: Scenario and base parameters.
        knobs: The candidate.
        scenario: Overrides ``setup.scenario`` (e.g. one case of a suite).
        dt: Control period (s).
    """
    use = scenario if scenario is not None else setup.scenario
    estimator = Estimator(estimator_params_for(setup.estimator_params, knobs))
    controller = Controller(controller_params_for(setup.controller_params, knobs))
    return run_closed_loop(use, plant_params=setup.plant_params, estimator=estimator,
                           controller=controller, dt=dt)


#: Chamber pressures are read this long before each start (s): the trapped chambers' state
#: the next motion starts from (issue 19's ratchet check).
PRE_START_S: Final = 0.01


def pre_start_pressures(record: RunRecord) -> list[list[float]]:
    """``[t_start, P1, P2]`` (s, Pa gauge, truth) 10 ms before every start after the first.

    A start is a change of the operator command from zero; the first starts from the initial
    state, which no controller has touched.
    """
    command = record.scenario.command
    p_atm = record.plant_params.atmospheric_pressure_abs_pa
    starts = [step.t for before, step in itertools.pairwise(command)
              if abs(before.u) <= 1e-12 < abs(step.u)][1:]
    out = []
    for t_start in starts:
        index = min(int(np.searchsorted(record.t, t_start - PRE_START_S)), record.t.size - 1)
        out.append([float(t_start), float(record['p_chamber_piston'][index] - p_atm),
                    float(record['p_chamber_rod'][index] - p_atm)])
    return out


def run_summary(record: RunRecord, *, mode: str, command_headroom: float) -> dict[str, Any]:
    """``summary_metrics`` plus end-stop flags and the controller's saturation and fallbacks.

    Every event gets ``end_stop`` (``boomstab_sim.core.metrics.end_stop_flags`` on the true
    position): a start or stop on an end stop, scored apart from Table 6 (:mod:`.objective`);
    ``pre_start_pressures_pa`` holds :func:`pre_start_pressures` (the ratchet check).

    ``unclipped_demand_max_abs`` is the largest ``|h u_operator + correction|`` before the
    controller clips it to the valve's range; ``saturated_fraction`` the fraction of samples
    where that demand left [-1, 1] (only counted for the controlled modes: in ``off`` the
    operator alone drives the valve).
    """
    summary = summary_metrics(record, controller=mode)
    scenario = record.scenario
    events = command_events([step.t for step in scenario.command],
                            [step.u for step in scenario.command])
    flags = end_stop_flags(record.t, record['position'], events,
                           stroke_m=record.plant_params.stroke_m)
    for event, on_stop in zip(summary['events'], flags, strict=True):
        event['end_stop'] = on_stop
    summary['pre_start_pressures_pa'] = pre_start_pressures(record)
    ctl = record.controller
    if ctl:
        demand = ctl['u_operator'] * command_headroom + ctl['correction']
        summary['unclipped_demand_max_abs'] = float(np.max(np.abs(demand)))
        summary['saturated_fraction'] = (float(np.mean(np.abs(demand) > 1.0 + 1e-12))
                                         if mode != 'off' else 0.0)
        summary['fallback_samples'] = int(np.sum(ctl['fallback'] > 0.5))
    return summary


@dataclass(frozen=True, kw_only=True)
class Evaluation:
    """A candidate's runs over the setup's cases, their ``off`` references and the score.

    ``summary`` and ``off_summary`` are those of the headline case (the first).
    """

    knobs: Knobs
    summaries: tuple[dict[str, Any], ...]
    off_summaries: tuple[dict[str, Any], ...]
    cost: float
    terms: dict[str, float] = dataclasses.field(default_factory=dict)

    def terms_text(self) -> str:
        """The cost's terms (mean over the cases) on one line: ``name value, ...``."""
        return ', '.join(f'{name} {value:+.2f}' for name, value in self.terms.items())

    @property
    def summary(self) -> dict[str, Any]:
        """The headline case's run summary."""
        return self.summaries[0]

    @property
    def off_summary(self) -> dict[str, Any]:
        """The headline case's ``off`` summary."""
        return self.off_summaries[0]

    def reductions(self) -> dict[str, tuple[float, float]]:
        """{event: (overshoot reduction %, settling reduction %)} on the headline case."""
        return reductions(self.off_summary, self.summary)

    def final_shift_m(self) -> float:
        """|final position - off's final position| on the headline case (m)."""
        return final_shift_m(self.off_summary, self.summary)

    def never_worse_violations(self) -> list[str]:
        """Every case, event and metric that is worse than off beyond 2 %."""
        return [f'{run["scenario"]}: {text}'
                for off, run in zip(self.off_summaries, self.summaries, strict=True)
                for text in never_worse_violations(off, run)]

    def targets_met(self) -> dict[str, tuple[bool, bool]]:
        """{event: (overshoot target met, settling target met)} against the paper."""
        red = self.reductions()
        return {name: (red.get(name, (-1e9, 0))[0] >= target[0] - 1e-9,
                       red.get(name, (0, -1e9))[1] >= target[1] - 1e-9)
                for name, target in PAPER_REDUCTIONS.items()}

    def row(self) -> str:
        """Headline reductions at the four events, shift, worse count, cost: one line."""
        red = self.reductions()
        os_part = ' / '.join(f'{red.get(n, (math.nan, math.nan))[0]:5.1f}' for n in EVENT_NAMES)
        ts_part = ' / '.join(f'{red.get(n, (math.nan, math.nan))[1]:5.1f}' for n in EVENT_NAMES)
        worse = len(self.never_worse_violations())
        return (f'{self.knobs.short():58s} | {os_part} | {ts_part} | '
                f'{1e3 * self.final_shift_m():5.1f} mm | worse {worse:2d} | {self.cost:7.2f}')


@dataclass(frozen=True, kw_only=True)
class OffReference:
    """What a candidate needs of its ``off`` runs: one summary per case."""

    summaries: tuple[dict[str, Any], ...]


def off_reference(setup: LoopSetup, knobs: Knobs) -> OffReference:
    """Run ``off`` on every case with the candidate's operator mapping and filter."""
    ref_knobs = off_knobs(knobs)
    return OffReference(summaries=tuple(
        run_summary(run_knobs(setup, ref_knobs, scenario=case), mode='off',
                    command_headroom=ref_knobs.command_headroom) for case in setup.cases))


def evaluate(setup: LoopSetup, knobs: Knobs, *, off: OffReference | None = None) -> Evaluation:
    """Run ``knobs`` on every case (and its ``off`` reference unless given) and score it.

    The cost is the mean over the cases of :func:`.objective.case_cost`; ``terms`` holds each
    term of it (:func:`.objective.suite_cost_terms`).
    """
    ref = off if off is not None else off_reference(setup, knobs)
    if knobs.mode == 'off':
        summaries = ref.summaries
    else:
        summaries = tuple(
            run_summary(run_knobs(setup, knobs, scenario=case), mode=knobs.mode,
                        command_headroom=knobs.command_headroom) for case in setup.cases)
    terms = suite_cost_terms(list(zip(ref.summaries, summaries, strict=True)))
    return Evaluation(knobs=knobs, summaries=summaries, off_summaries=ref.summaries,
                      cost=float(sum(terms.values())), terms=terms)


def evaluate_point(args: tuple[LoopSetup, Knobs, OffReference]) -> Evaluation:
    """``evaluate`` as a picklable job: (setup, knobs, off reference)."""
    setup, knobs, off = args
    return evaluate(setup, knobs, off=off)


def off_point(args: tuple[LoopSetup, Knobs]) -> OffReference:
    """``off_reference`` as a picklable job: (setup, knobs)."""
    setup, knobs = args
    return off_reference(setup, knobs)


def map_jobs(function: Callable[[Any], Any], jobs: Sequence[Any], workers: int, *,
             pool: Executor | None = None) -> list[Any]:
    """``[function(job) for job in jobs]``, in a process pool when ``workers > 1``.

    ``pool``: an open executor to use (a search keeps one for all its generations, so the
    workers compile the plant once); otherwise a pool lives for this call only.
    """
    if pool is not None and workers > 1 and len(jobs) > 1:
        return list(pool.map(function, jobs))
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=min(workers, len(jobs))) as own:
            return list(own.map(function, jobs))
    return [function(job) for job in jobs]


def off_key(knobs: Knobs) -> tuple[float, float | None]:
    """Candidates with the same key share their ``off`` reference."""
    return _off_key(knobs)


# ------------------------------------------------------------------------------- authority
#: The authority experiments (docs/tuning.md): what gives the correction authority over the
#: boom on the shipped machine. Each is scored against ``off`` with the same operator mapping.
AUTHORITY_VARIANTS: Final = (
    ('seed scheme as written: positive gains (Kp 0..100 1/m, Kd 0..5 s/m)',
     Knobs(mode='fuzzy_pd', kp_max=100.0, kd_max=5.0)),
    ('fuzzy, negative gains (Kp 0..-100 1/m, Kd 0..-5 s/m)',
     Knobs(mode='fuzzy_pd', kp_max=-100.0, kd_max=-5.0)),
    ('fixed PD kd +3 s/m (positive)', Knobs(mode='pd', kd_fixed=3.0)),
    ('fixed PD kd -3 s/m', Knobs(mode='pd', kd_fixed=-3.0)),
    ('fixed PD kp -100 1/m only', Knobs(mode='pd', kp_fixed=-100.0)),
    ('fixed PD kp -100 1/m, kd -3 s/m', Knobs(mode='pd', kp_fixed=-100.0, kd_fixed=-3.0)),
    ('fixed PD kp -100, kd -3, operator mapping 0.8 (valve unchanged, off at 0.8 too)',
     Knobs(mode='pd', kp_fixed=-100.0, kd_fixed=-3.0, command_headroom=0.8)),
    ('fixed PD kp -100, kd -3, correction low-pass 150 rad/s',
     Knobs(mode='pd', kp_fixed=-100.0, kd_fixed=-3.0, correction_lowpass_rad_s=150.0)),
    ('fixed PD kp -100, kd -3, correction low-pass 300 rad/s',
     Knobs(mode='pd', kp_fixed=-100.0, kd_fixed=-3.0, correction_lowpass_rad_s=300.0)),
    ('load-pressure feedback -0.03 per bar, 50 rad/s',
     Knobs(mode='pressure_feedback', pressure_feedback_gain=-3e-7,
           pressure_feedback_corner_rad_s=50.0)),
    ('load-pressure feedback -0.03 per bar, 50 rad/s, correction low-pass 300 rad/s',
     Knobs(mode='pressure_feedback', pressure_feedback_gain=-3e-7,
           pressure_feedback_corner_rad_s=50.0, correction_lowpass_rad_s=300.0)),
    ('load-pressure feedback +0.03 per bar, 50 rad/s (positive)',
     Knobs(mode='pressure_feedback', pressure_feedback_gain=3e-7,
           pressure_feedback_corner_rad_s=50.0)),
)


def evaluate_many(setup: LoopSetup, candidates: Sequence[Knobs], *, workers: int = 1
                  ) -> list[Evaluation]:
    """Evaluate candidates, running each distinct ``off`` reference once."""
    keys = {_off_key(k): k for k in candidates}
    refs = dict(zip(keys, map_jobs(off_point, [(setup, k) for k in keys.values()], workers),
                    strict=True))
    jobs = [(setup, k, refs[_off_key(k)]) for k in candidates]
    return list(map_jobs(evaluate_point, jobs, workers))


def authority_markdown(rows: Sequence[tuple[str, Evaluation]]) -> str:
    """The evidence table: per variant the 8 reductions, the final shift and saturation."""
    paper_os = ' / '.join(f'{PAPER_REDUCTIONS[n][0]:.0f}' for n in EVENT_NAMES)
    paper_ts = ' / '.join(f'{PAPER_REDUCTIONS[n][1]:.0f}' for n in EVENT_NAMES)
    lines = ['| variant | overshoot reduction % (2 / 5 / 10 / 12 s) | settling reduction % '
             '| final shift (mm) | saturated (%) | cost |', '|---|---|---|---|---|---|',
             f'| paper (targets) | {paper_os} | {paper_ts} | < 5 | - | - |']
    for label, evaluation in rows:
        red = evaluation.reductions()
        os_ = ' / '.join(f'{max(red[n][0], -999):.0f}' for n in EVENT_NAMES if n in red)
        ts_ = ' / '.join(f'{max(red[n][1], -999):.0f}' for n in EVENT_NAMES if n in red)
        sat = 100.0 * float(evaluation.summary.get('saturated_fraction', 0.0))
        lines.append(f'| {label} | {os_} | {ts_} | {1e3 * evaluation.final_shift_m():.1f} | '
                     f'{sat:.1f} | {evaluation.cost:.2f} |')
    lines.append('')
    lines.append('Reductions below -999 % are shown as -999 (the run did not settle, or '
                 'P_final was near zero).')
    return '\n'.join(lines)
