from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from boomstab_estimator.core import load_estimator_params
from boomstab_estimator.core.ranges import (
    NormalisationRanges,
    ranges_from_signals,
    render_ranges_file,
)


def test_ranges_are_the_extremes_times_the_margin():
    ranges = ranges_from_signals([np.array([-2e-4, 1e-4]), [3e-4, np.nan]],
                                 [np.array([-0.02, 0.05])], margin=1.2)
    assert ranges.x_error_min_m == pytest.approx(-2.4e-4)
    assert ranges.x_error_max_m == pytest.approx(3.6e-4)
    assert ranges.dx_error_min_m_s == pytest.approx(-0.024)
    assert ranges.dx_error_max_m_s == pytest.approx(0.06)


def test_one_sided_data_still_gives_a_range_around_zero():
    ranges = ranges_from_signals([[1e-4, 2e-4]], [[-0.1, -0.05]], margin=1.0)
    assert ranges.x_error_min_m == pytest.approx(-0.05 * 2e-4)
    assert ranges.dx_error_max_m_s == pytest.approx(0.05 * 0.1)


@pytest.mark.parametrize(('x_errors', 'message'), [
    ([[0.0, 0.0]], 'x_error: all samples are zero'),
    ([[np.nan]], 'x_error: no finite samples'),
    ([], 'x_error: no finite samples'),
])
def test_unusable_data_is_an_error(x_errors, message):
    with pytest.raises(ValueError, match=message):
        ranges_from_signals(x_errors, [[0.1]])


def test_margin_below_one_is_rejected():
    with pytest.raises(ValueError, match='margin'):
        ranges_from_signals([[1.0]], [[1.0]], margin=0.9)


def test_rendered_file_overlays_the_shipped_parameters(tmp_path: Path):
    ranges = NormalisationRanges(x_error_min_m=-3e-4, x_error_max_m=2e-4,
                                 dx_error_min_m_s=-0.03, dx_error_max_m_s=0.04)
    path = tmp_path / 'ranges.yaml'
    path.write_text(render_ranges_file(ranges, provenance=['grid: test']), encoding='utf-8')
    text = path.read_text(encoding='utf-8')
    assert '# grid: test' in text
    params = load_estimator_params(overlays=(path,))
    assert (params.x_error_min_m, params.x_error_max_m) == (-3e-4, 2e-4)
    assert (params.dx_error_min_m_s, params.dx_error_max_m_s) == (-0.03, 0.04)
