from __future__ import annotations

import pytest

from boomstab_estimator.core import EstimatorParams
from boomstab_estimator.core.position import chamber_volumes, clamp_to_stroke, position_increment

P = EstimatorParams()


def test_volumes_are_eqs_30_31():
    v1, v2 = chamber_volumes(0.1, P)
    assert v1 == pytest.approx(P.piston_dead_volume_m3 + P.piston_area_m2 * 0.1)
    assert v2 == pytest.approx(P.rod_max_volume_m3 - P.rod_side_area_m2 * 0.1)
    assert chamber_volumes(-1.0, P) == chamber_volumes(0.0, P)
    assert clamp_to_stroke(1.0, P) == P.stroke_m


def test_incompressible_flow_moves_the_piston_by_volume_over_area():
    vol = 1e-5
    assert position_increment(0.1, side='piston', valve_volume_m3=vol, dp_chamber=0.0,
                              dp_work=0.0, params=P) == pytest.approx(vol / P.piston_area_m2)
    assert position_increment(0.1, side='rod', valve_volume_m3=vol, dp_chamber=0.0,
                              dp_work=0.0, params=P) == pytest.approx(-vol / P.rod_side_area_m2)


def test_rising_pressure_takes_volume_from_the_motion_eq_34():
    x, dp = 0.1, 10e5
    v1, v2 = chamber_volumes(x, P)
    expected = -(v1 / P.bulk_modulus_piston_pa * dp
                 + P.line_volume_extend_m3 / P.bulk_modulus_line_pa * dp) / P.piston_area_m2
    assert position_increment(x, side='piston', valve_volume_m3=0.0, dp_chamber=dp, dp_work=dp,
                              params=P) == pytest.approx(expected)
    # Rod side (Eq. 33): pressure rising with no inflow means the piston moved to compress it.
    rod = position_increment(x, side='rod', valve_volume_m3=0.0, dp_chamber=dp, dp_work=0.0,
                             params=P)
    assert rod == pytest.approx(v2 / P.bulk_modulus_rod_pa * dp / P.rod_side_area_m2)


def test_unknown_side_is_an_error():
    with pytest.raises(ValueError, match='side'):
        position_increment(0.1, side='left', valve_volume_m3=0.0, dp_chamber=0.0, dp_work=0.0,
                           params=P)
