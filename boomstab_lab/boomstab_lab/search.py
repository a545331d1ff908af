"""The search for the controller's parameters: a deterministic, bounded, time-boxed compass.

:func:`search` evaluates a coarse grid over signs and log-spaced magnitudes, then a compass
(pattern) search from the best grid points that halves its step when no neighbour improves.
The same function tunes every controlled mode; :func:`render_controller_file` writes the result
as a ``controller_node`` parameter file with each value's source.
"""

from __future__ import annotations

import itertools
import logging
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from boomstab_controller.core import ControllerParams, load_controller_params
from boomstab_lab.experiments import (
    Evaluation,
    Knobs,
    LoopSetup,
    OffReference,
    evaluate_point,
    map_jobs,
    off_key,
    off_point,
)
from boomstab_sim.core.paper import EVENT_NAMES

__all__ = [
    'Dimension',
    'SearchResult',
    'SearchSpace',
    'default_search_space',
    'default_workers',
    'render_controller_file',
    'search',
]

_LOG = logging.getLogger(__name__)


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

    mode: str
    dimensions: tuple[Dimension, ...]
    fixed: Mapping[str, float] = field(default_factory=dict)

    @staticmethod
    def point_of(knobs: Knobs) -> dict[str, float]:
        """The search coordinates of ``knobs`` (inverse of :meth:`knobs` for every mode)."""
        return {'kp_fixed': knobs.kp_fixed, 'kd_fixed': knobs.kd_fixed,
                'kp_max': knobs.kp_max, 'kd_max': knobs.kd_max,
                'kp_ratio': knobs.kp_min / knobs.kp_max if knobs.kp_max else 0.0,
                'kd_ratio': knobs.kd_min / knobs.kd_max if knobs.kd_max else 0.0,
                'x_norm_scale': knobs.x_norm_scale, 'dx_norm_scale': knobs.dx_norm_scale,
                'pf_gain_per_bar': 1e5 * knobs.pf_gain_per_pa,
                'pf_corner_rad_s': knobs.pf_corner_rad_s,
                'correction_limit': knobs.correction_limit,
                'correction_lowpass_rad_s': knobs.correction_lowpass_rad_s}

    def knobs(self, values: Mapping[str, float]) -> Knobs:
        """Turn a point into :class:`Knobs` (fuzzy ranges: ``*_ratio`` = min / max)."""
        merged: dict[str, float] = {**self.fixed, **values}
        if self.mode == 'fuzzy_pd':
            kp_max = merged.pop('kp_max', 0.0)
            kd_max = merged.pop('kd_max', 0.0)
            kp_ratio = merged.pop('kp_ratio', 0.0)
            kd_ratio = merged.pop('kd_ratio', 0.0)
            merged.update(kp_max=kp_max, kp_min=kp_ratio * kp_max,
                          kd_max=kd_max, kd_min=kd_ratio * kd_max)
        if 'pf_gain_per_bar' in merged:
            merged['pf_gain_per_pa'] = merged.pop('pf_gain_per_bar') / 1e5
        return Knobs(mode=self.mode, **merged)


