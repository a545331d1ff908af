"""Accuracy of the estimator against a simulation's truth (the ``estimator`` metrics block)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ['ESTIMATOR_TARGETS', 'accuracy_from_run', 'estimator_accuracy', 'targets_met']

# Targets of issue 3 on the paper scenario with shipped parameters and default sensor noise.
ESTIMATOR_TARGETS = {
    'pressure_rmse_fraction_of_max': 0.05,  # RMSE <= 5 % of the largest chamber pressure
    'position_rmse_m': 5e-3,  # m
    'position_final_error_m': 5e-3,  # m
}


def _rmse(estimate: npt.ArrayLike, truth: npt.ArrayLike, name: str) -> float:
    est = np.asarray(estimate, dtype=np.float64).ravel()
    tru = np.asarray(truth, dtype=np.float64).ravel()
    if est.shape != tru.shape or est.size == 0:
        raise ValueError(f'{name}: estimate and truth must be non-empty and of equal length '
                         f'(got {est.size} and {tru.size})')
    return float(np.sqrt(np.mean((est - tru) ** 2)))


def estimator_accuracy(
    *,
    p_chamber_piston_estimate: npt.ArrayLike,
    p_chamber_piston_true: npt.ArrayLike,
    p_chamber_rod_estimate: npt.ArrayLike,
    p_chamber_rod_true: npt.ArrayLike,
    position_estimate: npt.ArrayLike,
    position_true: npt.ArrayLike,
) -> dict[str, float]:
    """The ``estimator`` block of metrics.json over a whole run (SI: Pa, m).

    Returns:
        ``p_chamber_piston_rmse_pa``, ``p_chamber_rod_rmse_pa``, ``position_rmse_m`` and
        ``position_final_error_m`` (absolute error at the last sample).

    Raises:
        ValueError: Arrays of different lengths, empty, or holding non-finite values.
    """
    block = {
        'p_chamber_piston_rmse_pa': _rmse(p_chamber_piston_estimate, p_chamber_piston_true,
                                          'p_chamber_piston'),
        'p_chamber_rod_rmse_pa': _rmse(p_chamber_rod_estimate, p_chamber_rod_true,
                                       'p_chamber_rod'),
        'position_rmse_m': _rmse(position_estimate, position_true, 'position'),
        'position_final_error_m': abs(float(np.asarray(position_estimate).ravel()[-1])
                                      - float(np.asarray(position_true).ravel()[-1])),
    }
    for key, value in block.items():
        if not math.isfinite(value):
            raise ValueError(f'{key}: not finite (non-finite samples in the input)')
    return block


def targets_met(block: dict[str, float], *, p_chamber_max_pa: float) -> dict[str, bool]:
    """Which of issue 3's targets a block meets, given the run's largest chamber pressure."""
    limit = ESTIMATOR_TARGETS['pressure_rmse_fraction_of_max'] * p_chamber_max_pa
    return {
        'p_chamber_piston_rmse_pa': block['p_chamber_piston_rmse_pa'] <= limit,
        'p_chamber_rod_rmse_pa': block['p_chamber_rod_rmse_pa'] <= limit,
        'position_rmse_m': block['position_rmse_m'] <= ESTIMATOR_TARGETS['position_rmse_m'],
        'position_final_error_m': (block['position_final_error_m']
                                   <= ESTIMATOR_TARGETS['position_final_error_m']),
    }


def accuracy_from_run(record: Any) -> dict[str, float]:
    """The ``estimator`` block from a run record, or ``{}`` if it has no estimator signals.

    ``record`` needs mappings ``estimator`` (``p_chamber_piston``, ``p_chamber_rod``, ``x_hat``)
    and ``signals`` (the plant truth ``p_chamber_piston``, ``p_chamber_rod``, ``position``), as
    ``boomstab_sim.core.run_record.RunRecord`` has.
    """
    estimate = record.estimator
    if not estimate:
        return {}
    truth = record.signals
    return estimator_accuracy(
        p_chamber_piston_estimate=estimate['p_chamber_piston'],
        p_chamber_piston_true=truth['p_chamber_piston'],
        p_chamber_rod_estimate=estimate['p_chamber_rod'],
        p_chamber_rod_true=truth['p_chamber_rod'],
        position_estimate=estimate['x_hat'], position_true=truth['position'])
