from __future__ import annotations

import dataclasses
import math

import pytest

from boomstab_estimator.core import Estimator, EstimatorMode, EstimatorParams
from boomstab_estimator.core.chamber import ChamberSource, chamber_sources
from boomstab_estimator.core.load import LoadEstimator

ATM = 101325.0
A1 = math.pi / 4 * 0.05**2
A2 = math.pi / 4 * (0.05**2 - 0.025**2)


def test_static_pressures_balance_the_averaged_force():
    load = LoadEstimator(piston_area_m2=A1, rod_side_area_m2=A2, atmospheric_pa=ATM,
                         average_time_s=0.5)
    load.reset(76e5, 3e5)
    for _ in range(5000):  # 5 s of motion at 90 / 20 bar
        load.update(90e5, 20e5, 1e-3)
    assert load.force_n == pytest.approx(load.net_force(90e5, 20e5), rel=1e-3)
    p1 = load.static_pressure(side='piston', p_other=20e5)
    assert p1 == pytest.approx(90e5, rel=1e-3)
    assert load.static_pressure(side='rod', p_other=90e5) == pytest.approx(20e5, rel=1e-2)
    with pytest.raises(ValueError, match='side'):
        load.static_pressure(side='top', p_other=0.0)


def test_before_any_motion_both_chambers_are_sealed():
    assert chamber_sources(EstimatorMode.REST, EstimatorMode.REST,
                           stop_after_retraction_piston=ChamberSource.WORK_PORT,
                           stop_after_retraction_rod=ChamberSource.WORK_PORT) == (
        ChamberSource.BUILD_UP, ChamberSource.BUILD_UP)
    params = EstimatorParams()
    est = Estimator(params)
    out = est.update(0.0, ATM, ATM, 0.0, 0.0)
    assert out.p_chamber_piston == params.initial_p_chamber_piston_abs_pa
    assert out.p_chamber_rod == params.initial_p_chamber_rod_abs_pa


def test_sealed_chamber_is_pulled_to_the_load_balance_after_a_stop():
    # Extension at steady 90 bar / 20 bar teaches the load; after the stop the piston side is
    # sealed (build-up) with an offset, and the rod side follows its port: P1 must go back to
    # the balance within a few static_correction_time_s.
    params = dataclasses.replace(EstimatorParams(), initial_position_m=0.1)
    est = Estimator(params)
    q = params.valve_max_flow_m3s
    p_we = 90e5 + (params.r1_pa_s_m3 + params.r_trans_extend_pa_s_m3) * q
    t = 0.0
    for _ in range(2000):
        est.update(t, p_we, 20e5, 1.0, 1.0)
        t += 1e-3
    learnt = LoadEstimator(piston_area_m2=params.piston_area_m2,
                           rod_side_area_m2=params.rod_side_area_m2,
                           atmospheric_pa=params.atmospheric_pressure_abs_pa,
                           average_time_s=params.load_average_time_s)
    learnt.force_n = est.load_force_n
    balance = learnt.static_pressure(side='piston', p_other=20e5)
    out = None
    for _ in range(3000):
        out = est.update(t, 60e5, 20e5, 0.0, 0.0)
        t += 1e-3
    assert out is not None
    assert out.mode in (EstimatorMode.STOP_AFTER_EXTENSION, EstimatorMode.REST)
    assert out.p_chamber_piston == pytest.approx(balance, abs=0.2e5)
    off = Estimator(dataclasses.replace(params, static_correction_time_s=0.0))
    t = 0.0
    for _ in range(2000):
        off.update(t, p_we, 20e5, 1.0, 1.0)
        t += 1e-3
    for _ in range(3000):
        later = off.update(t, 60e5, 20e5, 0.0, 0.0).p_chamber_piston
        t += 1e-3
    # Without the correction the stop transient's offset stays (here the sealed chamber ends
    # on its one-way valve at the 60 bar port pressure).
    assert abs(later - balance) > 5e5
