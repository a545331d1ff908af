"""Benchmark: evaluating the Tables 3-4 rule base, four ways, timed in the same run.

Implementations (all give K'_p and K'_d for the same (x̄_error, Δx̄_error) points):

- ``loop``: :func:`normalised_gains_reference`, a straightforward Python loop over all 49 rules
  (the baseline of the ratios).
- ``numpy batch``: :meth:`FuzzyGainScheduler.normalised_gains` on an array of points, time per
  point; ``numpy 1-point``: the same function called with one point at a time.
- ``active cell``: :meth:`FuzzyGainScheduler.normalised_gains_scalar`, which evaluates only the
  (at most four) rules that can fire; this is what ``Controller.update`` uses.
- ``skfuzzy``: scikit-fuzzy 0.5.0 computes the antecedent memberships the way its control
  system does (``skfuzzy.interp_membership`` of each ``skfuzzy.trimf`` set sampled on the
  universe), the 49 rule strengths are their products, and the consequent step is Zhao's
  inverse-of-output-set weighted mean done identically to ours. What is compared is therefore
  fuzzification plus rule strengths (skfuzzy's) followed by the same consequent arithmetic:
  scikit-fuzzy has no Tsukamoto/Zhao defuzzifier, and its generic Mamdani route (min
  implication, max aggregation, centroid) gives a different surface; its distance from ours is
  printed as information, not as a match.

Run: ``.venv/bin/python bench/bench_fuzzy.py`` (about 5 s).
"""

from __future__ import annotations

import math
import sys
import timeit
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
import skfuzzy

from boomstab_controller.core.inference import FuzzyGainScheduler, normalised_gains_reference
from boomstab_controller.core.membership import (
    INPUT_SET_FEET,
    INPUT_SET_PEAKS,
    big_inverse,
    mu_big,
    mu_small,
    small_inverse,
)
from boomstab_controller.core.rules import PAPER_RULE_BASE, RuleBase

FloatArray = npt.NDArray[np.float64]

#: Universe on which the skfuzzy input sets are sampled: every set's breakpoints lie on it, so
#: linear interpolation reproduces the triangles exactly (up to rounding).
SKFUZZY_UNIVERSE = np.linspace(-1.0, 1.0, 13)


class SkfuzzyRuleBase:
    """The 49 rules with scikit-fuzzy antecedents and Zhao's consequent step."""

    def __init__(self, rule_base: RuleBase = PAPER_RULE_BASE) -> None:
        self.input_sets = [skfuzzy.trimf(SKFUZZY_UNIVERSE, [a, b, c])
                           for b, (a, c) in zip(INPUT_SET_PEAKS, INPUT_SET_FEET, strict=True)]
        self.kp_big = rule_base.kp_big()
        self.kd_big = rule_base.kd_big()
        self.rules = rule_base.rules

    def strengths(self, x_norm: npt.ArrayLike, dx_norm: npt.ArrayLike) -> FloatArray:
        """Rule strengths, shape ``(n, 7, 7)``: skfuzzy memberships, product AND."""
        x_clipped = np.clip(np.atleast_1d(np.asarray(x_norm, dtype=np.float64)), -1.0, 1.0)
        dx_clipped = np.clip(np.atleast_1d(np.asarray(dx_norm, dtype=np.float64)), -1.0, 1.0)
        x_members = np.stack([skfuzzy.interp_membership(SKFUZZY_UNIVERSE, mf, x_clipped)
                              for mf in self.input_sets], axis=-1)
        dx_members = np.stack([skfuzzy.interp_membership(SKFUZZY_UNIVERSE, mf, dx_clipped)
                               for mf in self.input_sets], axis=-1)
        return np.asarray(x_members[:, :, None] * dx_members[:, None, :], dtype=np.float64)

    def normalised_gains(
        self, x_norm: npt.ArrayLike, dx_norm: npt.ArrayLike,
    ) -> tuple[FloatArray, FloatArray]:
        """K'_p, K'_d: skfuzzy rule strengths, then the inverse-of-output-set weighted mean."""
        strength = self.strengths(x_norm, dx_norm)
        rising, falling = big_inverse(strength), small_inverse(strength)
        total = strength.sum(axis=(1, 2))
        kp = (strength * np.where(self.kp_big, rising, falling)).sum(axis=(1, 2)) / total
        kd = (strength * np.where(self.kd_big, rising, falling)).sum(axis=(1, 2)) / total
        return kp, kd

    def mamdani_centroid(self, x_norm: float, dx_norm: float, *, points: int = 2001
                         ) -> tuple[float, float]:
        """skfuzzy's generic route for contrast: min implication, max aggregation, centroid."""
        universe = np.linspace(0.0, 1.0, points)
        small, big = mu_small(universe), mu_big(universe)
        strength = self.strengths(x_norm, dx_norm)[0]
        results = []
        for big_mask in (self.kp_big, self.kd_big):
            aggregated = np.zeros_like(universe)
            for rule in self.rules:
                consequent = big if big_mask[rule.row, rule.column] else small
                aggregated = np.fmax(aggregated,
                                     np.fmin(strength[rule.row, rule.column], consequent))
            results.append(float(skfuzzy.defuzz(universe, aggregated, 'centroid')))
        return results[0], results[1]


