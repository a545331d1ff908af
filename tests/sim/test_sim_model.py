"""The plain right-hand side, its compiled twin, and the component laws."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from boomstab_sim.core import model as m
from boomstab_sim.core.integrator import plant_rhs_jit
from boomstab_sim.core.params import PlantParams, load_plant_params, pack_params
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
        x[[m.S_PE1, m.S_PE2]] = rng.uniform(0, 3e7, size=2)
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
    # Pressures, position and spool stay put; only friction-free force balance is used.
    assert np.max(np.abs(dx[[m.S_PWE, m.S_PWR, m.S_P1, m.S_P2]])) < 1e-3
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
        flows.append(m.valve_flows(x, arr)[1])
    np.testing.assert_allclose(flows, params.valve_max_flow_m3s, rtol=1e-3)
    x[m.S_PWE] = x[m.S_PP] + 1e5  # load above supply: the compensator's check blocks
    assert m.valve_flows(x, arr)[1] == 0.0


def test_closed_counterbalance_valve_holds_load(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    x[m.S_PWE] = 1.5e5  # work port far below the chamber: only the CBV could pass flow
    q1 = m.link_flow(x[m.S_PWE], x[m.S_P1], 0.0, arr[m.P_R_EXT], arr)
    assert q1 == 0.0
    opened = m.link_flow(x[m.S_PWE], x[m.S_P1], 1.0, arr[m.P_R_EXT], arr)
    assert opened < 0.0


def test_counterbalance_pilot_has_hysteresis(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    half_band = 0.5 * params.cbv_hysteresis_pa
    pilot = params.cbv_pilot_ratio * (x[m.S_PWR] - params.atmospheric_pressure_abs_pa) + (
        x[m.S_P1] - params.atmospheric_pressure_abs_pa)
    x[m.S_PE1] = pilot - 0.9 * half_band
    assert m.plant_rhs(0.0, x, 0.0, arr)[m.S_PE1] == 0.0
    x[m.S_PE1] = pilot - 3.0 * half_band
    expected = 2.0 * half_band / params.cbv_time_constant_s
    assert m.plant_rhs(0.0, x, 0.0, arr)[m.S_PE1] == pytest.approx(expected, rel=1e-9)


def test_mass_scale_scales_inertia_and_gravity(params: PlantParams) -> None:
    light = pack_params(params, mass_scale=0.5)
    nominal = pack_params(params)
    assert light[m.P_MASS] == pytest.approx(0.5 * nominal[m.P_MASS])
    assert light[m.P_GRAVITY] == pytest.approx(0.5 * nominal[m.P_GRAVITY])
    with pytest.raises(ValueError, match='mass_scale'):
        pack_params(params, mass_scale=-1.0)


def test_cavitation_floor_keeps_pressure_absolute(params: PlantParams) -> None:
    arr = pack_params(params)
    x = initial_state(params)
    x[m.S_P2] = 0.5 * params.cavitation_pressure_abs_pa
    x[m.S_V] = 0.0
    assert m.plant_rhs(0.0, x, 0.0, arr)[m.S_P2] > 0.0


@pytest.mark.parametrize(('field', 'value', 'message'), [
    ('spool_wn_rad_s', 100.0, 'spool_wn_rad_s'),
    ('bulk_modulus_pa', -1.0, 'bulk_modulus_pa'),
    ('stroke_m', math.nan, 'stroke_m'),
    ('integrator_substeps', 0, 'integrator_substeps'),
    ('rod_diameter_m', 0.06, 'rod_diameter_m'),
])
def test_bad_parameters_are_rejected(field: str, value: float, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(PlantParams(), **{field: value})
