from __future__ import annotations

import math

import pytest

from boomstab_estimator.core.valve import SpoolModel, supply_pressure, valve_flows


def test_spool_step_follows_the_slew_limit_then_settles():
    spool = SpoolModel(wn_rad_s=389.0, zeta=0.7, full_stroke_time_s=0.0169)
    positions = [spool.step(1.0, 1e-3) for _ in range(60)]
    assert positions[7] < 0.6  # still slewing after 8 ms (full stroke takes 16.9 ms)
    assert positions[-1] == pytest.approx(1.0, abs=1e-3)
    assert max(positions) < 1.05  # zeta 0.7: a few percent at most


def test_static_spool_is_the_command():
    spool = SpoolModel(wn_rad_s=0.0, zeta=0.7, full_stroke_time_s=0.0)
    assert spool.step(0.4, 1e-3) == 0.4
    assert spool.step(-2.0, 1e-3) == -1.0


def test_flows_meter_in_the_open_side_and_meter_out_the_other():
    kwargs = {'valve_max_flow_m3s': 1.9e-4, 'compensator_dp_pa': 10e5,
              'meter_out_gain_ratio': 1.0, 'tank_pressure_abs_pa': 1e5}
    q_e, q_r = valve_flows(0.5, p_work_extend=100e5, p_work_retract=11e5, **kwargs)
    assert q_e == pytest.approx(0.95e-4)
    assert q_r == pytest.approx(-0.5 * 1.9e-4 / math.sqrt(10e5) * math.sqrt(10e5))
    q_e, q_r = valve_flows(-1.0, p_work_extend=1e5, p_work_retract=50e5, **kwargs)
    assert q_e == 0.0
    assert q_r == pytest.approx(1.9e-4)


def test_meter_in_flow_drops_when_the_supply_cannot_hold_the_compensator_drop():
    kwargs = {'valve_max_flow_m3s': 1.9e-4, 'compensator_dp_pa': 10e5,
              'meter_out_gain_ratio': 1.0, 'tank_pressure_abs_pa': 1e5}
    full, _ = valve_flows(1.0, p_work_extend=100e5, p_work_retract=1e5,
                          supply_pressure_abs_pa=150e5, **kwargs)
    assert full == pytest.approx(1.9e-4)
    _, limited = valve_flows(-1.0, p_work_extend=1e5, p_work_retract=147.5e5,
                             supply_pressure_abs_pa=150e5, **kwargs)
    assert limited == pytest.approx(1.9e-4 * math.sqrt(2.5e5 / 10e5))
    _, none = valve_flows(-1.0, p_work_extend=1e5, p_work_retract=151e5,
                          supply_pressure_abs_pa=150e5, **kwargs)
    assert none == 0.0


def test_supply_pressure_rises_with_the_surplus_over_the_relief():
    low = supply_pressure(relief_abs_pa=151e5, relief_override_pa=5e5, pump_flow_m3s=4.5e-4,
                          valve_flow_m3s=4.5e-4)
    high = supply_pressure(relief_abs_pa=151e5, relief_override_pa=5e5, pump_flow_m3s=4.5e-4,
                           valve_flow_m3s=0.0)
    assert low == pytest.approx(151e5)
    assert high == pytest.approx(156e5)
