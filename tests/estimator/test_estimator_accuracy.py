from __future__ import annotations

import numpy as np
import pytest

from boomstab_estimator.core.accuracy import estimator_accuracy, targets_met


def test_block_values():
    truth = np.array([80e5, 90e5, 100e5, 90e5])
    block = estimator_accuracy(
        p_chamber_piston_estimate=truth + 2e5, p_chamber_piston_true=truth,
        p_chamber_rod_estimate=np.array([1e5, 2e5, 3e5, 4e5]),
        p_chamber_rod_true=np.array([1e5, 2e5, 3e5, 0e5]),
        position_estimate=[0.0, 0.1, 0.2, 0.303], position_true=[0.0, 0.1, 0.2, 0.3])
    assert set(block) == {'p_chamber_piston_rmse_pa', 'p_chamber_rod_rmse_pa',
                          'position_rmse_m', 'position_final_error_m'}
    assert block['p_chamber_piston_rmse_pa'] == pytest.approx(2e5)
    assert block['p_chamber_rod_rmse_pa'] == pytest.approx(2e5)
    assert block['position_rmse_m'] == pytest.approx(1.5e-3)
    assert block['position_final_error_m'] == pytest.approx(3e-3)
    met = targets_met(block, p_chamber_max_pa=100e5)
    assert met == {'p_chamber_piston_rmse_pa': True, 'p_chamber_rod_rmse_pa': True,
                   'position_rmse_m': True, 'position_final_error_m': True}
    assert not targets_met(block, p_chamber_max_pa=30e5)['p_chamber_piston_rmse_pa']


def test_mismatched_or_bad_arrays_are_errors():
    with pytest.raises(ValueError, match='p_chamber_piston'):
        estimator_accuracy(p_chamber_piston_estimate=[1.0, 2.0], p_chamber_piston_true=[1.0],
                           p_chamber_rod_estimate=[1.0], p_chamber_rod_true=[1.0],
                           position_estimate=[1.0], position_true=[1.0])
    with pytest.raises(ValueError, match='not finite'):
        estimator_accuracy(p_chamber_piston_estimate=[np.nan], p_chamber_piston_true=[1.0],
                           p_chamber_rod_estimate=[1.0], p_chamber_rod_true=[1.0],
                           position_estimate=[1.0], position_true=[1.0])
