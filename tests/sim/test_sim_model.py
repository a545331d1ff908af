"""The plain right-hand side, its compiled twin, and the component laws."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from boomstab_sim.core import model as m
from boomstab_sim.core.integrator import plant_rhs_jit
from boomstab_sim.core.params import (
    PlantParams,
    cbv_pilot_time_constant_s,
    load_plant_params,
    pack_params,
)
from boomstab_sim.core.plant import initial_state


@pytest.fixture(scope='module')
def params() -> PlantParams:
    return load_plant_params()


def _random_states(params: PlantParams, count: int) -> list[np.ndarray]:
    rng = np.random.default_rng(1)
    states = []
    for _ in range(count):
        x = initial_state(params)
        x[m.S_UREF] = rng.uniform(-1, 1)
        x[m.S_XV] = rng.uniform(-1.05, 1.05)
        x[m.S_VV] = rng.uniform(-50, 50)
        x[[m.S_PP, m.S_PWE, m.S_PWR, m.S_P1, m.S_P2]] = rng.uniform(1e4, 2.5e7, size=5)
        x[m.S_X] = rng.uniform(-0.001, params.stroke_m + 0.001)
        x[m.S_V] = rng.uniform(-0.3, 0.3)
        x[[m.S_PX1, m.S_PX2]] = rng.uniform(1e4, 2.5e7, size=2)
        x[[m.S_Y1, m.S_Y2]] = rng.uniform(-0.2, 1.2, size=2)
        x[[m.S_DY1, m.S_DY2]] = rng.uniform(-500, 500, size=2)
        states.append(x)
    return states


def test_plain_and_compiled_rhs_agree(params: PlantParams) -> None:
    arr = pack_params(params)
    for x in _random_states(params, 50):
        for u in (-1.0, -0.3, 0.0, 0.7, 1.0):
            plain = m.plant_rhs(0.0, x, u, arr)
            compiled = plant_rhs_jit(0.0, x, u, arr)
            np.testing.assert_allclose(compiled, plain, rtol=1e-12, atol=1e-9)


def test_initial_state_is_at_rest(params: PlantParams) -> None:
    arr = pack_params(params)
    dx = m.plant_rhs(0.0, initial_state(params), 0.0, arr)
    # Pressures, position and spool stay put; only friction-free force balance is used. The
    # work ports lose nothing through the centre leakage (they sit at tank pressure) and the
    # CBV poppets rest pressed onto their seats.
    assert np.max(np.abs(dx[[m.S_PWE, m.S_PWR, m.S_P1, m.S_P2, m.S_PX1, m.S_PX2]])) < 1e-3
    assert np.array_equal(dx[[m.S_Y1, m.S_DY1, m.S_Y2, m.S_DY2]], [0.0, 0.0, 0.0, 0.0])
    assert abs(dx[m.S_V]) < 1e-9
    assert abs(dx[m.S_PP]) < 1e-3


def test_series_flow_solves_resistance_plus_orifice() -> None:
    resistance = 5e9
    gain = 3e-7
    for dp in (1e3, 1e5, 3e6, 2e7):
        q = m.series_flow(dp, gain, resistance)
        assert resistance * q + (q / gain) ** 2 == pytest.approx(dp, rel=1e-9)
    assert m.series_flow(-1e5, gain, resistance) == 0.0
    assert m.series_flow(1e5, 0.0, resistance) == 0.0


def test_signed_sqrt_is_odd_and_turbulent_far_from_zero() -> None:
    assert m.signed_sqrt(1e6, 1e4) == pytest.approx(1e3, rel=1e-3)
    assert m.signed_sqrt(-1e6, 1e4) == -m.signed_sqrt(1e6, 1e4)


def test_compensator_makes_flow_load_independent(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    x[m.S_XV] = 1.0
    flows = []
    for p_load in (20e5, 60e5, 120e5):
        x[m.S_PWE] = p_load
        flows.append(m.flows(x, arr)[m.F_PA])
    np.testing.assert_allclose(flows, params.valve_max_flow_m3s, rtol=1e-3)
    x[m.S_PWE] = x[m.S_PP] + 1e5  # load above supply: the compensator's check blocks
    assert m.flows(x, arr)[m.F_PA] == 0.0


def test_closed_counterbalance_valve_holds_load(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    x[m.S_PWE] = 1.5e5  # work port far below the chamber: only the CBV could pass flow
    q1 = m.link_flow(x[m.S_PWE], x[m.S_P1], 0.0, arr[m.P_R_EXT], arr)
    assert q1 == 0.0
    opened = m.link_flow(x[m.S_PWE], x[m.S_P1], 1.0, arr[m.P_R_EXT], arr)
    assert opened < 0.0


def test_cbv_force_balance_is_the_seeds_eq5_in_gauge_pressures() -> None:
    alpha = 3.0
    p_atm = 101325.0
    # Eq. 5: P1 + alpha * P_pilot against the spring, both gauge (vented spring chamber).
    assert m.cbv_pilot_equivalent(50e5 + p_atm, 20e5 + p_atm, p_atm, alpha) == pytest.approx(
        110e5)


def test_cbv_poppet_force_is_insensitive_to_port2_back_pressure(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    x[m.S_P1] = 120e5
    x[m.S_PX1] = 60e5
    x[m.S_P2] = 60e5
    x[m.S_PX2] = 80e5
    accelerations = []
    for p_port in (1.5e5, 40e5, 100e5):  # seated poppets: no flow force, only the balance
        x[m.S_PWE] = p_port
        x[m.S_PWR] = p_port
        x[m.S_Y1] = x[m.S_Y2] = 0.0
        x[m.S_DY1] = x[m.S_DY2] = 0.0
        dx = m.plant_rhs(0.0, x, 0.0, arr)
        accelerations.append((dx[m.S_DY1], dx[m.S_DY2]))
    assert accelerations[0] == pytest.approx(accelerations[1], rel=1e-12)
    assert accelerations[0] == pytest.approx(accelerations[2], rel=1e-12)


def test_cbv_poppet_statics_crack_span_and_reseat_band(params: PlantParams) -> None:
    arr = pack_params(params)
    crack, span = params.cbv_piston_crack_pa, params.cbv_piston_span_pa
    # At rest, without flow, the poppet balances at (P_eq - P_cr) / span of its stroke.
    for fraction in (0.1, 0.5, 0.9):
        acc = m.cbv_stroke_acceleration(fraction, 0.0, crack + fraction * span, 0.0, crack,
                                        span, arr)
        assert acc == pytest.approx(0.0, abs=1e-6)
    # Seal friction opposes the motion: opening needs P_eq higher by the friction, closing
    # lower by it, so the reseat band is twice the friction (<= 15 % of the setting).
    wn = params.cbv_poppet_wn_rad_s
    fast = 100.0 * params.cbv_friction_rate_1_s
    opening = m.cbv_stroke_acceleration(0.5, fast, crack + 0.5 * span, 0.0, crack, span, arr)
    closing = m.cbv_stroke_acceleration(0.5, -fast, crack + 0.5 * span, 0.0, crack, span, arr)
    damping = 2.0 * params.cbv_poppet_zeta * wn * fast
    assert (closing - damping) - (opening + damping) == pytest.approx(
        2.0 * wn * wn * params.cbv_friction_pa / span, rel=1e-6)
    assert 2.0 * params.cbv_friction_pa <= 0.15 * crack
    # Flow through the open poppet closes it (flow force grows with stroke**n and dp).
    with_flow = m.cbv_stroke_acceleration(0.5, 0.0, crack + 0.5 * span, 50e5, crack, span, arr)
    expected = -wn * wn * params.cbv_flow_force_coefficient * 0.5 ** params.cbv_opening_exponent \
        * 50e5 / span
    assert with_flow == pytest.approx(expected, rel=1e-9)


def test_poppet_rests_on_its_stops_only_while_pressed_onto_them() -> None:
    assert m.poppet_rates(0.0, 0.0, -1e6) == (0.0, 0.0)  # pressed onto the seat
    assert m.poppet_rates(0.0, 0.0, 1e6) == (0.0, 1e6)  # cracks: leaves the seat
    assert m.poppet_rates(1.0, 0.0, 1e6) == (0.0, 0.0)  # pressed onto the full-stroke stop
    assert m.poppet_rates(1.0, 0.0, -1e6) == (0.0, -1e6)  # starts closing
    assert m.poppet_rates(0.4, -20.0, 3e5) == (-20.0, 3e5)  # free in its stroke


def test_seat_impacts_are_inelastic() -> None:
    x = np.zeros(m.N_STATES)
    x[m.S_Y1], x[m.S_DY1] = -0.01, -300.0
    x[m.S_Y2], x[m.S_DY2] = 1.02, 200.0
    out = m.seat_impacts(x.copy())
    assert (out[m.S_Y1], out[m.S_DY1], out[m.S_Y2], out[m.S_DY2]) == (0.0, 0.0, 1.0, 0.0)
    x[m.S_Y1], x[m.S_DY1] = 0.3, -300.0  # in its stroke: untouched
    assert m.seat_impacts(x.copy())[m.S_DY1] == -300.0


def test_pilot_chamber_is_a_first_order_lag_through_its_capillary(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    x[m.S_PWR] = 40e5
    x[m.S_PWE] = x[m.S_PX1] = params.tank_pressure_abs_pa
    dx = m.plant_rhs(0.0, x, 0.0, arr)
    tau = cbv_pilot_time_constant_s(params, params.cbv_piston_span_pa)
    # d(px)/dt = (P_wr - px) / tau at the start (leakage to P_we is zero there)
    assert dx[m.S_PX1] == pytest.approx((x[m.S_PWR] - x[m.S_PX1]) / tau, rel=1e-9)
    g = math.pi * params.cbv_pilot_orifice_diameter_m ** 4 / (
        128.0 * params.oil_viscosity_pa_s * params.cbv_pilot_orifice_length_m)
    assert m.flows(x, arr)[m.F_PILOT1_IN] == pytest.approx(g * (x[m.S_PWR] - x[m.S_PX1]))


def test_centre_and_pilot_leakage_match_their_datasheets(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    x[m.S_PWE] = params.tank_pressure_abs_pa + 100e5
    x[m.S_PX1] = x[m.S_PWE] + 70e5
    q = m.flows(x, arr)
    # 0.00026 l/(min bar): 26 cm^3/min at 100 bar; Sun CBCA pilot section: 32 cm^3/min at 70 bar
    assert q[m.F_CENTRE_A] * 6e7 == pytest.approx(25.8, rel=0.01)
    assert q[m.F_PILOT1_LEAK] * 6e7 == pytest.approx(31.9, rel=0.01)


def test_mass_scale_scales_inertia_and_gravity(params: PlantParams) -> None:
    light = pack_params(params, mass_scale=0.5)
    nominal = pack_params(params)
    assert light[m.P_MASS] == pytest.approx(0.5 * nominal[m.P_MASS])
    assert light[m.P_GRAVITY] == pytest.approx(0.5 * nominal[m.P_GRAVITY])
    with pytest.raises(ValueError, match='mass_scale'):
        pack_params(params, mass_scale=-1.0)


def test_gas_release_raises_no_pressure_without_flow(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    # Rod chamber below the gas-release pressure, its work port at the same pressure, boom at
    # rest, no leakage into it: nothing flows in, so its pressure must not move.
    low = 0.5 * params.cavitation_pressure_abs_pa
    x[m.S_P2] = x[m.S_PWR] = x[m.S_PX1] = low
    x[m.S_V] = 0.0
    dx = m.plant_rhs(0.0, x, 0.0, arr)
    assert m.flows(x, arr)[m.F_LINK2] == 0.0
    assert dx[m.S_P2] == 0.0
    # Well above it the oil has its full bulk modulus; below it the compliance grows.
    assert m.beta_factor(params.atmospheric_pressure_abs_pa, arr) == pytest.approx(1.0, abs=1e-9)
    assert m.beta_factor(params.cavitation_pressure_abs_pa, arr) == pytest.approx(0.5)
    assert m.beta_factor(low, arr) < 1e-2


@pytest.mark.parametrize(('field', 'value', 'message'), [
    ('spool_wn_rad_s', 100.0, 'spool_wn_rad_s'),
    ('bulk_modulus_pa', -1.0, 'bulk_modulus_pa'),
    ('stroke_m', math.nan, 'stroke_m'),
    ('integrator_substeps', 0, 'integrator_substeps'),
    ('rod_diameter_m', 0.06, 'rod_diameter_m'),
    ('cbv_friction_pa', 20e5, 'cbv_friction_pa'),
    ('cbv_piston_crack_pa', 300e5, 'cbv_piston_crack_pa'),
    ('cbv_opening_exponent', 0.5, 'cbv_opening_exponent'),
])
def test_bad_parameters_are_rejected(field: str, value: float, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(PlantParams(), **{field: value})
