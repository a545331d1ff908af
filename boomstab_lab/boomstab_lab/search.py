"""The search for the controller's parameters: CMA-ES (``cma``) until it converges.

:func:`search` runs the covariance matrix adaptation evolution strategy of the ``cma`` package
(N. Hansen's reference implementation) on the box of a :class:`SearchSpace`, each dimension
scaled to [0, 1] (log-scaled where its range spans decades), every generation's candidates
evaluated on the existing :func:`~boomstab_lab.experiments.map_jobs` process pool. It stops
where CMA-ES says it has converged (``tolfun``: the best costs of the recent generations within
0.05 of each other, or ``tolx``: every coordinate's step below 1e-3 of its range), or at an
optional evaluation cap, in which case the result says it did **not** converge. Every run
records its convergence (the best cost against evaluations, per generation).
The same function tunes every controlled mode and the ablations (:data:`VARIANTS`);
:func:`render_controller_file` writes the result as a ``controller_node`` parameter file with
each value's source.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import os
import re
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

import cma

from boomstab_controller.core import (
    ControllerParams,
    default_params_path,
    load_controller_params,
)
from boomstab_lab.experiments import (
    Evaluation,
    Knobs,
    LoopSetup,
    OffReference,
    controller_params_for,
    evaluate_point,
    map_jobs,
    off_point,
)

__all__ = [
    'CONVERGED_REASONS',
    'VARIANTS',
    'VARIANT_MODES',
    'ConvergencePoint',
    'Dimension',
    'SearchResult',
    'SearchSpace',
    'convergence_csv',
    'default_search_space',
    'default_workers',
    'render_controller_file',
    'search',
]

_LOG = logging.getLogger(__name__)

#: The searched variants: the three controllers of the report, and the fuzzy PD's ablations
#: (the same gains held constant), each searched by the same CMA-ES on the same suite.
VARIANTS: Final = {
    'pd': 'fixed-gain PD',
    'pressure_feedback': 'load-pressure feedback',
    'fuzzy_pd': 'fuzzy PD (Tables 3-4 schedule both gains)',
    'fuzzy_kp_constant': 'fuzzy PD, Kp held constant (kp_min = kp_max), Kd scheduled',
    'fuzzy_kd_constant': 'fuzzy PD, Kd held constant (kd_min = kd_max), Kp scheduled',
    'fuzzy_both_constant': 'fuzzy PD, both gains held constant (kp_min = kp_max, kd_min = '
                           'kd_max)',
}

#: The controller mode each variant runs.
VARIANT_MODES: Final = {variant: (variant if variant in ('pd', 'pressure_feedback')
                                  else 'fuzzy_pd') for variant in VARIANTS}

#: CMA-ES stop reasons that mean convergence (the ``cma`` package's names); anything else
#: (``maxfevals``: the evaluation cap) is reported as not converged.
CONVERGED_REASONS: Final = ('tolfun', 'tolx', 'tolfunhist', 'tolflatfitness', 'tolstagnation',
                            'tolupsigma', 'tolconditioncov')
_TOLFUN: Final = 0.05  # cost units: 0.1 % of mean reduction (0.5 per %), reasoning
_TOLX: Final = 1e-3  # of each dimension's range: below any physical resolution, reasoning
_SIGMA0: Final = 0.25  # initial step, fraction of each range (cma's advice: a quarter)


@dataclass(frozen=True, kw_only=True)
class Dimension:
    """One searched knob: its bounds, where the search starts, and its scaling.

    ``log``: searched on the logarithm of the value (both bounds > 0), for ranges that span
    decades (normalisation scales).
    """

    name: str
    low: float
    high: float
    start: float
    log: bool = False

    def __post_init__(self) -> None:
        if not self.low < self.high:
            raise ValueError(f'{self.name}: low must be below high')
        if not self.low <= self.start <= self.high:
            raise ValueError(f'{self.name}: start must lie within [low, high]')
        if self.log and not self.low > 0.0:
            raise ValueError(f'{self.name}: a log-scaled dimension needs low > 0')

    def to_unit(self, value: float) -> float:
        """The value as a coordinate in [0, 1]."""
        if self.log:
            return math.log(value / self.low) / math.log(self.high / self.low)
        return (value - self.low) / (self.high - self.low)

    def from_unit(self, unit: float) -> float:
        """The value of a coordinate (clipped to [0, 1])."""
        u = min(1.0, max(0.0, float(unit)))
        if self.log:
            return float(self.low * (self.high / self.low) ** u)
        return float(self.low + u * (self.high - self.low))


@dataclass(frozen=True, kw_only=True)
class SearchSpace:
    """The dimensions of one variant and the fixed knobs they modify.

    ``variant`` is a key of :data:`VARIANTS`; ``mode`` the controller mode it runs.
    """

    mode: str
    dimensions: tuple[Dimension, ...]
    fixed: Mapping[str, float] = field(default_factory=dict)
    variant: str = ''

    @staticmethod
    def point_of(knobs: Knobs) -> dict[str, float]:
        """The search coordinates of ``knobs`` (inverse of :meth:`knobs` for every mode)."""
        point = {'kp_fixed': knobs.kp_fixed, 'kd_fixed': knobs.kd_fixed,
                 'kp_max': knobs.kp_max, 'kd_max': knobs.kd_max,
                 'kp_ratio': knobs.kp_min / knobs.kp_max if knobs.kp_max else 0.0,
                 'kd_ratio': knobs.kd_min / knobs.kd_max if knobs.kd_max else 0.0,
                 'x_error_norm_scale': knobs.x_error_norm_scale,
                 'dx_error_norm_scale': knobs.dx_error_norm_scale,
                 'pressure_feedback_gain': knobs.pressure_feedback_gain,
                 'pressure_feedback_corner_rad_s': knobs.pressure_feedback_corner_rad_s,
                 'correction_limit': knobs.correction_limit,
                 'correction_lowpass_rad_s': knobs.correction_lowpass_rad_s}
        if knobs.highpass_cutoff_rad_s is not None:
            point['highpass_cutoff_rad_s'] = knobs.highpass_cutoff_rad_s
        point.update({k: float(v) for k, v in knobs.gate_changes().items()
                      if k != 'gate_enabled'})
        return point

    def knobs(self, values: Mapping[str, float]) -> Knobs:
        """Turn a point into :class:`Knobs` (fuzzy ranges: ``*_ratio`` = min / max)."""
        merged: dict[str, Any] = {**self.fixed, **values}
        if self.mode == 'fuzzy_pd':
            kp_max = merged.pop('kp_max', 0.0)
            kd_max = merged.pop('kd_max', 0.0)
            kp_ratio = merged.pop('kp_ratio', 0.0)
            kd_ratio = merged.pop('kd_ratio', 0.0)
            merged.update(kp_max=kp_max, kp_min=kp_ratio * kp_max,
                          kd_max=kd_max, kd_min=kd_ratio * kd_max)
        return Knobs(mode=self.mode, **merged)

    def start_point(self) -> dict[str, float]:
        """Every dimension at its start."""
        return {d.name: d.start for d in self.dimensions}


def _gate_dimensions(base: Knobs) -> tuple[Dimension, ...]:
    """The gate (boomstab_controller.core.gate), started at the controller file's values."""
    def start(value: float | None, low: float, high: float) -> float:
        return min(high, max(low, value if value is not None else low))

    return (
        Dimension(name='gate_extend_delay_s', low=0.0, high=0.2,
                  start=start(base.gate_extend_delay_s, 0.0, 0.2)),
        Dimension(name='gate_retract_delay_s', low=0.0, high=0.4,
                  start=start(base.gate_retract_delay_s, 0.0, 0.4)),
        Dimension(name='gate_fade_s', low=0.005, high=0.2,
                  start=start(base.gate_fade_s, 0.005, 0.2)),
        Dimension(name='gate_ring_threshold_m', low=0.0, high=2e-3,
                  start=start(base.gate_ring_threshold_m, 0.0, 2e-3)),
        Dimension(name='gate_stop_max_s', low=0.1, high=2.0,
                  start=start(base.gate_stop_max_s, 0.1, 2.0)),
    )