def default_search_space(mode: str, *, base: Knobs | None = None) -> SearchSpace:
    """The documented search ranges (docs/tuning.md) for one controlled mode.

    Grid: both signs of the gains (the authority experiments decide the sign), log-spaced
    magnitudes; the compass then moves every dimension inside its bounds. The machine (operator
    mapping, estimator high-pass) is the parameter files' and is not searched: ``base`` (the
    shipped knobs) supplies it and the correction limit, identical for every mode.
    """
    ref = base if base is not None else Knobs(mode='off')
    fixed = {'command_headroom': ref.command_headroom, 'correction_limit': ref.correction_limit,
             'correction_lowpass_rad_s': ref.correction_lowpass_rad_s}
    gains: tuple[Dimension, ...]
    if mode == 'pd':
        gains = (
            Dimension(name='kd_fixed', grid=(-6.0, -3.0, -1.5, 3.0), low=-40.0, high=40.0,
                      step=1.0),
            Dimension(name='kp_fixed', grid=(-200.0, -100.0, 50.0), low=-800.0, high=800.0,
                      step=50.0),
        )
    elif mode == 'fuzzy_pd':
        gains = (
            Dimension(name='kd_max', grid=(-6.0, -3.0, -1.5, 3.0), low=-40.0, high=40.0,
                      step=1.0),
            Dimension(name='kp_max', grid=(-200.0, -100.0, 50.0), low=-800.0, high=800.0,
                      step=50.0),
            Dimension(name='kd_ratio', grid=(0.5,), low=0.0, high=1.0, step=0.25),
            Dimension(name='kp_ratio', grid=(0.5,), low=0.0, high=1.0, step=0.25),
            Dimension(name='x_norm_scale', grid=(1.0,), low=0.25, high=8.0, step=1.0),
            Dimension(name='dx_norm_scale', grid=(1.0,), low=0.25, high=8.0, step=1.0),
        )
    elif mode == 'pressure_feedback':
        gains = (
            Dimension(name='pf_gain_per_bar', grid=(-0.06, -0.03, -0.01, 0.03), low=-0.5,
                      high=0.5, step=0.01),
            Dimension(name='pf_corner_rad_s', grid=(20.0, 50.0, 100.0), low=2.0, high=300.0,
                      step=20.0),
        )
    else:
        raise ValueError(f'mode: the search tunes pd, fuzzy_pd or pressure_feedback, got '
                         f'{mode!r}')
    return SearchSpace(mode=mode, dimensions=gains, fixed=fixed)


