"""Estimator core (Section 4 of the seed): pure numpy/scipy, time passed explicitly."""

from __future__ import annotations

from boomstab_estimator.core.estimator import Estimate, Estimator
from boomstab_estimator.core.modes import EstimatorMode
from boomstab_estimator.core.params import (
    EstimatorParams,
    default_estimator_param_path,
    load_estimator_params,
)

__all__ = [
    'Estimate',
    'Estimator',
    'EstimatorMode',
    'EstimatorParams',
    'default_estimator_param_path',
    'load_estimator_params',
]