def default_search_space(variant: str, *, base: Knobs | None = None,
                         highpass_start_rad_s: float = 20.0) -> SearchSpace:
    """The documented search box (docs/tuning.md) for one variant of :data:`VARIANTS`.

    Every variant searches its gains, the estimator's high-pass corner (20-80 rad/s: below 20
    the position drifts 18-46 mm, issue 19) and the gate; the fuzzy ones also the scheduler's
    input scales (0.25-8, log) and, unless held constant, the ratio ``k_min / k_max`` of each
    gain range (0-1). Gains: Kp -1000..+200 1/m and Kd -10..+5 s/m (both signs: the sign is
    the search's to find; above |Kp| 700 1/m the corrections ratchet pressure into the trapped
    chambers, issue 19), load-pressure feedback -0.5..+0.5 per bar, corner 2-300 rad/s. The
    machine (operator mapping, correction limit and low-pass) is the parameter files' and is
    not searched: ``base`` (the shipped knobs) supplies it, identical for every variant.
    """
    if variant not in VARIANTS:
        raise ValueError(f'variant: must be one of {", ".join(VARIANTS)}, got {variant!r}')
    ref = base if base is not None else Knobs(mode='off')
    fixed: dict[str, Any] = {'command_headroom': ref.command_headroom,
                             'correction_limit': ref.correction_limit,
                             'correction_lowpass_rad_s': ref.correction_lowpass_rad_s,
                             'gate_enabled': True}
    hp = (Dimension(name='highpass_cutoff_rad_s', low=20.0, high=80.0,
                    start=min(80.0, max(20.0, highpass_start_rad_s))),)
    gate = _gate_dimensions(ref)
    kp_start = min(200.0, max(-1000.0, ref.kp_max or -100.0))
    kd_start = min(5.0, max(-10.0, ref.kd_max or -1.0))
    gains: tuple[Dimension, ...]
    mode = VARIANT_MODES[variant]
    if variant == 'pd':
        gains = (Dimension(name='kp_fixed', low=-1000.0, high=200.0,
                           start=min(200.0, max(-1000.0, ref.kp_fixed))),
                 Dimension(name='kd_fixed', low=-10.0, high=5.0,
                           start=min(5.0, max(-10.0, ref.kd_fixed))))
    elif variant == 'pressure_feedback':
        # 1/Pa: +-0.5 valve fraction per bar of high-passed load pressure
        gains = (Dimension(name='pressure_feedback_gain', low=-5e-6, high=5e-6,
                           start=min(5e-6, max(-5e-6, ref.pressure_feedback_gain))),
                 Dimension(name='pressure_feedback_corner_rad_s', low=2.0, high=300.0,
                           start=min(300.0, max(2.0, ref.pressure_feedback_corner_rad_s)),
                           log=True))
    else:
        kp_ratio = ref.kp_min / ref.kp_max if ref.kp_max else 0.5
        kd_ratio = ref.kd_min / ref.kd_max if ref.kd_max else 0.5
        gains = (Dimension(name='kp_max', low=-1000.0, high=200.0, start=kp_start),
                 Dimension(name='kd_max', low=-10.0, high=5.0, start=kd_start))
        if variant in ('fuzzy_pd', 'fuzzy_kd_constant'):
            gains += (Dimension(name='kp_ratio', low=0.0, high=1.0,
                                start=min(1.0, max(0.0, kp_ratio))),)
        else:
            fixed['kp_ratio'] = 1.0
        if variant in ('fuzzy_pd', 'fuzzy_kp_constant'):
            gains += (Dimension(name='kd_ratio', low=0.0, high=1.0,
                                start=min(1.0, max(0.0, kd_ratio))),)
        else:
            fixed['kd_ratio'] = 1.0
        if variant != 'fuzzy_both_constant':  # constant gains: the scales change nothing
            gains += (Dimension(name='x_error_norm_scale', low=0.25, high=8.0, log=True,
                                start=min(8.0, max(0.25, ref.x_error_norm_scale))),
                      Dimension(name='dx_error_norm_scale', low=0.25, high=8.0, log=True,
                                start=min(8.0, max(0.25, ref.dx_error_norm_scale))))
    return SearchSpace(mode=mode, dimensions=gains + hp + gate, fixed=fixed, variant=variant)