def evaluation_grid(per_axis: int = 61) -> tuple[FloatArray, FloatArray]:
    """Points on [-1.2, 1.2]^2 including every set peak and foot (multiples of 1/6)."""
    axis = np.unique(np.concatenate([np.linspace(-1.2, 1.2, per_axis),
                                     np.arange(-7, 8) / 6.0]))
    x_grid, dx_grid = np.meshgrid(axis, axis, indexing='ij')
    return x_grid.ravel(), dx_grid.ravel()


def _best_time(function: Callable[[], Any], *, number: int, repeat: int = 5) -> float:
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


def main() -> int:
    scheduler = FuzzyGainScheduler()
    skf = SkfuzzyRuleBase()
    x_points, dx_points = evaluation_grid()
    count = x_points.size

    reference = np.array([normalised_gains_reference(float(x), float(dx))
                          for x, dx in zip(x_points, dx_points, strict=True)])
    batch_kp, batch_kd = scheduler.normalised_gains(x_points, dx_points)
    scalar = np.array([scheduler.normalised_gains_scalar(float(x), float(dx))
                       for x, dx in zip(x_points, dx_points, strict=True)])
    skf_kp, skf_kd = skf.normalised_gains(x_points, dx_points)
    deviations = {
        'numpy batch': max(np.max(np.abs(batch_kp - reference[:, 0])),
                           np.max(np.abs(batch_kd - reference[:, 1]))),
        'active cell': float(np.max(np.abs(scalar - reference))),
        'skfuzzy': max(np.max(np.abs(skf_kp - reference[:, 0])),
                       np.max(np.abs(skf_kd - reference[:, 1]))),
    }
    print(f'rule base: 49 rules; {count} grid points on [-1.2, 1.2]^2 incl. all set edges')
    for name, deviation in deviations.items():
        print(f'  max |{name} - loop| over K\'p and K\'d: {deviation:.1e}')
    if max(deviations.values()) > 1e-12:
        print('MISMATCH above 1e-12', file=sys.stderr)
        return 1

    sample = list(zip(x_points[::97].tolist(), dx_points[::97].tolist(), strict=True))
    centroid_gap = max(
        max(abs(a - b) for a, b in zip(skf.mamdani_centroid(x, dx),
                                       normalised_gains_reference(x, dx), strict=True))
        for x, dx in sample)
    print(f'  (contrast) skfuzzy Mamdani min/max/centroid vs Zhao reading: max |dK\'| = '
          f'{centroid_gap:.3f} over {len(sample)} points (different reading, not a match)')

    points = list(zip(x_points[:200].tolist(), dx_points[:200].tolist(), strict=True))
    one_x, one_dx = np.array([0.1]), np.array([-0.25])

    def run_loop() -> None:
        for x, dx in points:
            normalised_gains_reference(x, dx)

    def run_cell() -> None:
        for x, dx in points:
            scheduler.normalised_gains_scalar(x, dx)

    def run_skf_one() -> None:
        for x, dx in points[:50]:
            skf.normalised_gains(x, dx)

    timings = {
        'loop (baseline, per point)': _best_time(run_loop, number=3) / len(points),
        'numpy batch (per point)': _best_time(
            lambda: scheduler.normalised_gains(x_points, dx_points), number=5) / count,
        'numpy 1-point call': _best_time(
            lambda: scheduler.normalised_gains(one_x, one_dx), number=500),
        'active cell (per point)': _best_time(run_cell, number=20) / len(points),
        'skfuzzy batch (per point)': _best_time(
            lambda: skf.normalised_gains(x_points, dx_points), number=5) / count,
        'skfuzzy 1-point call': _best_time(run_skf_one, number=2) / 50,
    }
    baseline = timings['loop (baseline, per point)']
    print('\nper evaluation of both gains (best of 5 repeats, same run):')
    for name, seconds in timings.items():
        print(f'  {name:28s} {seconds * 1e6:9.2f} us   loop/this = {baseline / seconds:7.1f}x')
    control_period = 1e-3  # s, the closed loop's control step (docs/interfaces.md, dt=1e-3)
    used = timings['active cell (per point)']
    print(f'\nController path (active cell) uses {used / control_period * 100:.2f} % of a '
          f'{control_period * 1e3:.0f} ms control period.')
    return 0 if math.isfinite(used) else 1


if __name__ == '__main__':
    sys.exit(main())
