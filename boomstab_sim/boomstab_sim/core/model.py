"""The plant's right-hand side as a plain function ``plant_rhs(t, x, u, params) -> dx``.

This module is plain Python: calling :func:`plant_rhs` runs it in the interpreter.
:mod:`boomstab_sim.core.integrator` compiles the very same functions with numba (they are
marked ``register_jitable``, which leaves them untouched for the interpreter), so the compiled
and the plain right-hand side compute the same numbers.

States (SI, pressures absolute):

====  ==================  =========================================================
 idx   name                meaning
====  ==================  =========================================================
 0     spool_reference     slew-limited spool reference (fraction of full opening)
 1     spool_position      x_v of Eq. 3 (fraction, + = P->A extend)
 2     spool_velocity      dx_v/dt (1/s)
 3     p_pump              pump line (Pa)
 4     p_work_extend       extension work port P_we (Pa)
 5     p_work_retract      retraction work port P_wr (Pa)
 6     p_chamber_piston    P1 (Pa)
 7     p_chamber_rod       P2 (Pa)
 8     position            x (m), 0 = fully retracted
 9     velocity            dx/dt (m/s)
 10    cbv_piston_pilot    lagged pilot-equivalent pressure of the piston-side CBV (Pa gauge)
 11    cbv_rod_pilot       lagged pilot-equivalent pressure of the rod-side CBV (Pa gauge)
====  ==================  =========================================================
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba.extending import register_jitable

Array = npt.NDArray[np.float64]

STATE_NAMES = (
    'spool_reference', 'spool_position', 'spool_velocity', 'p_pump', 'p_work_extend',
    'p_work_retract', 'p_chamber_piston', 'p_chamber_rod', 'position', 'velocity',
    'cbv_piston_pilot', 'cbv_rod_pilot',
)
S_UREF = 0
S_XV = 1
S_VV = 2
S_PP = 3
S_PWE = 4
S_PWR = 5
S_P1 = 6
S_P2 = 7
S_X = 8
S_V = 9
S_PE1 = 10
S_PE2 = 11
N_STATES = 12

# Indices of the five pressure nodes (for the cavitation-floor bulk-modulus factors).
PRESSURE_STATES = (S_PP, S_PWE, S_PWR, S_P1, S_P2)

# Layout of the numeric parameter array (filled by params.pack_params).
P_PUMP_FLOW = 0
P_RELIEF_ABS = 1
P_RELIEF_GAIN = 2
P_V_PUMP = 3
P_ATM = 4
P_TANK = 5
P_PC = 6
P_KQ = 7
P_KOUT = 8
P_SPOOL_WN = 9
P_SPOOL_ZETA = 10
P_SPOOL_RATE = 11
P_SPOOL_RATE_GAIN = 12
P_DP_LIN = 13
P_V_WORK = 14
P_R_EXT = 15
P_R_RET = 16
P_K_CHECK = 17
P_ALPHA = 18
P_K_CBV = 19
P_CBV1_CRACK = 20
P_CBV1_SPAN = 21
P_CBV2_CRACK = 22
P_CBV2_SPAN = 23
P_CBV_TAU = 24
P_CBV_HYST = 25
P_A1 = 26
P_A2 = 27
P_STROKE = 28
P_V1_DEAD = 29
P_V2_DEAD = 30
P_BETA = 31
P_CAV = 32
P_CAV_KNEE = 33
P_CAV_TAU = 34
P_LEAK = 35
P_MASS = 36
P_MASS_SLOPE = 37
P_GRAVITY = 38
P_F_COULOMB = 39
P_F_STATIC = 40
P_V_STRIBECK = 41
P_VISCOUS = 42
P_V_SMOOTH = 43
P_STOP_K = 44
P_STOP_C = 45
N_PARAMS = 46

_BETA_FACTOR_MIN = 1e-3  # bulk-modulus factor below the cavitation floor (regularisation)


@register_jitable
def signed_sqrt(dp: float, dp_lin: float) -> float:
    """Orifice law sign(dp)*sqrt(|dp|), laminar (linear) below ``dp_lin`` (Pa)."""
    return dp / math.sqrt(math.sqrt(dp * dp + dp_lin * dp_lin))


@register_jitable
def series_flow(dp: float, orifice_gain: float, resistance: float) -> float:
    """Flow through a linear resistance R in series with an orifice K, for dp > 0 only.

    Solves ``R*Q + (Q/K)**2 = dp`` in closed form (Eq. 20's R*Q plus Eq. 9's orifice), so the
    node between them needs no state. Zero for dp <= 0 (the branch is one-directional).
    """
    g = orifice_gain * orifice_gain
    if dp <= 0.0 or g <= 0.0:
        return 0.0
    rg = resistance * g
    return 2.0 * dp * g / (rg + math.sqrt(rg * rg + 4.0 * dp * g))


@register_jitable
def dead_zone(error: float, half_band: float) -> float:
    """Play operator input: zero inside +-half_band, shifted outside (hysteresis)."""
    if error > half_band:
        return error - half_band
    if error < -half_band:
        return error + half_band
    return 0.0


@register_jitable
def clip01(value: float) -> float:
    """Clip to [0, 1]."""
    return min(max(value, 0.0), 1.0)


@register_jitable
def beta_factor(pressure: float, params: Array) -> float:
    """Bulk-modulus factor near the cavitation floor: 1 far above it, small below it."""
    above = pressure - params[P_CAV]
    if above <= 0.0:
        return _BETA_FACTOR_MIN
    return max(1.0 - math.exp(-above / float(params[P_CAV_KNEE])), _BETA_FACTOR_MIN)


@register_jitable
def beta_factors(x: Array, params: Array) -> Array:
    """Bulk-modulus factors of the pump line, both work ports and both chambers."""
    factors = np.empty(5)
    factors[0] = beta_factor(x[S_PP], params)
    factors[1] = beta_factor(x[S_PWE], params)
    factors[2] = beta_factor(x[S_PWR], params)
    factors[3] = beta_factor(x[S_P1], params)
    factors[4] = beta_factor(x[S_P2], params)
    return factors


@register_jitable
def cavitation_restore(pressure: float, params: Array) -> float:
    """Pressure rate (Pa/s) that returns a node pushed below the floor (released gas)."""
    below = params[P_CAV] - pressure
    if below <= 0.0:
        return 0.0
    return float(below / params[P_CAV_TAU])


@register_jitable
def cbv_opening(pilot_equivalent: float, crack: float, span: float) -> float:
    """Counterbalance opening U_CBV in [0, 1] (Eq. 10 between cracking and full open)."""
    return clip01((pilot_equivalent - crack) / span)


@register_jitable
def valve_flows(x: Array, params: Array) -> Array:
    """Flows of the proportional valve and relief (m^3/s).

    Returns [Q_relief, Q_PA, Q_AT, Q_PB, Q_BT].
    """
    p_pump = x[S_PP]
    p_we = x[S_PWE]
    p_wr = x[S_PWR]
    p_tank = params[P_TANK]
    dp_lin = params[P_DP_LIN]
    opening_extend = clip01(x[S_XV])
    opening_retract = clip01(-x[S_XV])
    out = np.empty(5)
    out[0] = params[P_RELIEF_GAIN] * max(p_pump - params[P_RELIEF_ABS], 0.0)
    # Pressure compensator keeps the metering drop at P_PC while the supply allows (Eqs. 1-2);
    # its load-holding check blocks reverse flow.
    dp_extend = max(min(p_pump - p_we, params[P_PC]), 0.0)
    dp_retract = max(min(p_pump - p_wr, params[P_PC]), 0.0)
    out[1] = params[P_KQ] * opening_extend * signed_sqrt(dp_extend, dp_lin)
    out[2] = params[P_KOUT] * opening_retract * signed_sqrt(p_we - p_tank, dp_lin)
    out[3] = params[P_KQ] * opening_retract * signed_sqrt(dp_retract, dp_lin)
    out[4] = params[P_KOUT] * opening_extend * signed_sqrt(p_wr - p_tank, dp_lin)
    return out


@register_jitable
def link_flow(p_port: float, p_chamber: float, cbv_open: float, resistance: float,
              params: Array) -> float:
    """Flow (m^3/s) from a work port into its chamber: check valve in, CBV out, line R."""
    inflow = series_flow(p_port - p_chamber, params[P_K_CHECK], resistance)
    outflow = series_flow(p_chamber - p_port, params[P_K_CBV] * cbv_open, resistance)
    return inflow - outflow


@register_jitable
def cylinder_force(x: Array, params: Array) -> float:
    """Net force on the piston (N, + extends): pressures, gravity, friction, end stops."""
    p_atm = params[P_ATM]
    position = x[S_X]
    velocity = x[S_V]
    pressure_force = ((x[S_P1] - p_atm) * params[P_A1] - (x[S_P2] - p_atm) * params[P_A2])
    stribeck = (params[P_F_STATIC] - params[P_F_COULOMB]) * math.exp(
        -(velocity / params[P_V_STRIBECK]) ** 2)
    friction = ((params[P_F_COULOMB] + stribeck) * math.tanh(velocity / params[P_V_SMOOTH])
                + params[P_VISCOUS] * velocity)
    stop = 0.0
    if position < 0.0:
        stop = -params[P_STOP_K] * position - params[P_STOP_C] * velocity
    elif position > params[P_STROKE]:
        stop = -params[P_STOP_K] * (position - params[P_STROKE]) - params[P_STOP_C] * velocity
    return float(pressure_force - params[P_GRAVITY] - friction + stop)


@register_jitable
def rhs_frozen_beta(x: Array, u: float, params: Array, factors: Array) -> Array:
    """Right-hand side with given bulk-modulus factors (the Jacobian holds them frozen)."""
    dx = np.zeros(N_STATES)
    u_cmd = min(max(u, -1.0), 1.0)
    # Spool: slew-limited reference feeding the second-order spool of Eq. 3.
    rate = params[P_SPOOL_RATE]
    dx[S_UREF] = rate * math.tanh(params[P_SPOOL_RATE_GAIN] * (u_cmd - x[S_UREF]) / rate)
    wn = params[P_SPOOL_WN]
    dx[S_XV] = x[S_VV]
    dx[S_VV] = wn * wn * (x[S_UREF] - x[S_XV]) - 2.0 * params[P_SPOOL_ZETA] * wn * x[S_VV]
    flows = valve_flows(x, params)
    q_relief = flows[0]
    q_pa = flows[1]
    q_at = flows[2]
    q_pb = flows[3]
    q_bt = flows[4]
    # Counterbalance valves: pilot force balance of Eqs. 5 and 15 (gauge pressures), a first-
    # order spool lag with a hysteresis band (play operator).
    p_atm = params[P_ATM]
    alpha = params[P_ALPHA]
    half_band = 0.5 * params[P_CBV_HYST]
    tau = params[P_CBV_TAU]
    pilot_piston = alpha * (x[S_PWR] - p_atm) + (x[S_P1] - p_atm)
    pilot_rod = alpha * (x[S_PWE] - p_atm) + (x[S_P2] - p_atm)
    dx[S_PE1] = dead_zone(pilot_piston - x[S_PE1], half_band) / tau
    dx[S_PE2] = dead_zone(pilot_rod - x[S_PE2], half_band) / tau
    open_piston = cbv_opening(x[S_PE1], params[P_CBV1_CRACK], params[P_CBV1_SPAN])
    open_rod = cbv_opening(x[S_PE2], params[P_CBV2_CRACK], params[P_CBV2_SPAN])
    q1 = link_flow(x[S_PWE], x[S_P1], open_piston, params[P_R_EXT], params)
    q2 = link_flow(x[S_PWR], x[S_P2], open_rod, params[P_R_RET], params)
    # Chambers, Eqs. 30-33, with internal leakage Q_iL (Eq. 13) from piston to rod side.
    stroke = params[P_STROKE]
    position = min(max(x[S_X], 0.0), stroke)
    v1 = params[P_V1_DEAD] + params[P_A1] * position
    v2 = params[P_V2_DEAD] + params[P_A2] * (stroke - position)
    q_leak = params[P_LEAK] * (x[S_P1] - x[S_P2])
    beta = params[P_BETA]
    v_work = params[P_V_WORK]
    dx[S_PP] = (beta * factors[0] / params[P_V_PUMP]
                * (params[P_PUMP_FLOW] - q_relief - q_pa - q_pb))
    dx[S_PWE] = beta * factors[1] / v_work * (q_pa - q_at - q1)
    dx[S_PWR] = beta * factors[2] / v_work * (q_pb - q_bt - q2)
    dx[S_P1] = beta * factors[3] / v1 * (q1 - params[P_A1] * x[S_V] - q_leak)
    dx[S_P2] = beta * factors[4] / v2 * (q2 + params[P_A2] * x[S_V] + q_leak)
    for index in (S_PP, S_PWE, S_PWR, S_P1, S_P2):
        dx[index] += cavitation_restore(x[index], params)
    # Boom as equivalent inertia m_eff(x) (Eq. 11).
    mass = params[P_MASS] * (1.0 + params[P_MASS_SLOPE] * (position / stroke - 0.5))
    dx[S_X] = x[S_V]
    dx[S_V] = cylinder_force(x, params) / mass
    return dx


@register_jitable
def plant_rhs(t: float, x: Array, u: float, params: Array) -> Array:
    """State derivative ``dx/dt`` of the plant (python-control style ``f(t, x, u, params)``).

    Args:
        t: Time (s); the plant is time-invariant, so it is unused.
        x: State vector (see the module docstring), SI, pressures absolute.
        u: Valve command, fraction of full scale in [-1, 1] (clipped).
        params: Array from :func:`boomstab_sim.core.params.pack_params`.
    """
    return rhs_frozen_beta(x, u, params, beta_factors(x, params))


@register_jitable
def cbv_openings(x: Array, params: Array) -> tuple[float, float]:
    """Piston-side and rod-side counterbalance openings in [0, 1] for a state."""
    return (cbv_opening(x[S_PE1], params[P_CBV1_CRACK], params[P_CBV1_SPAN]),
            cbv_opening(x[S_PE2], params[P_CBV2_CRACK], params[P_CBV2_SPAN]))