@dataclass(frozen=True, kw_only=True)
class ConvergencePoint:
    """One generation: evaluations so far, the best cost so far and this generation's."""

    generation: int
    evaluations: int
    best_cost: float
    generation_best_cost: float
    sigma: float


@dataclass(frozen=True, kw_only=True)
class SearchResult:
    """The best candidate, everything evaluated (in order) and the convergence record.

    ``converged``: CMA-ES stopped by one of :data:`CONVERGED_REASONS`; ``stop_reasons`` what
    stopped it (an evaluation cap reads ``maxfevals``: not converged).
    """

    mode: str
    variant: str
    best: Evaluation
    history: tuple[Evaluation, ...]
    convergence: tuple[ConvergencePoint, ...]
    elapsed_s: float
    converged: bool
    stop_reasons: tuple[str, ...]


def search(setup: LoopSetup, space: SearchSpace, *, workers: int = 1,
           max_evaluations: int | None = None, popsize: int | None = None, seed: int = 19,
           starts: Sequence[Mapping[str, float]] = (),
           log: Callable[[str], None] | None = None) -> SearchResult:
    """CMA-ES on the unit box of ``space`` until it converges (or ``max_evaluations``).

    Deterministic for a given ``seed`` and ``popsize`` (cma's own random numbers, seeded).
    The mean starts at the first of ``starts`` (a previous best; missing dimensions take their
    start, values are clipped to the bounds) or at the dimensions' starts; the given starts
    are evaluated first and compete for the best.

    Args:
        setup: Scenario or suite and base parameters.
        space: The dimensions and fixed knobs.
        workers: Processes evaluating a generation (1 = in this process); one pool for the
            whole run.
        max_evaluations: Stop after this many evaluations (the result is then not
            converged); None: only CMA-ES's own convergence stops it.
        popsize: Candidates per generation; None: cma's default ``4 + 3 ln(n)``.
        seed: cma's random seed.
        starts: Points to start from (e.g. the previous best).
        log: Called with one line per evaluation and per generation (e.g. ``print``).
    """
    started = time.monotonic()
    say = log if log is not None else _LOG.info
    dims = space.dimensions
    points = [{d.name: float(min(d.high, max(d.low, start.get(d.name, d.start)))) for d in dims}
              for start in starts] or [space.start_point()]
    x0 = [d.to_unit(points[0][d.name]) for d in dims]
    options: dict[str, Any] = {'bounds': [0.0, 1.0], 'seed': seed, 'tolfun': _TOLFUN,
                               'tolx': _TOLX, 'verbose': -9}
    if popsize is not None:
        options['popsize'] = popsize
    if max_evaluations is not None:
        options['maxfevals'] = max_evaluations
    strategy = cma.CMAEvolutionStrategy(x0, _SIGMA0, options)
    history: list[Evaluation] = []
    convergence: list[ConvergencePoint] = []
    base_knobs = space.knobs(points[0])
    pool = ProcessPoolExecutor(max_workers=workers) if workers > 1 else None
    try:
        off: OffReference = map_jobs(off_point, [(setup, base_knobs)], 1)[0]

        def run(units: Sequence[Sequence[float]]) -> list[Evaluation]:
            knobs = [space.knobs({d.name: d.from_unit(u) for d, u in zip(dims, unit,
                                                                          strict=True)})
                     for unit in units]
            results = map_jobs(evaluate_point, [(setup, k, off) for k in knobs], workers,
                               pool=pool)
            for result in results:
                history.append(result)
                say(f'[{time.monotonic() - started:6.0f} s] {result.row()}')
            return results

        def capped() -> bool:
            return max_evaluations is not None and len(history) >= max_evaluations

        if starts:  # the starting points themselves compete for the best
            run([[d.to_unit(p[d.name]) for d in dims] for p in points])
        while not strategy.stop() and not capped():
            units = strategy.ask()
            results = run(units)
            strategy.tell(units, [r.cost for r in results])
            best = min(history, key=lambda e: e.cost)
            point = ConvergencePoint(
                generation=len(convergence) + 1, evaluations=len(history),
                best_cost=best.cost, generation_best_cost=min(r.cost for r in results),
                sigma=float(strategy.sigma))
            convergence.append(point)
            say(f'generation {point.generation}: {point.evaluations} evaluations, best cost '
                f'{point.best_cost:.3f} (this generation {point.generation_best_cost:.3f}), '
                f'sigma {point.sigma:.3g}')
    finally:
        if pool is not None:
            pool.shutdown()
    reasons = tuple(sorted(set(strategy.stop()) | ({'maxfevals'} if capped() else set())))
    return SearchResult(mode=space.mode, variant=space.variant or space.mode,
                        best=min(history, key=lambda e: e.cost), history=tuple(history),
                        convergence=tuple(convergence), elapsed_s=time.monotonic() - started,
                        converged=any(r in CONVERGED_REASONS for r in reasons),
                        stop_reasons=reasons)