@dataclass(frozen=True, kw_only=True)
class SearchResult:
    """The best candidate and everything evaluated on the way (in evaluation order)."""

    mode: str
    best: Evaluation
    history: tuple[Evaluation, ...]
    elapsed_s: float
    stopped_by_time: bool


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
    offs: dict[tuple[float, float | None], OffReference] = {}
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
        missing = list({off_key(k): k for k in candidates if off_key(k) not in offs}.items())
        for (ref_key, _), ref in zip(missing, map_jobs(off_point, [(setup, k) for _, k in missing],
                                                   workers), strict=True):
            offs[ref_key] = ref
        jobs = [(setup, k, offs[off_key(k)]) for k in candidates]
        results = map_jobs(evaluate_point, jobs, workers)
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
        best: ``{mode: evaluation}`` for any of ``pd``, ``fuzzy_pd``, ``pressure_feedback``
            (a missing mode keeps the base's values). They must share one operator mapping
            and correction limit (one machine).
        provenance: Comment lines (command, plant file, date, budget).
        base: Values not searched (stale timeout, mapping, limit); default the shipped file.
        shipped_mode: The mode the file selects.

    Raises:
        ValueError: The evaluations use different operator mappings or correction limits.
    """
    params = base if base is not None else load_controller_params()
    for name in ('command_headroom', 'correction_limit', 'correction_lowpass_rad_s'):
        values = {getattr(e.knobs, name) for e in best.values()}
        if len(values) > 1:
            raise ValueError(f'{name}: the modes were tuned with different values '
                             f'{sorted(values)}; tune them on one machine')
    knobs = {mode: evaluation.knobs for mode, evaluation in best.items()}
    fz, fx, pf = knobs.get('fuzzy_pd'), knobs.get('pd'), knobs.get('pressure_feedback')
    any_knobs = next(iter(knobs.values()), None)
    headroom = any_knobs.command_headroom if any_knobs else params.command_headroom
    limit = any_knobs.correction_limit if any_knobs else params.correction_limit
    lowpass = (any_knobs.correction_lowpass_rad_s if any_knobs
               else params.correction_lowpass_rad_s)

    def source(mode: str) -> str:
        evaluation = best.get(mode)
        if evaluation is None:
            return f'not searched here (kept from the previous file) for {mode}'
        red = evaluation.reductions()
        os_ = '/'.join(f'{red[n][0]:.0f}' for n in EVENT_NAMES if n in red)
        ts_ = '/'.join(f'{red[n][1]:.0f}' for n in EVENT_NAMES if n in red)
        return (f'boomstab tune --mode {mode} (training-suite cost {evaluation.cost:.2f}; '
                f'paper case vs off at 2/5/10/12 s: overshoot {os_} %, settling {ts_} %)')

    fz_src, fx_src, pf_src = source('fuzzy_pd'), source('pd'), source('pressure_feedback')
    lines = ['# Parameters of boomstab_controller\'s controller_node (ControllerParams in '
             'core/params.py).',
             '# Gains act on the estimator\'s physical high-passed x_error (m) and dx_error '
             '(m/s): kp in 1/m, kd in s/m.',
             '# Written by `boomstab tune` (boomstab_lab/boomstab_lab/search.py, docs/tuning.md):']
    lines += [f'#   {line}' for line in provenance]
    lines += [
        '# Key /**/controller_node: any namespace (rcl reads a bare key as the root one).',
        '/**/controller_node:',
        '  ros__parameters:',
        f'    mode: {shipped_mode}  # - ; off | pd | fuzzy_pd | pressure_feedback. Source: '
        'seed Section 5 (fuzzy gain-scheduled PD)',
        f'    kp_min: {_fmt(fz.kp_min if fz else params.kp_min)}  # 1/m ; Kp at K\'p = 0. '
        f'Source: {fz_src}',
        f'    kp_max: {_fmt(fz.kp_max if fz else params.kp_max)}  # 1/m ; Kp at K\'p = 1. '
        f'Source: {fz_src}',
        f'    kd_min: {_fmt(fz.kd_min if fz else params.kd_min)}  # s/m ; Kd at K\'d = 0. '
        f'Source: {fz_src}',
        f'    kd_max: {_fmt(fz.kd_max if fz else params.kd_max)}  # s/m ; Kd at K\'d = 1. '
        f'Source: {fz_src}',
        f'    x_error_norm_scale: {_fmt(fz.x_norm_scale if fz else params.x_error_norm_scale)}'
        f'  # - ; scheduler input x_error_norm x this, clipped. Source: {fz_src}',
        f'    dx_error_norm_scale: '
        f'{_fmt(fz.dx_norm_scale if fz else params.dx_error_norm_scale)}'
        f'  # - ; scheduler input dx_error_norm x this, clipped. Source: {fz_src}',
        f'    kp_fixed: {_fmt(fx.kp_fixed if fx else params.kp_fixed)}  # 1/m ; mode pd. '
        f'Source: {fx_src}',
        f'    kd_fixed: {_fmt(fx.kd_fixed if fx else params.kd_fixed)}  # s/m ; mode pd. '
        f'Source: {fx_src}',
        f'    pressure_feedback_gain: '
        f'{_fmt(pf.pf_gain_per_pa if pf else params.pressure_feedback_gain)}  # 1/Pa ; mode '
        f'pressure_feedback, valve fraction per Pa of high-passed load pressure. Source: '
        f'{pf_src}',
        f'    pressure_feedback_corner_rad_s: '
        f'{_fmt(pf.pf_corner_rad_s if pf else params.pressure_feedback_corner_rad_s)}'
        f'  # rad/s ; its high-pass corner. Source: {pf_src}',
        f'    load_pressure_area_ratio: {_fmt(params.load_pressure_area_ratio)}  # - ; A2/A1. '
        'Source: seed Table 2, bore 50 mm, rod 25 mm: (50^2 - 25^2) / 50^2',
        f'    command_headroom: {_fmt(headroom)}  # - ; operator mapping: operator 100 % -> '
        'this fraction of the plant file\'s valve, in every mode (off too). Source: not '
        'searched; docs/tuning.md section 1 (measured need)',
        f'    correction_limit: {_fmt(limit)}  # - ; max |correction| as valve fraction, every '
        'mode. Source: not searched (1 = only the valve\'s range limits it)',
        f'    correction_lowpass_rad_s: {_fmt(lowpass)}  # rad/s ; first-order low-pass on the '
        'correction, every mode (0 = none). Source: not searched; docs/tuning.md section 1 '
        '(transducer noise)',
        f'    stale_timeout_s: {_fmt(params.stale_timeout_s)}  # s ; inputs older/newer than '
        'this fall back. Source: reasoning: 5 control periods of 1 ms (not searched)',
    ]
    return '\n'.join(lines) + '\n'


def default_workers() -> int:
    """Processes to use: 1, or 2 on a machine with more than 2 cores idle (reasoning)."""
    return 2 if (os.cpu_count() or 1) > 2 else 1

