"""The plant's right-hand side as a plain function ``plant_rhs(t, x, u, params) -> dx``.

This module is plain Python: calling :func:`plant_rhs` runs it in the interpreter.
:mod:`boomstab_sim.core.integrator` compiles the very same functions with numba (they are
marked ``register_jitable``, which leaves them untouched for the interpreter), so the compiled
and the plain right-hand side compute the same numbers.

States (SI, pressures absolute):

====  ==========================  ===================================================
 idx   name                        meaning
====  ==========================  ===================================================
 0     spool_reference             slew-limited spool reference (fraction of full opening)
 1     spool_position              x_v of Eq. 3 (fraction, + = P->A extend)
 2     spool_velocity              dx_v/dt (1/s)
 3     p_pump                      pump line (Pa)
 4     p_work_extend               extension work port P_we (Pa)
 5     p_work_retract              retraction work port P_wr (Pa)
 6     p_chamber_piston            P1 (Pa)
 7     p_chamber_rod               P2 (Pa)
 8     position                    x (m), 0 = fully retracted
 9     velocity                    dx/dt (m/s)
 10    cbv_piston_pilot_pressure   pilot-piston chamber of the piston-side CBV (Pa), behind
                                   its damping orifice, fed from P_wr
 11    cbv_rod_pilot_pressure      pilot-piston chamber of the rod-side CBV (Pa), fed from P_we
 12    cbv_piston_stroke           piston-side CBV poppet stroke, fraction of full stroke
 13    cbv_piston_stroke_rate      its rate (1/s)
 14    cbv_rod_stroke              rod-side CBV poppet stroke, fraction of full stroke
 15    cbv_rod_stroke_rate         its rate (1/s)
====  ==========================  ===================================================

Every flow between volumes is computed once in :func:`flows` (the fluid-balance test and the
plant's truth outputs read the same numbers the right-hand side integrates).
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
    'cbv_piston_pilot_pressure', 'cbv_rod_pilot_pressure', 'cbv_piston_stroke',
    'cbv_piston_stroke_rate', 'cbv_rod_stroke', 'cbv_rod_stroke_rate',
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
S_PX1 = 10
S_PX2 = 11
S_Y1 = 12
S_DY1 = 13
S_Y2 = 14
S_DY2 = 15
N_STATES = 16

# (stroke, stroke rate) state pairs of the two CBV poppets, the states the seat and the
# full-stroke stop hold (seat_impacts, poppet_rates).
POPPET_STATES = ((S_Y1, S_DY1), (S_Y2, S_DY2))

# Indices of the five oil volumes whose bulk modulus falls near the gas-release pressure.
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
P_CBV_EXPONENT = 24
P_CBV_FRICTION = 25
P_A1 = 26
P_A2 = 27
P_STROKE = 28
P_V1_DEAD = 29
P_V2_DEAD = 30
P_BETA = 31
P_CAV = 32
P_CAV_KNEE = 33
P_CENTRE_LEAK = 34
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
P_CBV_WN = 46
P_CBV_ZETA = 47
P_CBV_FLOW_FORCE = 48
P_CBV_FRICTION_RATE = 49
P_PILOT_G = 50
P_PILOT_LEAK = 51
P_CBV1_PILOT_C = 52
P_CBV2_PILOT_C = 53
P_KOUT_B = 54
N_PARAMS = 55

_BETA_FACTOR_MIN = 1e-9  # floor of the bulk-modulus factor (keeps dp/dt finite, no source)

# Indices into the flow vector returned by :func:`flows` (m^3/s).
F_PUMP = 0  # pump -> pump line
F_RELIEF = 1  # pump line -> tank over the relief valve
F_PA = 2  # pump line -> P_we through the compensated metering edge
F_AT = 3  # P_we -> tank through the meter-out edge
F_PB = 4  # pump line -> P_wr
F_BT = 5  # P_wr -> tank
F_CENTRE_A = 6  # P_we -> tank, spool centre leakage
F_CENTRE_B = 7  # P_wr -> tank
F_LINK1 = 8  # P_we -> P1 (check valve in, CBV out: negative), through the line
F_LINK2 = 9  # P_wr -> P2
F_PILOT1_IN = 10  # P_wr -> piston-side CBV pilot chamber, through its damping orifice
F_PILOT1_LEAK = 11  # piston-side CBV pilot chamber -> P_we (pilot-section leakage)
F_PILOT2_IN = 12  # P_we -> rod-side CBV pilot chamber
F_PILOT2_LEAK = 13  # rod-side CBV pilot chamber -> P_wr
F_CYL_LEAK = 14  # P1 -> P2 across the piston seal (Eq. 13's Q_iL)
F_DISPLACED1 = 15  # A1 dx/dt: volume swept by the piston (P1 side grows)
F_DISPLACED2 = 16  # A2 dx/dt (P2 side shrinks)
N_FLOWS = 17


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
def clip01(value: float) -> float:
    """Clip to [0, 1]."""
    return min(max(value, 0.0), 1.0)


@register_jitable
def beta_factor(pressure: float, params: Array) -> float:
    """Bulk-modulus factor of gas release near the cavitation pressure (0..1).

    ``1 / (1 + exp(-(p - p_cav) / knee))``: 1 well above ``p_cav``, 1/2 at it, falling
    exponentially below it. The stored volume ``V * integral dp / (beta * factor)`` is a
    function of the pressure alone, so a node pulled towards vacuum releases gas (its
    compliance grows) but no term creates or destroys oil: the pressure only rises again
    when flow comes back.
    """
    z = (pressure - params[P_CAV]) / params[P_CAV_KNEE]
    if z < -700.0:
        return _BETA_FACTOR_MIN
    return max(1.0 / (1.0 + math.exp(-z)), _BETA_FACTOR_MIN)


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
def cbv_area_fraction(stroke: float, exponent: float) -> float:
    """Metering area of a CBV as a fraction of full open: progressive, ``stroke**n``."""
    return float(clip01(stroke) ** exponent)


@register_jitable
def cbv_pilot_equivalent(p_load: float, p_pilot: float, p_vent: float, alpha: float) -> float:
    """Opening pressure of a CBV poppet (Eqs. 5, 10, 15): ``(P_l - P_v) + alpha (P_pilot - P_v)``.

    The seed's force balance: the load pressure on the seat area a and the pilot on alpha*a,
    against the spring (``P_wr alpha + P1 = P_S``, Eq. 5). The spring chamber is vented to
    atmosphere (a 4-port vented cartridge), so ``p_vent`` is the atmospheric pressure and the
    back pressure at port 2 does not enter: the setting is read in gauge pressures.
    """
    return (p_load - p_vent) + alpha * (p_pilot - p_vent)


@register_jitable
def cbv_stroke_acceleration(stroke: float, rate: float, p_equiv: float,  # noqa: PLR0917
                            dp_flow: float, crack: float, span: float, params: Array) -> float:
    """Poppet mass-spring-damper of one CBV in normalised stroke (1/s^2).

    ``y'' = w^2 ((P_eq - P_cr - F_flow - F_fric) / span - y) - 2 zeta w y'`` with the spring
    rate such that the poppet reaches full stroke at ``P_eq = P_cr + span`` (Eq. 8's P_OP),
    a closing flow force ``k_ff * y**n * dp`` and seal friction (the reseat hysteresis).

    The seat and the full-stroke stop are inelastic impacts applied after every integrator
    sub-step by :func:`seat_impacts`, not stiff contact springs (a stiff seat spring makes the
    0.1 ms ROS2 sub-step fall into a two-step numerical cycle).
    """
    wn = params[P_CBV_WN]
    exponent = params[P_CBV_EXPONENT]
    flow_force = params[P_CBV_FLOW_FORCE] * cbv_area_fraction(stroke, exponent) * max(dp_flow, 0.0)
    friction = params[P_CBV_FRICTION] * math.tanh(rate / params[P_CBV_FRICTION_RATE])
    drive = (p_equiv - crack - flow_force - friction) / span - stroke
    return float(wn * wn * drive - 2.0 * params[P_CBV_ZETA] * wn * rate)


@register_jitable
def poppet_rates(stroke: float, rate: float, acc: float) -> tuple[float, float]:
    """(d stroke/dt, d rate/dt) of a CBV poppet, at rest while pressed onto a stop.

    On its seat (stroke <= 0, not moving off it) with the net force pressing it on, the
    seat's reaction balances that force and the poppet does not move; likewise on its
    full-stroke stop. Elsewhere it follows its force balance.
    """
    if stroke <= 0.0 and rate <= 0.0 and acc <= 0.0:
        return 0.0, 0.0
    if stroke >= 1.0 and rate >= 0.0 and acc >= 0.0:
        return 0.0, 0.0
    return rate, acc


@register_jitable
def seat_impacts(x: Array) -> Array:
    """CBV poppets that crossed their seat (stroke 0) or full-stroke stop (1): set them on it.

    An inelastic impact (restitution 0): position onto the stop, inward velocity to zero.
    Applied to the state after each integrator sub-step; no oil volume depends on the stroke,
    so the fluid balance is untouched.
    """
    for i_y, i_dy in POPPET_STATES:
        if x[i_y] < 0.0:
            x[i_y] = 0.0
            x[i_dy] = max(x[i_dy], 0.0)
        elif x[i_y] > 1.0:
            x[i_y] = 1.0
            x[i_dy] = min(x[i_dy], 0.0)
    return x


@register_jitable
def cbv_openings(x: Array, params: Array) -> tuple[float, float]:
    """Piston-side and rod-side counterbalance poppet strokes in [0, 1] for a state."""
    return clip01(x[S_Y1]), clip01(x[S_Y2])


@register_jitable
def link_flow(p_port: float, p_chamber: float, cbv_area: float, resistance: float,
              params: Array) -> float:
    """Flow (m^3/s) from a work port into its chamber: check valve in, CBV out, line R."""
    inflow = series_flow(p_port - p_chamber, params[P_K_CHECK], resistance)
    outflow = series_flow(p_chamber - p_port, params[P_K_CBV] * cbv_area, resistance)
    return inflow - outflow


@register_jitable
def flows(x: Array, params: Array) -> Array:
    """Every volume flow of the circuit (m^3/s), indexed by the ``F_*`` constants."""
    out = np.zeros(N_FLOWS)
    p_pump = x[S_PP]
    p_we = x[S_PWE]
    p_wr = x[S_PWR]
    p_tank = params[P_TANK]
    dp_lin = params[P_DP_LIN]
    opening_extend = clip01(x[S_XV])
    opening_retract = clip01(-x[S_XV])
    out[F_PUMP] = params[P_PUMP_FLOW]
    out[F_RELIEF] = params[P_RELIEF_GAIN] * max(p_pump - params[P_RELIEF_ABS], 0.0)
    # Pressure compensator keeps the metering drop at P_PC while the supply allows (Eqs. 1-2);
    # its load-holding check blocks reverse flow.
    dp_extend = max(min(p_pump - p_we, params[P_PC]), 0.0)
    dp_retract = max(min(p_pump - p_wr, params[P_PC]), 0.0)
    out[F_PA] = params[P_KQ] * opening_extend * signed_sqrt(dp_extend, dp_lin)
    out[F_AT] = params[P_KOUT] * opening_retract * signed_sqrt(p_we - p_tank, dp_lin)
    out[F_PB] = params[P_KQ] * opening_retract * signed_sqrt(dp_retract, dp_lin)
    out[F_BT] = params[P_KOUT_B] * opening_extend * signed_sqrt(p_wr - p_tank, dp_lin)
    # Closed centre: the overlapped lands leak each work port to tank (laminar).
    out[F_CENTRE_A] = params[P_CENTRE_LEAK] * (p_we - p_tank)
    out[F_CENTRE_B] = params[P_CENTRE_LEAK] * (p_wr - p_tank)
    exponent = params[P_CBV_EXPONENT]
    out[F_LINK1] = link_flow(p_we, x[S_P1], cbv_area_fraction(x[S_Y1], exponent),
                             params[P_R_EXT], params)
    out[F_LINK2] = link_flow(p_wr, x[S_P2], cbv_area_fraction(x[S_Y2], exponent),
                             params[P_R_RET], params)
    # CBV pilots: damping orifice from the opposite work port into the pilot-piston chamber,
    # pilot-section leakage from that chamber to the CBV's own valve-side port.
    # The orifice is a laminar damping capillary (Hagen-Poiseuille), so the pilot chamber is a
    # first-order lag of constant time constant C / G.
    g_pilot = params[P_PILOT_G]
    out[F_PILOT1_IN] = g_pilot * (p_wr - x[S_PX1])
    out[F_PILOT1_LEAK] = params[P_PILOT_LEAK] * (x[S_PX1] - p_we)
    out[F_PILOT2_IN] = g_pilot * (p_we - x[S_PX2])
    out[F_PILOT2_LEAK] = params[P_PILOT_LEAK] * (x[S_PX2] - p_wr)
    out[F_CYL_LEAK] = params[P_LEAK] * (x[S_P1] - x[S_P2])
    out[F_DISPLACED1] = params[P_A1] * x[S_V]
    out[F_DISPLACED2] = params[P_A2] * x[S_V]
    return out


@register_jitable
def chamber_volumes(x: Array, params: Array) -> tuple[float, float]:
    """Oil volumes of the piston-side and rod-side chambers (m^3), Eqs. 30-31."""
    stroke = params[P_STROKE]
    position = min(max(x[S_X], 0.0), stroke)
    return (params[P_V1_DEAD] + params[P_A1] * position,
            params[P_V2_DEAD] + params[P_A2] * (stroke - position))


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
    q = flows(x, params)
    # Counterbalance valves (Eqs. 4-10, 14-15): poppet driven by the load and pilot-chamber
    # pressures against its atmospherically vented spring; the flow force by the drop across it.
    alpha = params[P_ALPHA]
    p_atm = params[P_ATM]
    p_eq1 = cbv_pilot_equivalent(x[S_P1], x[S_PX1], p_atm, alpha)
    p_eq2 = cbv_pilot_equivalent(x[S_P2], x[S_PX2], p_atm, alpha)
    acc1 = cbv_stroke_acceleration(x[S_Y1], x[S_DY1], p_eq1, x[S_P1] - x[S_PWE],
                                   params[P_CBV1_CRACK], params[P_CBV1_SPAN], params)
    dx[S_Y1], dx[S_DY1] = poppet_rates(x[S_Y1], x[S_DY1], acc1)
    acc2 = cbv_stroke_acceleration(x[S_Y2], x[S_DY2], p_eq2, x[S_P2] - x[S_PWR],
                                   params[P_CBV2_CRACK], params[P_CBV2_SPAN], params)
    dx[S_Y2], dx[S_DY2] = poppet_rates(x[S_Y2], x[S_DY2], acc2)
    # Pilot chambers: compliance of the pilot piston working against the CBV spring.
    dx[S_PX1] = (q[F_PILOT1_IN] - q[F_PILOT1_LEAK]) / params[P_CBV1_PILOT_C]
    dx[S_PX2] = (q[F_PILOT2_IN] - q[F_PILOT2_LEAK]) / params[P_CBV2_PILOT_C]
    # Oil volumes (Eqs. 28-33), each dp/dt = beta f(p) / V * (net inflow - dV/dt).
    v1, v2 = chamber_volumes(x, params)
    beta = params[P_BETA]
    v_work = params[P_V_WORK]
    dx[S_PP] = (beta * factors[0] / params[P_V_PUMP]
                * (q[F_PUMP] - q[F_RELIEF] - q[F_PA] - q[F_PB]))
    dx[S_PWE] = beta * factors[1] / v_work * (
        q[F_PA] - q[F_AT] - q[F_CENTRE_A] - q[F_LINK1] + q[F_PILOT1_LEAK] - q[F_PILOT2_IN])
    dx[S_PWR] = beta * factors[2] / v_work * (
        q[F_PB] - q[F_BT] - q[F_CENTRE_B] - q[F_LINK2] + q[F_PILOT2_LEAK] - q[F_PILOT1_IN])
    dx[S_P1] = beta * factors[3] / v1 * (q[F_LINK1] - q[F_CYL_LEAK] - q[F_DISPLACED1])
    dx[S_P2] = beta * factors[4] / v2 * (q[F_LINK2] + q[F_CYL_LEAK] + q[F_DISPLACED2])
    # Boom as equivalent inertia m_eff(x) (Eq. 11).
    stroke = params[P_STROKE]
    position = min(max(x[S_X], 0.0), stroke)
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


def states_held_on_stop(x: Array, u: float, params: Array) -> tuple[int, ...]:
    """Indices of the states a hard stop holds fixed at ``(x, u)``.

    The stroke and stroke rate of every CBV poppet that sits on its seat or its full-stroke
    stop and is pressed onto it: :func:`poppet_rates` gives it zero rate and zero acceleration
    there, and :func:`seat_impacts` puts it back on the stop if it crosses it. A small change
    of the other states leaves such a poppet where it is, so a linearisation holds these states
    fixed instead of differentiating across the stop (one side of which is clamped). A poppet
    on a stop that is leaving it (rate or acceleration away from the stop) is not held.

    Args:
        x: State vector.
        u: Valve command, fraction of full scale.
        params: Array from :func:`boomstab_sim.core.params.pack_params`.
    """
    dx = plant_rhs(0.0, x, u, params)
    held: list[int] = []
    for i_y, i_dy in POPPET_STATES:
        on_stop = x[i_y] <= 0.0 or x[i_y] >= 1.0
        if on_stop and dx[i_y] == 0.0 and dx[i_dy] == 0.0:
            held.extend((i_y, i_dy))
    return tuple(held)