def convergence_csv(result: SearchResult) -> str:
    """The convergence record as CSV: one row per generation."""
    rows = ['generation,evaluations,best_cost,generation_best_cost,sigma']
    rows += [f'{p.generation},{p.evaluations},{p.best_cost:.6g},{p.generation_best_cost:.6g},'
             f'{p.sigma:.6g}' for p in result.convergence]
    return '\n'.join(rows) + '\n'


# ---------------------------------------------------------------------------------- output
def _fmt(value: float) -> str:
    text = f'{value + 0.0:.6g}'  # + 0.0 turns -0.0 into 0.0
    return text if any(c in text for c in '.e') else f'{text}.0'


#: Which searched mode owns which field of the file (the rest: the base file's values).
_MODE_FIELDS: Final = {
    'fuzzy_pd': ('kp_min', 'kp_max', 'kd_min', 'kd_max', 'x_error_norm_scale',
                 'dx_error_norm_scale'),
    'pd': ('kp_fixed', 'kd_fixed'),
    'pressure_feedback': ('pressure_feedback_gain', 'pressure_feedback_corner_rad_s'),
}
#: Fields every searched mode must share (one machine, one operator mapping).
_SHARED_FIELDS: Final = ('command_headroom', 'correction_limit', 'correction_lowpass_rad_s')
_PARAMETER_LINE: Final = re.compile(r'^    (?P<name>\w+): (?P<value>\S+)  # (?P<comment>.*)$')


