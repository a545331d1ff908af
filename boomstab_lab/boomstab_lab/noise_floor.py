"""Measure the healthy work-port readings under the transducer model: noise and range floor.

Two tests of :mod:`boomstab_controller.core.supervision` see the transducer's own noise:

- the **noise** test (RMS of the reading's second difference over ``noise_window_samples``,
  :func:`second_difference_rms`): white noise of standard deviation sigma alone gives
  sqrt(6) sigma, 1.53 bar for the suites' 0.625 bar, and the plant's own content (valve
  transitions, the boom's oscillation) adds to it;
- the **rejected** test: the estimator rejects a reading below ``p_work_valid_min_abs_pa``
  (-1 bar gauge), and a port sitting at the tank (1.01 bar abs) is only 1.6 sigma above it,
  so healthy rejections come in runs (:func:`rejections`: their depth below the floor and the
  longest run of consecutive rejected steps).

This module runs healthy scenarios through the in-process lockstep chain with the noise,
rejected and rest tests disabled (so the runs are the controlled ones whatever the
thresholds) and prints, per run, the largest noise statistic of either port, the number of
rejected steps, the deepest reading below the floor and the longest rejected run.
``python -m boomstab_lab.noise_floor --suite training`` (modes ``off`` and
``fuzzy_pd``); the shipped thresholds were taken from the training suite and checked on the
evaluation suite (docs/faults.md).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace

import numpy as np

from boomstab_controller.core.supervision import SupervisionParams
from boomstab_lab.experiments import suite_paths
from boomstab_lab.faultloop import healthy_runs, shipped_cores
from boomstab_sim.core.scenario import scenario_dir

__all__ = ['Rejections', 'main', 'rejections', 'second_difference_rms']

_PA_PER_BAR = 1e5  # Pa/bar, definition


def second_difference_rms(reading_pa: np.ndarray, window_samples: int) -> np.ndarray:
    """The noise test's statistic at every step with a full history (Pa).

    Element ``i`` is the RMS of the ``window_samples`` second differences of readings
    ``i .. i + window_samples + 1``, as :class:`SensorMonitor` computes it at step
    ``i + window_samples + 1``.
    """
    p = np.asarray(reading_pa, dtype=float)
    second = p[2:] - 2.0 * p[1:-1] + p[:-2]
    if second.size < window_samples:
        return np.empty(0)
    power = np.convolve(second * second, np.ones(window_samples), mode='valid') / window_samples
    return np.sqrt(power)


@dataclass(frozen=True, kw_only=True)
class Rejections:
    """The steps whose readings the estimator rejects for being out of its range.

    Attributes:
        steps: Number of rejected steps (either port out of range).
        deepest_below_floor_pa: Largest ``floor - reading`` over them (Pa, 0 if none).
        above_range: Rejected steps with a reading above the range's top.
        longest_run: Longest run of consecutive rejected steps.
    """

    steps: int
    deepest_below_floor_pa: float
    above_range: int
    longest_run: int


def rejections(published_pa: np.ndarray, *, floor_pa: float, top_pa: float) -> Rejections:
    """The out-of-range steps of ``published_pa`` ((n, 2) readings, Pa abs)."""
    p = np.asarray(published_pa, dtype=float)
    low = np.any(p < floor_pa, axis=1)
    high = np.any(p > top_pa, axis=1)
    rejected = low | high
    longest = run = 0
    for flag in rejected:
        run = run + 1 if flag else 0
        longest = max(longest, run)
    deepest = float(np.max(floor_pa - p[low].min(axis=1))) if low.any() else 0.0
    return Rejections(steps=int(rejected.sum()), deepest_below_floor_pa=deepest,
                      above_range=int(high.sum()), longest_run=longest)


def main(argv: list[str] | None = None) -> int:
    """Print each healthy run's noise statistic and range-floor rejections."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--suite', default='training',
                        help="training, evaluation or 'other' (the shipped scenarios in neither)")
    args = parser.parse_args(argv)
    shipped = SupervisionParams()
    # the noise, rejected and rest tests never fire: the runs are the controlled ones
    disabled = replace(shipped, noise_rms_pa=1e12, rest_band_pa=1e12,
                       rejected_run_samples=10**9, rejected_noise_run_samples=10**9)
    estimator = shipped_cores()[1]
    if args.suite == 'other':
        suites = {*suite_paths('training'), *suite_paths('evaluation')}
        paths = sorted(p for p in scenario_dir().glob('*.yaml') if p not in suites)
    else:
        paths = suite_paths(args.suite)
    for path, scenario, mode, run in healthy_runs(paths, supervision=disabled):
        noise = max(float(np.max(second_difference_rms(run.published[:, j],
                                                       shipped.noise_window_samples)))
                    for j in range(2))
        jump = float(np.max(np.abs(np.diff(run.published, axis=0))))
        rej = rejections(run.published, floor_pa=estimator.p_work_valid_min_abs_pa,
                         top_pa=estimator.p_work_valid_max_abs_pa)
        fell = sorted({r for r in run.reasons[1:] if r})
        std = scenario.noise.pressure_std_pa if scenario.noise is not None else 0.0
        print(f'{path.stem:28s} {mode:8s} sigma {std / _PA_PER_BAR:5.3f} bar  noise max '
              f'{noise / _PA_PER_BAR:5.2f} bar  jump max {jump / _PA_PER_BAR:5.2f} bar  '
              f'rejected {rej.steps:4d} (above range {rej.above_range})  deepest '
              f'{rej.deepest_below_floor_pa / _PA_PER_BAR:5.2f} bar below floor  longest '
              f'run {rej.longest_run:2d}  fallback {fell}', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
