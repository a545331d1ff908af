from __future__ import annotations

import itertools
import math

import pytest

from boomstab_estimator.core.chamber import (
    BumplessSource,
    ChamberSource,
    ValveBlock,
    build_up_step,
    cbv_opening,
    chamber_sources,
    fed_chamber_pressure,
    link_flow,
    series_flow,
)
from boomstab_estimator.core.modes import EstimatorMode

ATM = 101325.0
BLOCK = ValveBlock(check_flow_gain=7.5e-7, cbv_flow_gain=3.3e-7, cbv_crack_pa=205e5,
                   cbv_span_pa=30e5, pilot_ratio=3.0, line_resistance=5e9, atmospheric_pa=ATM)
SEALED = ValveBlock(check_flow_gain=0.0, cbv_flow_gain=0.0, cbv_crack_pa=205e5,
                    cbv_span_pa=30e5, pilot_ratio=3.0, line_resistance=5e9, atmospheric_pa=ATM)


def test_fed_chamber_pressure_is_eq_20():
    assert fed_chamber_pressure(100e5, 1e-4, 3e8, 5e9) == pytest.approx(100e5 - 5.3e9 * 1e-4)
    assert fed_chamber_pressure(42e5, 0.0, 3e8, 5e9) == 42e5  # Eqs. 25-27 with no flow


@pytest.mark.parametrize('dp', [1.0, 1e3, 1e5, 1e7])
def test_series_flow_solves_r_q_plus_orifice(dp):
    q = series_flow(dp, 3.3e-7, 5e9)
    assert q > 0
    assert 5e9 * q + (q / 3.3e-7) ** 2 == pytest.approx(dp, rel=1e-9)
    assert series_flow(-dp, 3.3e-7, 5e9) == 0.0
    assert series_flow(dp, 0.0, 5e9) == 0.0


def test_cbv_opening_between_cracking_and_full_open():
    assert cbv_opening(200e5, 205e5, 30e5) == 0.0
    assert cbv_opening(220e5, 205e5, 30e5) == pytest.approx(0.5)
    assert cbv_opening(300e5, 205e5, 30e5) == 1.0


def test_link_flow_directions():
    # Port above chamber: in through the one-way valve.
    assert link_flow(BLOCK, 90e5, 80e5, ATM) > 0
    # Chamber above port, counterbalance not piloted (80 bar < 205 bar): sealed.
    assert link_flow(BLOCK, 10e5, 80e5, ATM) == 0.0
    # Piloted open by the other port (3 * 60 bar + 80 bar > 235 bar): out.
    assert link_flow(BLOCK, 10e5, 80e5, 61e5 + ATM) < 0


def test_sealed_build_up_is_the_analytic_integral():
    volume, beta, inflow, dt = 1e-4, 1.34e9, 2e-5, 1e-3
    p = build_up_step(80e5, dt, volume_m3=volume, bulk_modulus_pa=beta,
                      motion_inflow_m3s=inflow, block=SEALED, p_work=ATM, p_pilot=ATM,
                      p_floor=2e4)
    assert p == pytest.approx(80e5 + beta / volume * inflow * dt, rel=1e-9)
    emptied = build_up_step(5e5, dt, volume_m3=volume, bulk_modulus_pa=beta,
                            motion_inflow_m3s=-10 * inflow, block=SEALED, p_work=ATM, p_pilot=ATM,
                            p_floor=2e4)
    assert emptied == 2e4  # never below the cavitation floor


def test_build_up_through_an_open_check_relaxes_to_the_port_without_overshoot():
    p = 50e5
    history = []
    for _ in range(200):
        p = build_up_step(p, 1e-3, volume_m3=1e-4, bulk_modulus_pa=1.34e9,
                          motion_inflow_m3s=0.0, block=BLOCK, p_work=90e5, p_pilot=ATM,
                          p_floor=2e4)
        history.append(p)
    assert all(b >= a for a, b in itertools.pairwise(history))
    assert history[-1] <= 90e5 + 1.0  # Pa: solver tolerance
    assert history[-1] == pytest.approx(90e5, abs=1e3)


def test_build_up_is_stable_with_a_huge_step():
    p = build_up_step(80e5, 10.0, volume_m3=1e-5, bulk_modulus_pa=1.34e9, motion_inflow_m3s=0.0,
                      block=BLOCK, p_work=30e5, p_pilot=100e5 + ATM, p_floor=2e4)
    assert 30e5 <= p <= 80e5
    assert math.isfinite(p)


def test_bumpless_hand_over_starts_at_the_old_estimate_and_decays():
    blend = BumplessSource(0.02)
    blend.switch(1.0, previous_estimate=70e5, new_source_value=40e5)
    assert blend.output(1.0, 40e5) == pytest.approx(70e5)
    assert blend.output(1.02, 40e5) == pytest.approx(40e5 + 30e5 / math.e)
    assert blend.output(2.0, 41e5) == 41e5


@pytest.mark.parametrize(('mode', 'expected'), [
    (EstimatorMode.EXTENSION, (ChamberSource.WORK_PORT, ChamberSource.BUILD_UP)),
    (EstimatorMode.RETRACTION, (ChamberSource.BUILD_UP, ChamberSource.WORK_PORT)),
    (EstimatorMode.STOP_AFTER_EXTENSION, (ChamberSource.BUILD_UP, ChamberSource.WORK_PORT)),
    (EstimatorMode.STOP_AFTER_RETRACTION, (ChamberSource.WORK_PORT, ChamberSource.WORK_PORT)),
])
def test_sources_per_mode_follow_section_4_1(mode, expected):
    sources = chamber_sources(mode, EstimatorMode.STOP_AFTER_EXTENSION,
                              stop_after_retraction_piston=ChamberSource.WORK_PORT,
                              stop_after_retraction_rod=ChamberSource.WORK_PORT)
    assert sources == expected


def test_rest_uses_the_remembered_stop_equations():
    kwargs = {'stop_after_retraction_piston': ChamberSource.BUILD_UP,
              'stop_after_retraction_rod': ChamberSource.WORK_PORT}
    assert chamber_sources(EstimatorMode.REST, EstimatorMode.STOP_AFTER_RETRACTION,
                           **kwargs) == (ChamberSource.BUILD_UP, ChamberSource.WORK_PORT)