def _yaml_value(value: Any) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return _fmt(value)
    return str(value)


def render_controller_file(best: Mapping[str, Evaluation], *, provenance: Iterable[str],
                           base: ControllerParams | None = None,
                           shipped_mode: str = 'fuzzy_pd',
                           descriptions_from: Path | None = None) -> str:
    """A ``controller_node`` parameter file: every field of :class:`ControllerParams`.

    The keys and their order are the dataclass's fields; each value is the searched mode's
    that owns it (``_MODE_FIELDS``; the gate's fields come with the shipped mode), else the
    base's. Each line keeps the one-line description (unit ; what. Source: ...) of the same
    key in ``descriptions_from`` (default: the shipped file), which ``ros2 param describe``
    shows; where the searched value came from goes into the header (``provenance``) and
    ``docs/tuning.md``.

    Args:
        best: ``{mode: evaluation}`` for any of ``pd``, ``fuzzy_pd``, ``pressure_feedback``
            (a missing mode keeps the base's values). They must share one operator mapping
            and correction limit (one machine).
        provenance: Comment lines (command, plant file, date, the costs).
        base: Values not searched; default the shipped file.
        shipped_mode: The mode the file selects.
        descriptions_from: The file whose per-key descriptions are kept.

    Raises:
        ValueError: The evaluations use different operator mappings or correction limits, or
            a field has no description in ``descriptions_from``.
    """
    params = base if base is not None else load_controller_params()
    for name in _SHARED_FIELDS:
        values = {getattr(e.knobs, name) for e in best.values()}
        if len(values) > 1:
            raise ValueError(f'{name}: the modes were tuned with different values '
                             f'{sorted(values)}; tune them on one machine')
    file_values: dict[str, Any] = {f.name: getattr(params, f.name)
                                   for f in dataclasses.fields(ControllerParams)}
    file_values['mode'] = shipped_mode
    for mode, evaluation in best.items():
        searched = controller_params_for(params, evaluation.knobs)
        owned = (*_MODE_FIELDS.get(mode, ()), *_SHARED_FIELDS)
        if mode == shipped_mode:
            owned += tuple(evaluation.knobs.gate_changes())
        file_values.update({name: getattr(searched, name) for name in owned})
    template = descriptions_from if descriptions_from is not None else default_params_path()
    comments = {m['name']: m['comment'] for line in template.read_text(encoding='utf-8')
                .splitlines() if (m := _PARAMETER_LINE.match(line))}
    missing = [name for name in file_values if name not in comments]
    if missing:
        raise ValueError(f'{template}: no description for {", ".join(missing)}')
    lines = ["# Parameters of boomstab_controller's controller_node (ControllerParams in "
             'core/params.py).',
             "# Gains act on the estimator's physical high-passed x_error (m) and dx_error "
             '(m/s): kp in 1/m, kd in s/m.',
             '# Written by `boomstab tune` (boomstab_lab/boomstab_lab/search.py; how the gains '
             'were found: docs/tuning.md):']
    lines += [f'#   {line}' for line in provenance]
    lines += ['# Key /**/controller_node: any namespace (rcl reads a bare key as the root one).',
              '/**/controller_node:', '  ros__parameters:']
    lines += [f'    {name}: {_yaml_value(value)}  # {comments[name]}'
              for name, value in file_values.items()]
    return '\n'.join(lines) + '\n'


def default_workers() -> int:
    """Processes to use: 1, or 2 on a machine with more than 2 cores idle (reasoning)."""
    return 2 if (os.cpu_count() or 1) > 2 else 1

