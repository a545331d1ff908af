"""Data-driven normalisation ranges of x_error and dx_error (seed Section 5).

The seed determines the ranges "by operating the actuator at different input signals, actuator
positions, and under maximum load conditions". :func:`ranges_from_signals` takes the filtered
``x_error`` and ``dx_error`` of such runs (the command ``boomstab ranges`` produces them from
the uncontrolled plant) and returns their extremes widened by a margin;
:func:`render_ranges_file` writes them as an estimator parameter file that overlays the shipped
one (only the four range keys).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from boomstab_estimator.core.params import NODE_NAME

__all__ = ['NormalisationRanges', 'ranges_from_signals', 'render_ranges_file']

_MIN_SIDE_FRACTION = 0.05  # a one-sided signal still gets 5 % of the other side (reasoning)


@dataclass(frozen=True, kw_only=True)
class NormalisationRanges:
    """The four range parameters of :class:`EstimatorParams` (m and m/s)."""

    x_error_min_m: float
    x_error_max_m: float
    dx_error_min_m_s: float
    dx_error_max_m_s: float

    def __post_init__(self) -> None:
        if not self.x_error_min_m < 0.0 < self.x_error_max_m:
            raise ValueError('x_error_min_m: the range must satisfy min < 0 < max')
        if not self.dx_error_min_m_s < 0.0 < self.dx_error_max_m_s:
            raise ValueError('dx_error_min_m_s: the range must satisfy min < 0 < max')


def _extremes(signals: Iterable[npt.ArrayLike], margin: float, name: str) -> tuple[float, float]:
    arrays = [np.asarray(s, dtype=np.float64).ravel() for s in signals]
    values = np.concatenate(arrays) if arrays else np.empty(0)
    values = values[np.isfinite(values)]
    if values.size == 0:
        raise ValueError(f'{name}: no finite samples to take a range from')
    low = float(min(values.min(), 0.0)) * margin
    high = float(max(values.max(), 0.0)) * margin
    largest = max(-low, high)
    if largest <= 0.0:
        raise ValueError(f'{name}: all samples are zero, no range can be taken')
    low = min(low, -_MIN_SIDE_FRACTION * largest)
    high = max(high, _MIN_SIDE_FRACTION * largest)
    return low, high


def ranges_from_signals(
    x_errors: Iterable[npt.ArrayLike],
    dx_errors: Iterable[npt.ArrayLike],
    *,
    margin: float = 1.1,
) -> NormalisationRanges:
    """Normalisation ranges from the x_error and dx_error of several runs.

    Args:
        x_errors: Per run, the high-passed x_error samples (m).
        dx_errors: Per run, the dx_error samples (m/s).
        margin: Factor (>= 1) applied to the extremes so the full data range maps inside
            [-1, 1] with some headroom.

    Raises:
        ValueError: No finite or only zero samples, or margin below 1.
    """
    if not margin >= 1.0:
        raise ValueError(f'margin: must be >= 1, got {margin!r}')
    x_low, x_high = _extremes(x_errors, margin, 'x_error')
    dx_low, dx_high = _extremes(dx_errors, margin, 'dx_error')
    return NormalisationRanges(x_error_min_m=x_low, x_error_max_m=x_high,
                               dx_error_min_m_s=dx_low, dx_error_max_m_s=dx_high)


def render_ranges_file(ranges: NormalisationRanges, *, provenance: Sequence[str]) -> str:
    """An ``estimator_node`` parameter file holding only the four ranges, with comments.

    Args:
        ranges: The ranges.
        provenance: Comment lines saying how the ranges were obtained (grid, plant file, date).
    """
    lines = ['# Normalisation ranges of x_error and dx_error (seed Section 5), from data.']
    lines += [f'# {line}' for line in provenance]
    lines += [
        '# Overlay on boomstab_estimator/config/estimator_node.yaml (only these keys).',
        f'/**/{NODE_NAME}:',
        '  ros__parameters:',
        f'    x_error_min_m: {ranges.x_error_min_m!r}        # m, min of x_error x margin',
        f'    x_error_max_m: {ranges.x_error_max_m!r}        # m, max of x_error x margin',
        f'    dx_error_min_m_s: {ranges.dx_error_min_m_s!r}  # m/s, min of dx_error x margin',
        f'    dx_error_max_m_s: {ranges.dx_error_max_m_s!r}  # m/s, max of dx_error x margin',
    ]
    return '\n'.join(lines) + '\n'
