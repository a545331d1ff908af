"""The estimator's per-sample maths as plain functions on explicit arrays, numba-compiled.

The plant's pattern (:mod:`boomstab_sim.core.integrator`): every function below is plain
Python marked ``register_jitable`` (which leaves it untouched for the interpreter), and
:func:`estimator_step` is the same source compiled with ``numba.njit(cache=True)``;
:func:`estimator_step_py` runs it in the interpreter for debugging and for the kernel tests.
All the compiled source lives in this one module, so numba's cache (keyed on the source file
of the compiled function) is invalidated by any edit to it.

Layout: the constants are one float array (``K_*`` indices, :func:`pack_constants`), the
state another (``S_*`` indices, :func:`initial_state`); a sample's outputs are written into
the state's ``S_OUT_*`` slots. Enumerations are stored as floats holding their integer codes
(``MODE_*``, ``SOURCE_*``); "none" is -1. A copy of the state array is a complete snapshot.

The implicit build-up step (Eqs. 21, 23, 24) is solved by :func:`brent_root`, Brent's method
on the bracket where the residual is monotonic, to ``BUILD_UP_XTOL_PA`` (0.01 Pa absolute plus
``4 eps`` relative): the same algorithm and tolerance as the ``scipy.optimize.brentq`` call it
replaces.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numpy as np
import numpy.typing as npt
from numba import njit
from numba.extending import register_jitable

Array = npt.NDArray[np.float64]

__all__ = [
    'BUILD_UP_XTOL_PA',
    'estimator_step',
    'estimator_step_py',
    'initial_state',
    'put_error_filter',
]

# --- enumeration codes (modes.EstimatorMode values; chamber.ChamberSource order)
MODE_REST = 0
MODE_EXTENSION = 1
MODE_RETRACTION = 2
MODE_STOP_AFTER_EXTENSION = 3
MODE_STOP_AFTER_RETRACTION = 4
SOURCE_WORK_PORT = 0
SOURCE_BUILD_UP = 1
SOURCE_VALVE_BLOCK = 2
NONE = -1.0
IDEAL_FROM_OPERATOR = 0  # x_ideal from the operator's command (times operator_to_valve_gain)
IDEAL_FROM_VALVE = 1  # x_ideal from the valve command sent (the seed's U_cmd, Eqs. 35-36)

BUILD_UP_CEILING_PA = 1e9  # Pa abs, bracket top for the implicit step (far above any relief)
BUILD_UP_XTOL_PA = 1e-2  # Pa, absolute tolerance of the implicit step
BRENT_RTOL = 4.0 * 2.220446049250313e-16  # relative tolerance, 4 machine epsilons
BRENT_MAXITER = 100  # iterations; a bracket of 1e9 Pa needs at most ~2 x 37 at 0.01 Pa
# s, longest hold of the position whose increment is deferred to the reopening: a valve block
# that flickers shut for a few samples (transducer noise at the margin) must not bias the
# position, while over a real closure the port's change is the spool's leakage, not motion
# (reasoning: 50 samples at 1 kHz, far beyond noise flicker, far below a stop's seconds).
HOLD_DEFER_MAX_S = 0.05
_MAX_WN_DT_PER_SUBSTEP = 0.2  # spool's semi-implicit Euler sub-step size (accuracy ~1 % at 0.2)
_BLEND_DECAY_FLOOR = 1e-9  # bumpless offset decayed below this fraction counts as gone

# --- constants array (pack_constants)
K_PRESSURE_FILTER = 0  # rad/s
K_SPOOL_WN = 1  # rad/s
K_SPOOL_ZETA = 2
K_SPOOL_RATE = 3  # 1/s, full strokes per second (inf: no slew limit)
K_COMMAND_DEADBAND = 4
K_VALVE_DEADBAND = 5
K_REST_SETTLE = 6  # s
K_REST_BAND = 7  # Pa
K_REST_FAST = 8  # rad/s
K_REST_SLOW = 9  # rad/s
K_SRC_RETRACTION_PISTON = 10
K_SRC_RETRACTION_ROD = 11
K_SRC_EXTENSION_ROD = 12
K_RELIEF_ABS = 13  # Pa abs
K_RELIEF_OVERRIDE = 14  # Pa
K_PUMP_FLOW = 15  # m^3/s
K_VALVE_MAX_FLOW = 16  # m^3/s
K_COMPENSATOR_DP = 17  # Pa
K_METER_OUT_GAIN = 18  # m^3/s/sqrt(Pa)
K_TANK = 19  # Pa abs
K_CENTRE_LEAKAGE = 20  # m^3/(s Pa)
K_PILOT_ROD_RATE = 21  # rad/s
K_PILOT_PISTON_RATE = 22  # rad/s
K_OPERATOR_GAIN = 23
K_IDEAL_THROUGH_SPOOL = 24  # 0/1
K_IDEAL_SOURCE = 25  # IDEAL_FROM_*
K_A1 = 26  # m^2
K_A2 = 27  # m^2
K_STROKE = 28  # m
K_R_FED_PISTON = 29  # Pa s/m^3
K_R_FED_ROD = 30  # Pa s/m^3
K_CHECK_TIMEOUT = 31  # s
K_END_STOP_ON = 32  # 0/1
K_STALL = 33  # Pa abs
K_DRAINED = 34  # Pa abs
K_END_STOP_CONFIRM = 35  # s
K_END_STOP_WINDOW = 36  # m
K_VELOCITY_FILTER = 37  # rad/s
K_V1_MIN = 38  # m^3
K_V2_MAX = 39  # m^3
K_BULK_PISTON = 40  # Pa
K_BULK_ROD = 41  # Pa
K_LINE_EXTEND = 42  # m^3
K_LINE_RETRACT = 43  # m^3
K_BULK_LINE = 44  # Pa
K_FLOOR = 45  # Pa abs
K_BLEND_TIME = 46  # s
K_CHECK_MARGIN = 47  # Pa
K_CHECK_GAIN = 48  # m^3/s/sqrt(Pa)
K_CBV_GAIN = 49  # m^3/s/sqrt(Pa)
K_CRACK_PISTON = 50  # Pa
K_SPAN_PISTON = 51  # Pa
K_CRACK_ROD = 52  # Pa
K_SPAN_ROD = 53  # Pa
K_PILOT_RATIO = 54
K_LINE_R_EXTEND = 55  # Pa s/m^3, R_trans(e), the piston side's valve block
K_LINE_R_RETRACT = 56  # Pa s/m^3, R_trans(r), the rod side's valve block
K_ATM = 57  # Pa abs
K_OPENING_EXPONENT = 58
K_PORT_REFERENCED = 59  # 0/1
K_LOAD_TIME = 60  # s
K_STATIC_TIME = 61  # s
K_X_ERROR_MIN = 62  # m
K_X_ERROR_MAX = 63  # m
K_DX_ERROR_MIN = 64  # m/s
K_DX_ERROR_MAX = 65  # m/s
K_FILTER_N = 66  # states of the error filter (2 or 3)
K_FILTER_D_RATE = 67  # 1/s
K_FILTER_A = 68  # 9 entries: A, n x n row-major
K_FILTER_B = 77  # 3
K_FILTER_C_ERROR = 80  # 3
K_FILTER_C_RATE = 83  # 3
K_INITIAL_FROM_PARAMETER = 86  # 0/1
K_INITIAL_P_PISTON = 87  # Pa abs
K_INITIAL_P_ROD = 88  # Pa abs
K_INITIAL_POSITION = 89  # m
N_CONSTANTS = 90

# --- state array (initial_state)
S_INITIALISED = 0
S_T = 1
S_MODE = 2
S_LAST_MOTION = 3
S_T_STOP = 4  # NaN: none
S_FAST_SET = 5
S_FAST_EXTEND = 6
S_FAST_RETRACT = 7
S_SLOW_EXTEND = 8
S_SLOW_RETRACT = 9
S_ENVELOPE_EXTEND = 10
S_ENVELOPE_RETRACT = 11
S_SPOOL = 12  # reference, position, velocity
S_SPOOL_IDEAL = 15  # reference, position, velocity
S_FILTER_X = 18  # 3
S_FILTER_INPUT = 21
S_FILTER_DT = 22  # dt of the cached matrices (-1: none)
S_FILTER_LHS_INV = 23  # 9: n x n row-major
S_FILTER_RHS = 32  # 9: n x n row-major
S_FILTER_STEP_DT = 41  # dt of the cached 0.5 dt B
S_FILTER_HALF_DT_B = 42  # 3
S_BLEND_PISTON = 45  # offset, t_switch
S_BLEND_ROD = 47  # offset, t_switch
S_P_WORK_EXTEND = 49
S_P_WORK_RETRACT = 50
S_PILOT_PISTON = 51
S_PILOT_ROD = 52
S_Q_EXTEND = 53
S_Q_RETRACT = 54
S_V_IDEAL = 55
S_FED_PISTON = 56
S_FED_ROD = 57
S_P_PISTON = 58
S_P_ROD = 59
S_SOURCE_PISTON = 60
S_SOURCE_ROD = 61
S_LOAD_FORCE = 62  # N
S_X_HAT = 63
S_X_IDEAL = 64
S_V_HAT = 65
S_STALL_DIRECTION = 66
S_STALL_START = 67
S_STALL_CONFIRMED = 68
S_X_SHIFT = 69
S_END_STOPS = 70
S_GATE_MODE = 71
S_HOLD_SET = 72
S_HOLD = 73  # 7: mode, fed P1, fed P2, P_we, P_wr, valve volume extend, retract
S_HOLD_START = 80
S_GATE_START = 81
S_GATE_OPEN = 82
S_REJECTED = 83
S_CONSECUTIVE_BAD = 84
S_HAS_OUTPUT = 85
S_OUT = 86  # the outputs of the last accepted sample, in OUTPUT_NAMES order
OUTPUT_NAMES = ('t', 'mode', 'p_chamber_piston', 'p_chamber_rod', 'x_hat', 'v_hat',
                'x_ideal', 'x_error', 'dx_error', 'x_error_norm', 'dx_error_norm')
N_OUTPUTS = 11
N_STATE = S_OUT + N_OUTPUTS


def initial_state(k: Array) -> Array:
    """The state before the first sample (REST, nothing initialised), for constants ``k``."""
    s = np.zeros(N_STATE)
    s[S_MODE] = MODE_REST
    s[S_LAST_MOTION] = NONE
    s[S_T_STOP] = math.nan
    s[S_FILTER_DT] = -1.0
    s[S_FILTER_STEP_DT] = -1.0
    atm = k[K_ATM]
    s[S_P_WORK_EXTEND] = s[S_P_WORK_RETRACT] = atm
    s[S_PILOT_PISTON] = s[S_PILOT_ROD] = atm
    s[S_FED_PISTON] = s[S_FED_ROD] = atm
    s[S_P_PISTON] = k[K_INITIAL_P_PISTON]
    s[S_P_ROD] = k[K_INITIAL_P_ROD]
    s[S_SOURCE_PISTON] = s[S_SOURCE_ROD] = SOURCE_BUILD_UP
    s[S_LOAD_FORCE] = net_force(s[S_P_PISTON], s[S_P_ROD], atm, k[K_A1], k[K_A2])
    s[S_X_HAT] = s[S_X_IDEAL] = k[K_INITIAL_POSITION]
    s[S_GATE_MODE] = NONE
    return s


def put_error_filter(k: Array, a: Array, b: Array, c_error: Array,  # noqa: PLR0917
                     c_rate: Array, d_rate: float) -> None:
    """Store the error filter's state-space matrices (n <= 3 states) in the constants ``k``."""
    n = b.shape[0]
    if a.shape != (n, n) or not 1 <= n <= 3:
        raise ValueError(f'error filter: needs an n x n A with 1 <= n <= 3, got {a.shape}')
    k[K_FILTER_N] = n
    k[K_FILTER_D_RATE] = d_rate
    k[K_FILTER_A:K_FILTER_A + n * n] = a.ravel()
    for i in range(n):
        k[K_FILTER_B + i] = b[i]
        k[K_FILTER_C_ERROR + i] = c_error[i]
        k[K_FILTER_C_RATE + i] = c_rate[i]


# ---------------------------------------------------------------------- small pieces
@register_jitable
def low_pass(value: float, target: float, cutoff_rad_s: float, dt: float) -> float:
    """Exact step of a first-order lag from ``value`` towards ``target``; 0 rad/s = none."""
    if cutoff_rad_s <= 0.0:
        return target
    return target + (value - target) * math.exp(-cutoff_rad_s * dt)


@register_jitable
def clamp_to_stroke(x: float, stroke_m: float) -> float:
    """Clamp a position to ``[0, stroke]`` (m)."""
    return min(max(x, 0.0), stroke_m)


@register_jitable
def chamber_volumes(x: float, v1_min: float, a1: float, v2_max: float, a2: float,  # noqa: PLR0917
                    stroke_m: float) -> tuple[float, float]:
    """``(V1, V2)`` in m^3 at position ``x`` (Eqs. 30-31), ``x`` clamped to the stroke."""
    x = clamp_to_stroke(x, stroke_m)
    return v1_min + a1 * x, v2_max - a2 * x


@register_jitable
def compressibility_increment(volume: float, bulk: float, line_volume: float,  # noqa: PLR0917
                              bulk_line: float, signed_area: float, valve_volume_m3: float,
                              dp_chamber: float, dp_work: float) -> float:
    """Position increment (m) of one side's build-up equation solved for ``x_dot`` (Eq. 34).

    ``dx = (dV_valve - V/beta dP_chamber - V_line/beta_line dP_work) / A``, with ``A = A1`` on
    the piston side and ``-A2`` on the rod side (its valve inflow retracts).
    """
    compressed = volume / bulk * dp_chamber + line_volume / bulk_line * dp_work
    return (valve_volume_m3 - compressed) / signed_area


@register_jitable
def ideal_velocity(u: float, valve_max_flow_m3s: float, piston_area_m2: float,
                   rod_side_area_m2: float) -> float:
    """Integrand of Eq. 35 with the split of Eq. 36 (m/s), ``u`` clipped to [-1, 1]."""
    u = min(max(u, -1.0), 1.0)
    u_positive = u if u > 0.0 else 0.0  # Eq. 36, U_cmd(+ve)
    u_negative = -u if u < 0.0 else 0.0  # Eq. 36, U_cmd(-ve) = |U_cmd|
    return (valve_max_flow_m3s * u_positive / piston_area_m2
            - valve_max_flow_m3s * u_negative / rod_side_area_m2)


@register_jitable
def normalise(value: float, lower: float, upper: float) -> float:
    """Map ``[lower, 0, upper]`` piecewise-linearly onto ``[-1, 0, 1]`` and clip."""
    scaled = value / upper if value >= 0.0 else -value / lower
    return min(max(scaled, -1.0), 1.0)


# ---------------------------------------------------------------------- valve (Eqs. 1-3, 16)
@register_jitable
def spool_step(spool: Array, at: int, command: float, dt: float, wn: float,  # noqa: PLR0917
               zeta: float, rate: float) -> float:
    """Advance the spool of Eq. 3 stored at ``spool[at:at+3]`` (reference, position, velocity).

    Second-order lag (``wn``, ``zeta``) behind a slew limit of ``rate`` full strokes per second
    (inf: none), semi-implicit Euler in sub-steps of at most 0.2/wn; ``wn = 0`` follows the
    (slew-limited) command at once. Returns the new spool position.
    """
    command = min(max(command, -1.0), 1.0)
    limited = not math.isinf(rate)
    if wn <= 0.0 and not limited:
        spool[at] = command
        spool[at + 1] = command
        return command
    if dt <= 0.0:
        return float(spool[at + 1])
    if wn <= 0.0:
        max_change = rate * dt
        reference = spool[at] + min(max(command - spool[at], -max_change), max_change)
        spool[at] = reference
        spool[at + 1] = reference
        spool[at + 2] = 0.0
        return float(reference)
    substeps = max(1, math.ceil(wn * dt / _MAX_WN_DT_PER_SUBSTEP))
    h = dt / substeps
    wn2 = wn * wn
    damping = 2.0 * zeta * wn
    reference, position, velocity = spool[at], spool[at + 1], spool[at + 2]
    max_change = rate * h
    for _ in range(substeps):
        if limited:
            reference += min(max(command - reference, -max_change), max_change)
        else:
            reference = command
        velocity += h * (wn2 * (reference - position) - damping * velocity)
        position += h * velocity
    spool[at], spool[at + 1], spool[at + 2] = reference, position, velocity
    return float(position)


@register_jitable
def supply_factor(available_dp: float, compensator_dp_pa: float) -> float:
    """``sqrt(min(dp, P_PC) / P_PC)``: 1 while the compensator holds its drop (Eq. 1)."""
    if available_dp >= compensator_dp_pa:
        return 1.0
    return math.sqrt(max(available_dp, 0.0) / compensator_dp_pa)


@register_jitable
def supply_pressure(relief_abs_pa: float, relief_override_pa: float, pump_flow_m3s: float,
                    valve_flow_m3s: float) -> float:
    """Pump-line pressure (Pa abs): ``P_s = P_relief + override (1 - Q/Q_pump)``, Q <= Q_pump."""
    surplus = max(1.0 - valve_flow_m3s / pump_flow_m3s, 0.0)
    return relief_abs_pa + relief_override_pa * surplus


@register_jitable
def line_flows(spool_position: float, p_work_extend: float, p_work_retract: float,  # noqa: PLR0917
               valve_max_flow_m3s: float, compensator_dp_pa: float, k_out: float,
               tank_pressure_abs_pa: float, supply_pressure_abs_pa: float,
               centre_leakage_m3_s_pa: float) -> tuple[float, float]:
    """Net valve flows (m^3/s) into the extension and retraction lines (Eqs. 2, 16).

    Meter-in ``Q_max x_v`` (less where the supply cannot hold the compensator's drop),
    meter-out ``-K_out x_v sqrt(P_w - P_tank)``, each port's centre leakage ``G (P_w - P_tank)``.
    """
    opening = min(max(spool_position, -1.0), 1.0)
    leak_extend = centre_leakage_m3_s_pa * (p_work_extend - tank_pressure_abs_pa)
    leak_retract = centre_leakage_m3_s_pa * (p_work_retract - tank_pressure_abs_pa)
    if opening >= 0.0:
        q_in = valve_max_flow_m3s * opening * supply_factor(
            supply_pressure_abs_pa - p_work_extend, compensator_dp_pa)
        q_out = k_out * opening * math.sqrt(max(p_work_retract - tank_pressure_abs_pa, 0.0))
        return q_in - leak_extend, -q_out - leak_retract
    q_in = valve_max_flow_m3s * -opening * supply_factor(
        supply_pressure_abs_pa - p_work_retract, compensator_dp_pa)
    q_out = k_out * -opening * math.sqrt(max(p_work_extend - tank_pressure_abs_pa, 0.0))
    return -q_out - leak_extend, q_in - leak_retract


# ---------------------------------------------------------------------- valve blocks (Eqs. 5-18)
@register_jitable
def series_flow(dp: float, orifice_gain: float, resistance: float) -> float:
    """Flow (m^3/s) through an orifice ``Q = K sqrt(dp_o)`` in series with ``dp_r = R Q``.

    Solves ``R Q + (Q / K)^2 = dp`` for ``Q >= 0``; zero for ``dp <= 0`` (one direction only).
    """
    g = orifice_gain * orifice_gain
    if dp <= 0.0 or g <= 0.0:
        return 0.0
    rg = resistance * g
    return 2.0 * dp * g / (rg + math.sqrt(rg * rg + 4.0 * dp * g))


@register_jitable
def cbv_opening(pilot_equivalent_pa: float, crack_pa: float, span_pa: float) -> float:
    """Counterbalance opening U_CBV in [0, 1] (Eqs. 6-8 and 10)."""
    return min(max((pilot_equivalent_pa - crack_pa) / span_pa, 0.0), 1.0)


@register_jitable
def pilot_reference(p_work: float, atmospheric_pa: float, port_referenced: bool) -> float:
    """Reference of the poppet's balance (Eq. 5): the valve-side port or the atmosphere."""
    return p_work if port_referenced else atmospheric_pa


@register_jitable
def cbv_open(p_chamber: float, p_pilot: float, p_work: float, pilot_ratio: float,  # noqa: PLR0917
             crack_pa: float, atmospheric_pa: float, port_referenced: bool) -> bool:
    """Whether the counterbalance valve is piloted open: ``alpha P_pilot + P_load > P_cr``."""
    reference = pilot_reference(p_work, atmospheric_pa, port_referenced)
    return pilot_ratio * (p_pilot - reference) + (p_chamber - reference) > crack_pa


@register_jitable
def link_flow(p_chamber: float, p_work: float, p_pilot: float, k: Array,  # noqa: PLR0917
              crack_pa: float, span_pa: float, line_resistance: float) -> float:
    """Flow (m^3/s) from the work port into the chamber through its valve block.

    In through the one-way valve (:func:`series_flow` of the port's excess) when
    ``p_work > p_chamber``; out through the counterbalance valve, open by its pilot balance
    (:func:`cbv_opening`, metering area ~ opening**n), in series with the line, when
    ``p_chamber > p_work``. ``p_pilot`` is the OTHER side's work port.
    """
    reference = pilot_reference(p_work, k[K_ATM], k[K_PORT_REFERENCED] != 0.0)
    inflow = series_flow(p_work - p_chamber, k[K_CHECK_GAIN], line_resistance)
    opening = cbv_opening(k[K_PILOT_RATIO] * (p_pilot - reference) + (p_chamber - reference),
                          crack_pa, span_pa)
    exponent = k[K_OPENING_EXPONENT]
    if exponent != 1.0:
        opening **= exponent
    outflow = series_flow(p_chamber - p_work, k[K_CBV_GAIN] * opening, line_resistance)
    return inflow - outflow


@register_jitable
def build_up_residual(p: float, p_previous: float, gain: float,  # noqa: PLR0917
                      motion_inflow_m3s: float, p_work: float, p_pilot: float, k: Array,
                      crack_pa: float, span_pa: float, line_resistance: float) -> float:
    """``P - P_prev - dt beta / V (Q_link(P) + motion_inflow)``, increasing in ``P``."""
    flow = link_flow(p, p_work, p_pilot, k, crack_pa, span_pa, line_resistance)
    return p - p_previous - gain * (flow + motion_inflow_m3s)


@register_jitable
def brent_root(low: float, high: float, p_previous: float, gain: float,  # noqa: PLR0917
               motion_inflow_m3s: float, p_work: float, p_pilot: float, k: Array,
               crack_pa: float, span_pa: float, line_resistance: float) -> float:
    """Root of :func:`build_up_residual` in ``[low, high]`` by Brent's method.

    Inverse quadratic (or linear) interpolation while it shrinks the bracket fast enough,
    bisection otherwise; stops once the bracket is within ``BUILD_UP_XTOL_PA +
    BRENT_RTOL |P|``. The caller guarantees a sign change on the bracket.
    """
    x_pre, x_cur = low, high
    f_pre = build_up_residual(x_pre, p_previous, gain, motion_inflow_m3s, p_work, p_pilot, k,
                              crack_pa, span_pa, line_resistance)
    f_cur = build_up_residual(x_cur, p_previous, gain, motion_inflow_m3s, p_work, p_pilot, k,
                              crack_pa, span_pa, line_resistance)
    if f_pre == 0.0:
        return x_pre
    if f_cur == 0.0:
        return x_cur
    x_blk = 0.0
    f_blk = 0.0
    s_pre = 0.0
    s_cur = 0.0
    for _ in range(BRENT_MAXITER):
        if f_pre != 0.0 and f_cur != 0.0 and (f_pre < 0.0) != (f_cur < 0.0):
            x_blk = x_pre
            f_blk = f_pre
            s_pre = s_cur = x_cur - x_pre
        if abs(f_blk) < abs(f_cur):
            x_pre, x_cur, x_blk = x_cur, x_blk, x_cur
            f_pre, f_cur, f_blk = f_cur, f_blk, f_cur
        delta = 0.5 * (BUILD_UP_XTOL_PA + BRENT_RTOL * abs(x_cur))
        s_bis = 0.5 * (x_blk - x_cur)
        if f_cur == 0.0 or abs(s_bis) < delta:
            return x_cur
        bisect = True
        if abs(s_pre) > delta and abs(f_cur) < abs(f_pre):
            if x_pre == x_blk:  # interpolate
                s_try = -f_cur * (x_cur - x_pre) / (f_cur - f_pre)
            else:  # extrapolate (inverse quadratic)
                d_pre = (f_pre - f_cur) / (x_pre - x_cur)
                d_blk = (f_blk - f_cur) / (x_blk - x_cur)
                s_try = -f_cur * (f_blk * d_blk - f_pre * d_pre) / (d_blk * d_pre
                                                                    * (f_blk - f_pre))
            if 2.0 * abs(s_try) < min(abs(s_pre), 3.0 * abs(s_bis) - delta):
                s_pre = s_cur
                s_cur = s_try
                bisect = False
        if bisect:
            s_pre = s_bis
            s_cur = s_bis
        x_pre = x_cur
        f_pre = f_cur
        if abs(s_cur) > delta:
            x_cur += s_cur
        else:
            x_cur += delta if s_bis > 0.0 else -delta
        f_cur = build_up_residual(x_cur, p_previous, gain, motion_inflow_m3s, p_work, p_pilot,
                                  k, crack_pa, span_pa, line_resistance)
    return x_cur


@register_jitable
def build_up_step(p_previous: float, dt: float, volume_m3: float,  # noqa: PLR0917
                  bulk_modulus_pa: float, motion_inflow_m3s: float, p_work: float,
                  p_pilot: float, k: Array, crack_pa: float, span_pa: float,
                  line_resistance: float) -> float:
    """One implicit-Euler step of the build-up integral (Eqs. 21, 23, 24).

    Solves ``P = P_prev + dt beta / V (Q_link(P) + motion_inflow)`` for ``P`` (never below
    the cavitation floor ``k[K_FLOOR]``), where ``motion_inflow = -dV/dt``. The residual is
    strictly increasing in ``P``, so the root is unique; it lies between ``P_prev`` and the
    explicit-Euler value, which :func:`brent_root` searches.
    """
    p_floor = k[K_FLOOR]
    if dt <= 0.0:
        return float(max(p_previous, p_floor))
    gain = dt * bulk_modulus_pa / volume_m3
    start = min(max(p_previous, p_floor), BUILD_UP_CEILING_PA)
    g_start = build_up_residual(start, p_previous, gain, motion_inflow_m3s, p_work, p_pilot, k,
                                crack_pa, span_pa, line_resistance)
    if g_start == 0.0:
        return float(start)
    explicit = min(max(start - g_start, p_floor), BUILD_UP_CEILING_PA)
    g_explicit = build_up_residual(explicit, p_previous, gain, motion_inflow_m3s, p_work,
                                   p_pilot, k, crack_pa, span_pa, line_resistance)
    if g_explicit == 0.0 or explicit == start:
        return float(explicit)
    if (g_start < 0.0) == (g_explicit < 0.0):  # clipped at the floor or ceiling
        return float(explicit)
    low, high = (start, explicit) if start < explicit else (explicit, start)
    return brent_root(low, high, p_previous, gain, motion_inflow_m3s, p_work, p_pilot, k,
                      crack_pa, span_pa, line_resistance)


@register_jitable
def bumpless_switch(s: Array, at: int, t: float, previous_estimate: float,  # noqa: PLR0917
                    new_source_value: float, tau: float) -> None:
    """Record a hand-over at ``t``: the offset ``previous - new`` (none when ``tau`` is 0)."""
    s[at] = previous_estimate - new_source_value if tau > 0 else 0.0
    s[at + 1] = t


@register_jitable
def bumpless_output(s: Array, at: int, t: float, source_value: float, tau: float) -> float:
    """The blended estimate at ``t``: the source plus the switch's decaying offset.

    ``s[at]`` is the offset ``previous estimate - new source`` recorded at the switch,
    ``s[at+1]`` the switch time; the offset decays as ``exp(-(t - t_switch) / tau)``.
    """
    offset = s[at]
    if offset == 0.0:
        return source_value
    decay = math.exp(-max(t - s[at + 1], 0.0) / tau)
    if decay < _BLEND_DECAY_FLOOR:
        s[at] = 0.0
        return source_value
    return float(source_value + offset * decay)


# ---------------------------------------------------------------------- error filter
@register_jitable
def error_filter_step(s: Array, k: Array, x_error: float, dt: float) -> tuple[float, float]:
    """Advance the high-pass and differentiator (one linear system, trapezoidal) by ``dt``.

    The matrices ``(I - dt/2 A)^-1`` and ``I + dt/2 A`` (n x n, row-major in the state) are
    kept for a period equal to the cached one up to 1e-9 of it (rounding of t), ``dt/2 B`` for
    exactly this dt. With ``dt == 0`` the state holds. Returns ``(x_error_filtered,
    dx_error)``. The products are numpy's (BLAS), as the inverse is LAPACK's ``gesv``.
    """
    n = int(k[K_FILTER_N])
    nn = n * n
    x = s[S_FILTER_X:S_FILTER_X + n]
    if dt > 0.0:
        if abs(dt - s[S_FILTER_DT]) > 1e-9 * dt:
            a = k[K_FILTER_A:K_FILTER_A + nn].reshape((n, n))
            identity = np.eye(n)
            s[S_FILTER_LHS_INV:S_FILTER_LHS_INV + nn] = np.linalg.solve(
                identity - 0.5 * dt * a, identity).ravel()
            s[S_FILTER_RHS:S_FILTER_RHS + nn] = (identity + 0.5 * dt * a).ravel()
            s[S_FILTER_DT] = dt
        if s[S_FILTER_STEP_DT] != dt:
            s[S_FILTER_HALF_DT_B:S_FILTER_HALF_DT_B + n] = 0.5 * dt * k[K_FILTER_B:K_FILTER_B + n]
            s[S_FILTER_STEP_DT] = dt
        lhs_inv = s[S_FILTER_LHS_INV:S_FILTER_LHS_INV + nn].reshape((n, n))
        rhs = s[S_FILTER_RHS:S_FILTER_RHS + nn].reshape((n, n))
        half_dt_b = s[S_FILTER_HALF_DT_B:S_FILTER_HALF_DT_B + n]
        x[:] = np.dot(lhs_inv, np.dot(rhs, x) + half_dt_b * (s[S_FILTER_INPUT] + x_error))
        s[S_FILTER_INPUT] = x_error
    u = s[S_FILTER_INPUT]
    filtered = np.dot(k[K_FILTER_C_ERROR:K_FILTER_C_ERROR + n], x) + u
    rate = np.dot(k[K_FILTER_C_RATE:K_FILTER_C_RATE + n], x) + k[K_FILTER_D_RATE] * u
    return filtered, rate


# ---------------------------------------------------------------------- modes (Section 4.1)
@register_jitable
def mode_update(s: Array, k: Array, t: float, u_operator: float, p_we: float,  # noqa: PLR0917
                p_wr: float, dt: float, valve_opening: float) -> int:
    """Advance the mode logic by one sample (:mod:`.modes`); returns the new mode code."""
    if s[S_FAST_SET] == 0.0:
        s[S_FAST_SET] = 1.0
        s[S_FAST_EXTEND], s[S_FAST_RETRACT] = p_we, p_wr
        s[S_SLOW_EXTEND], s[S_SLOW_RETRACT] = p_we, p_wr
    else:
        # Exact first-order low-pass steps (stable for any dt >= 0) of each port.
        fast_decay = math.exp(-k[K_REST_FAST] * dt)
        decay = math.exp(-k[K_REST_SLOW] * dt)
        fast_extend = p_we + (s[S_FAST_EXTEND] - p_we) * fast_decay
        fast_retract = p_wr + (s[S_FAST_RETRACT] - p_wr) * fast_decay
        slow_extend = p_we + (s[S_SLOW_EXTEND] - p_we) * decay
        slow_retract = p_wr + (s[S_SLOW_RETRACT] - p_wr) * decay
        s[S_FAST_EXTEND], s[S_FAST_RETRACT] = fast_extend, fast_retract
        s[S_SLOW_EXTEND], s[S_SLOW_RETRACT] = slow_extend, slow_retract
        s[S_ENVELOPE_EXTEND] = max(abs(fast_extend - slow_extend), s[S_ENVELOPE_EXTEND] * decay)
        s[S_ENVELOPE_RETRACT] = max(abs(fast_retract - slow_retract),
                                    s[S_ENVELOPE_RETRACT] * decay)
    if u_operator > k[K_COMMAND_DEADBAND]:
        s[S_MODE] = s[S_LAST_MOTION] = MODE_EXTENSION
        s[S_T_STOP] = math.nan
    elif u_operator < -k[K_COMMAND_DEADBAND]:
        s[S_MODE] = s[S_LAST_MOTION] = MODE_RETRACTION
        s[S_T_STOP] = math.nan
    else:
        if abs(valve_opening) > k[K_VALVE_DEADBAND]:
            if s[S_LAST_MOTION] == NONE:
                s[S_LAST_MOTION] = MODE_EXTENSION if valve_opening > 0 else MODE_RETRACTION
            s[S_T_STOP] = t
        if s[S_LAST_MOTION] == NONE:
            s[S_MODE] = MODE_REST
            return MODE_REST
        if math.isnan(s[S_T_STOP]):
            s[S_T_STOP] = t
        stop_mode = (MODE_STOP_AFTER_EXTENSION if s[S_LAST_MOTION] == MODE_EXTENSION
                     else MODE_STOP_AFTER_RETRACTION)
        band = k[K_REST_BAND]
        steady = s[S_ENVELOPE_EXTEND] <= band and s[S_ENVELOPE_RETRACT] <= band
        settled = t - s[S_T_STOP] >= k[K_REST_SETTLE]
        s[S_MODE] = MODE_REST if settled and steady else stop_mode
    return int(s[S_MODE])


@register_jitable
def stop_mode_equations(mode: int, last_motion: float) -> int:
    """Which stop mode's pressure equations apply (REST before any motion)."""
    if mode in (MODE_STOP_AFTER_EXTENSION, MODE_STOP_AFTER_RETRACTION):
        return mode
    if last_motion == MODE_RETRACTION:
        return MODE_STOP_AFTER_RETRACTION
    if last_motion == MODE_EXTENSION:
        return MODE_STOP_AFTER_EXTENSION
    return MODE_REST


@register_jitable
def chamber_sources(mode: int, equations_of: int, k: Array) -> tuple[int, int]:
    """(piston, rod) source codes for a mode (Section 4.1, :func:`.chamber.chamber_sources`)."""
    if mode == MODE_EXTENSION:
        return SOURCE_WORK_PORT, SOURCE_BUILD_UP
    if mode == MODE_RETRACTION:
        return SOURCE_BUILD_UP, SOURCE_WORK_PORT
    stop = equations_of if mode == MODE_REST else mode
    if stop == MODE_REST:  # before any motion: both sealed
        return SOURCE_BUILD_UP, SOURCE_BUILD_UP
    if stop == MODE_STOP_AFTER_RETRACTION:
        return int(k[K_SRC_RETRACTION_PISTON]), int(k[K_SRC_RETRACTION_ROD])
    return SOURCE_BUILD_UP, int(k[K_SRC_EXTENSION_ROD])


# ---------------------------------------------------------------------- the estimator's steps
@register_jitable
def piston_block_open(s: Array, k: Array, p_we: float, pilot_piston: float) -> bool:
    """The piston side's block passes: port above the held chamber, or its CBV piloted open."""
    return p_we > s[S_P_PISTON] + k[K_CHECK_MARGIN] or cbv_open(
        s[S_P_PISTON], pilot_piston, p_we, k[K_PILOT_RATIO], k[K_CRACK_PISTON], k[K_ATM],
        k[K_PORT_REFERENCED] != 0.0)


@register_jitable
def rod_block_open(s: Array, k: Array, p_wr: float, pilot_rod: float) -> bool:
    """The rod side's block passes: port above the held chamber, or its CBV piloted open."""
    return p_wr > s[S_P_ROD] + k[K_CHECK_MARGIN] or cbv_open(
        s[S_P_ROD], pilot_rod, p_wr, k[K_PILOT_RATIO], k[K_CRACK_ROD], k[K_ATM],
        k[K_PORT_REFERENCED] != 0.0)


@register_jitable
def resolve_valve_blocks(s: Array, k: Array, piston: int, rod: int, p_we: float,  # noqa: PLR0917
                         p_wr: float, pilot_piston: float, pilot_rod: float) -> tuple[int, int]:
    """``valve_block`` sources: the port while the block is open, else held (built up)."""
    if piston == SOURCE_VALVE_BLOCK:
        piston = (SOURCE_WORK_PORT if piston_block_open(s, k, p_we, pilot_piston)
                  else SOURCE_BUILD_UP)
    if rod == SOURCE_VALVE_BLOCK:
        rod = SOURCE_WORK_PORT if rod_block_open(s, k, p_wr, pilot_rod) else SOURCE_BUILD_UP
    return piston, rod


@register_jitable
def gate_fed_side(s: Array, k: Array, t: float, mode: int, fed_piston: float,  # noqa: PLR0917
                  fed_rod: float) -> bool:
    """Whether the fed chamber is still sealed at the start of a motion (its one-way valve shut).

    Until ``P_w - (R + R_trans) Q`` reaches the chamber's estimate (or for at most
    ``check_open_timeout_s``) the valve's flow only fills the hose; see
    :meth:`.estimator.Estimator.update`.
    """
    if mode not in (MODE_EXTENSION, MODE_RETRACTION):
        s[S_GATE_MODE] = NONE
        return False
    if mode != s[S_GATE_MODE]:
        s[S_GATE_MODE] = mode
        s[S_GATE_START] = t
        s[S_GATE_OPEN] = 0.0
    if s[S_GATE_OPEN] == 0.0:
        reached = (fed_piston >= s[S_P_PISTON] if mode == MODE_EXTENSION
                   else fed_rod >= s[S_P_ROD])
        timed_out = t - s[S_GATE_START] >= k[K_CHECK_TIMEOUT]
        s[S_GATE_OPEN] = 1.0 if reached or timed_out else 0.0
    return bool(s[S_GATE_OPEN] == 0.0)


@register_jitable
def position_step(s: Array, k: Array, t: float, dt: float, mode: int,  # noqa: PLR0917
                  piston: int, rod: int, check_closed: bool, spool: float, p_we: float,
                  p_wr: float, pilot_piston: float, pilot_rod: float, fed_piston: float,
                  fed_rod: float, volume_extend: float, volume_retract: float) -> float:
    """The new position from the chamber that reads its port (Eqs. 32-34); frozen at REST.

    The increment's reference is the previous sample, or where the position was last updated
    if it has been held since (so the port noise still telescopes); while the chamber's valve
    block is shut with the spool closed the increment is deferred (at most HOLD_DEFER_MAX_S).
    """
    x_old = s[S_X_HAT]
    if mode == MODE_REST or dt <= 0.0:
        return float(x_old)
    use_ref = (s[S_HOLD_SET] != 0.0 and s[S_HOLD] == mode
               and t - s[S_HOLD_START] <= HOLD_DEFER_MAX_S)
    if use_ref:
        base_fed_piston, base_fed_rod = s[S_HOLD + 1], s[S_HOLD + 2]
        base_p_we, base_p_wr = s[S_HOLD + 3], s[S_HOLD + 4]
        base_volume_extend, base_volume_retract = s[S_HOLD + 5], s[S_HOLD + 6]
    else:
        base_fed_piston, base_fed_rod = s[S_FED_PISTON], s[S_FED_ROD]
        base_p_we, base_p_wr = s[S_P_WORK_EXTEND], s[S_P_WORK_RETRACT]
        base_volume_extend = base_volume_retract = 0.0
    if check_closed:  # the fed chamber is sealed: only the hose takes up volume
        use_piston = mode == MODE_EXTENSION
        dp_piston = dp_rod = 0.0
    else:
        use_piston = piston == SOURCE_WORK_PORT and (rod != SOURCE_WORK_PORT or spool >= 0.0)
        dp_piston = fed_piston - base_fed_piston
        dp_rod = fed_rod - base_fed_rod
    if not check_closed and abs(spool) <= k[K_VALVE_DEADBAND]:
        side = piston if use_piston else rod
        if side == SOURCE_WORK_PORT:
            connected = True
        elif use_piston:
            connected = piston_block_open(s, k, p_we, pilot_piston)
        else:
            connected = rod_block_open(s, k, p_wr, pilot_rod)
    else:
        connected = True
    v1, v2 = chamber_volumes(x_old, k[K_V1_MIN], k[K_A1], k[K_V2_MAX], k[K_A2], k[K_STROKE])
    if not connected:
        # Its valve block is shut: the boom is held, the port says nothing. The increment is
        # deferred to the next sample with the block open in this stop.
        if not use_ref:
            s[S_HOLD_START] = t
        s[S_HOLD] = mode
        s[S_HOLD + 1], s[S_HOLD + 2] = base_fed_piston, base_fed_rod
        s[S_HOLD + 3], s[S_HOLD + 4] = base_p_we, base_p_wr
        s[S_HOLD + 5] = base_volume_extend + volume_extend
        s[S_HOLD + 6] = base_volume_retract + volume_retract
        s[S_HOLD_SET] = 1.0
        dx = 0.0
    elif use_piston:
        s[S_HOLD_SET] = 0.0
        dx = compressibility_increment(
            v1, k[K_BULK_PISTON], k[K_LINE_EXTEND], k[K_BULK_LINE], k[K_A1],
            volume_extend + base_volume_extend, dp_piston, p_we - base_p_we)
    else:
        s[S_HOLD_SET] = 0.0
        dx = compressibility_increment(
            v2, k[K_BULK_ROD], k[K_LINE_RETRACT], k[K_BULK_LINE], -k[K_A2],
            volume_retract + base_volume_retract, dp_rod, p_wr - base_p_wr)
    return clamp_to_stroke(x_old + dx, k[K_STROKE])


@register_jitable
def end_stop(s: Array, k: Array, t: float, mode: int, spool: float,  # noqa: PLR0917
             p_we: float, p_wr: float, x: float) -> float:
    """``x`` re-referenced to the end of the stroke when the ports show the boom stalled on it.

    Fed port at the relief and return port at tank, held ``end_stop_confirm_time_s``, with
    ``x`` within ``end_stop_window_m`` of that end (see :meth:`.estimator.Estimator.update`).
    """
    if k[K_END_STOP_ON] == 0.0 or mode == MODE_REST:
        s[S_STALL_DIRECTION] = 0.0
        return x
    stall, drained = k[K_STALL], k[K_DRAINED]
    if spool > k[K_VALVE_DEADBAND] and p_we >= stall and p_wr <= drained:
        direction, end = 1.0, k[K_STROKE]
    elif spool < -k[K_VALVE_DEADBAND] and p_wr >= stall and p_we <= drained:
        direction, end = -1.0, 0.0
    else:
        s[S_STALL_DIRECTION] = 0.0
        return x
    if direction != s[S_STALL_DIRECTION]:
        s[S_STALL_DIRECTION] = direction
        s[S_STALL_START] = t
        s[S_STALL_CONFIRMED] = 0.0
    if t - s[S_STALL_START] < k[K_END_STOP_CONFIRM]:
        return x
    if s[S_STALL_CONFIRMED] == 0.0:
        if abs(end - x) > k[K_END_STOP_WINDOW]:
            return x
        s[S_STALL_CONFIRMED] = 1.0
        s[S_END_STOPS] += 1.0
    s[S_X_SHIFT] += end - x
    return float(end)


@register_jitable
def chamber_pressure(s: Array, k: Array, t: float, dt: float, piston_side: bool,  # noqa: PLR0917
                     source: int, volume: float, motion_inflow: float, fed: float,
                     p_work: float, p_pilot: float) -> float:
    """One chamber's pressure: from its port (blended after a switch) or built up."""
    if piston_side:
        at, previous_source, previous = S_BLEND_PISTON, s[S_SOURCE_PISTON], s[S_P_PISTON]
        bulk, crack, span = k[K_BULK_PISTON], k[K_CRACK_PISTON], k[K_SPAN_PISTON]
        line_resistance = k[K_LINE_R_EXTEND]
    else:
        at, previous_source, previous = S_BLEND_ROD, s[S_SOURCE_ROD], s[S_P_ROD]
        bulk, crack, span = k[K_BULK_ROD], k[K_CRACK_ROD], k[K_SPAN_ROD]
        line_resistance = k[K_LINE_R_RETRACT]
    floor = k[K_FLOOR]
    tau = k[K_BLEND_TIME]
    if source == SOURCE_WORK_PORT:
        if previous_source != SOURCE_WORK_PORT:  # hand-over: remember the offset
            bumpless_switch(s, at, t, previous, fed, tau)
        return float(max(bumpless_output(s, at, t, fed, tau), floor))
    s[at] = 0.0
    return build_up_step(previous, dt, volume, bulk, motion_inflow, p_work, p_pilot, k, crack,
                         span, line_resistance)


@register_jitable
def net_force(p_piston: float, p_rod: float, atm: float, a1: float, a2: float) -> float:
    """``(P1 - P_atm) A1 - (P2 - P_atm) A2`` (N, + extends): the load ``F_L`` of Eq. 11."""
    return (p_piston - atm) * a1 - (p_rod - atm) * a2


@register_jitable
def load_average(force: float, net: float, dt: float, tau: float) -> float:
    """One sample of the exponential average (time constant ``tau``) of the net force."""
    if dt <= 0.0:
        return force
    weight = 1.0 - math.exp(-dt / tau)
    return force + weight * (net - force)


@register_jitable
def static_pressure_piston(force: float, p_rod: float, atm: float, a1: float,
                           a2: float) -> float:
    """Piston-side pressure (Pa abs) that balances the load at rest against ``p_rod``."""
    return atm + (force + (p_rod - atm) * a2) / a1


@register_jitable
def static_pressure_rod(force: float, p_piston: float, atm: float, a1: float,
                        a2: float) -> float:
    """Rod-side pressure (Pa abs) that balances the load at rest against ``p_piston``."""
    return atm + ((p_piston - atm) * a1 - force) / a2


@register_jitable
def static_balance(s: Array, k: Array, mode: int, piston: int, rod: int,  # noqa: PLR0917
                   dt: float, p_piston: float, p_rod: float) -> tuple[float, float]:
    """Learn the load in motion; pull a sealed chamber to the force balance at a stop.

    In motion the net pressure force ``(P1 - P_atm) A1 - (P2 - P_atm) A2`` is averaged over
    ``load_average_time_s`` (:mod:`.load`); at a stop a built-up chamber is pulled towards the
    pressure that balances it with ``static_correction_time_s``.
    """
    atm, a1, a2 = k[K_ATM], k[K_A1], k[K_A2]
    if mode in (MODE_EXTENSION, MODE_RETRACTION):
        s[S_LOAD_FORCE] = load_average(s[S_LOAD_FORCE], net_force(p_piston, p_rod, atm, a1, a2),
                                       dt, k[K_LOAD_TIME])
        return p_piston, p_rod
    correction_time = k[K_STATIC_TIME]
    if correction_time <= 0.0 or dt <= 0.0 or s[S_LAST_MOTION] == NONE:
        return p_piston, p_rod
    weight = 1.0 - math.exp(-dt / correction_time)
    floor = k[K_FLOOR]
    force = s[S_LOAD_FORCE]
    if piston == SOURCE_BUILD_UP and rod in (SOURCE_WORK_PORT, SOURCE_BUILD_UP):
        # Piston side sealed: it carries the load against the rod side.
        target = static_pressure_piston(force, p_rod, atm, a1, a2)
        p_piston = max(p_piston + weight * (target - p_piston), floor)
    elif piston == SOURCE_WORK_PORT and rod == SOURCE_BUILD_UP:
        target = static_pressure_rod(force, p_piston, atm, a1, a2)
        p_rod = max(p_rod + weight * (target - p_rod), floor)
    return p_piston, p_rod


@register_jitable
def initialise(s: Array, k: Array, t: float, p_we: float, p_wr: float) -> None:
    """Take the first accepted sample: ports, pilots and (Section 4.2) the chamber pressures."""
    s[S_T] = t
    s[S_P_WORK_EXTEND], s[S_P_WORK_RETRACT] = p_we, p_wr
    s[S_FED_PISTON], s[S_FED_ROD] = p_we, p_wr
    s[S_PILOT_PISTON], s[S_PILOT_ROD] = p_wr, p_we
    if k[K_INITIAL_FROM_PARAMETER] != 0.0:
        # Counterbalance valves hold both chambers; a higher port pressure opens a check.
        s[S_P_PISTON] = max(k[K_INITIAL_P_PISTON], p_we)
        s[S_P_ROD] = max(k[K_INITIAL_P_ROD], p_wr)
    else:
        s[S_P_PISTON], s[S_P_ROD] = p_we, p_wr
    s[S_LOAD_FORCE] = net_force(s[S_P_PISTON], s[S_P_ROD], k[K_ATM], k[K_A1], k[K_A2])
    s[S_INITIALISED] = 1.0


@register_jitable
def _estimator_step(s: Array, k: Array, t: float, p_work_extend: float,  # noqa: PLR0917
                    p_work_retract: float, u_operator: float, u_valve: float) -> None:
    """One accepted sample of the Section 4 estimator (order in :mod:`.estimator`).

    Inputs are checked by the caller; commands are clipped here. Updates the state ``s`` in
    place and writes the outputs into ``s[S_OUT:S_OUT + N_OUTPUTS]``.
    """
    s[S_CONSECUTIVE_BAD] = 0.0
    u_operator = min(max(u_operator, -1.0), 1.0)
    u_valve = min(max(u_valve, -1.0), 1.0)
    if s[S_INITIALISED] == 0.0:
        initialise(s, k, t, p_work_extend, p_work_retract)
    dt = t - s[S_T]

    p_we = low_pass(s[S_P_WORK_EXTEND], p_work_extend, k[K_PRESSURE_FILTER], dt)
    p_wr = low_pass(s[S_P_WORK_RETRACT], p_work_retract, k[K_PRESSURE_FILTER], dt)
    # Valve flows (Eqs. 1-3, 16), trapezoidal over the step.
    spool = spool_step(s, S_SPOOL, u_valve, dt, k[K_SPOOL_WN], k[K_SPOOL_ZETA], k[K_SPOOL_RATE])
    mode = mode_update(s, k, t, u_operator, p_we, p_wr, dt, spool)
    piston, rod = chamber_sources(mode, stop_mode_equations(mode, s[S_LAST_MOTION]), k)
    p_supply = supply_pressure(k[K_RELIEF_ABS], k[K_RELIEF_OVERRIDE], k[K_PUMP_FLOW],
                               k[K_VALVE_MAX_FLOW] * abs(spool))
    q_extend, q_retract = line_flows(spool, p_we, p_wr, k[K_VALVE_MAX_FLOW],
                                     k[K_COMPENSATOR_DP], k[K_METER_OUT_GAIN], k[K_TANK],
                                     p_supply, k[K_CENTRE_LEAKAGE])
    # Counterbalance pilots: each sees the other work port behind its damping orifice.
    pilot_rod = low_pass(s[S_PILOT_ROD], p_we, k[K_PILOT_ROD_RATE], dt)
    pilot_piston = low_pass(s[S_PILOT_PISTON], p_wr, k[K_PILOT_PISTON_RATE], dt)
    piston, rod = resolve_valve_blocks(s, k, piston, rod, p_we, p_wr, pilot_piston, pilot_rod)
    volume_extend = 0.5 * (s[S_Q_EXTEND] + q_extend) * dt
    volume_retract = 0.5 * (s[S_Q_RETRACT] + q_retract) * dt

    # Ideal position (Eqs. 35-36).
    if k[K_IDEAL_SOURCE] == IDEAL_FROM_VALVE:
        ideal_command = u_valve
    else:
        ideal_command = k[K_OPERATOR_GAIN] * u_operator
    if k[K_IDEAL_THROUGH_SPOOL] != 0.0:
        ideal_command = spool_step(s, S_SPOOL_IDEAL, ideal_command, dt, k[K_SPOOL_WN],
                                   k[K_SPOOL_ZETA], k[K_SPOOL_RATE])
    v_ideal = ideal_velocity(ideal_command, k[K_VALVE_MAX_FLOW], k[K_A1], k[K_A2])
    x_ideal = clamp_to_stroke(s[S_X_IDEAL] + 0.5 * (s[S_V_IDEAL] + v_ideal) * dt, k[K_STROKE])

    # Work-port-side chamber pressures (Eqs. 20, 22; with no flow Eqs. 25-27).
    fed_piston = p_we - k[K_R_FED_PISTON] * q_extend
    fed_rod = p_wr - k[K_R_FED_ROD] * q_retract

    # Position from the chamber that reads its port (Eqs. 32-34).
    x_old = s[S_X_HAT]
    check_closed = gate_fed_side(s, k, t, mode, fed_piston, fed_rod)
    if check_closed:
        piston, rod = SOURCE_BUILD_UP, SOURCE_BUILD_UP
    x_flow = position_step(s, k, t, dt, mode, piston, rod, check_closed, spool, p_we, p_wr,
                           pilot_piston, pilot_rod, fed_piston, fed_rod, volume_extend,
                           volume_retract)
    x_new = end_stop(s, k, t, mode, spool, p_we, p_wr, x_flow)
    # The chambers move with the flow, not with a re-referencing.
    velocity = (x_flow - x_old) / dt if dt > 0.0 else 0.0
    v_hat = low_pass(s[S_V_HAT], velocity, k[K_VELOCITY_FILTER], dt)

    # Chamber pressures (Eqs. 20-27).
    v1, v2 = chamber_volumes(x_new, k[K_V1_MIN], k[K_A1], k[K_V2_MAX], k[K_A2], k[K_STROKE])
    p_piston = chamber_pressure(s, k, t, dt, True, piston, v1, -k[K_A1] * velocity, fed_piston,
                                p_we, pilot_piston)
    p_rod = chamber_pressure(s, k, t, dt, False, rod, v2, k[K_A2] * velocity, fed_rod, p_wr,
                             pilot_rod)
    p_piston, p_rod = static_balance(s, k, mode, piston, rod, dt, p_piston, p_rod)

    # Oscillation (Eq. 37), high-pass, derivative, normalisation.
    # A re-referencing at an end stop is no motion of the boom: x_error does not see it.
    x_error, dx_error = error_filter_step(s, k, x_ideal - x_new + s[S_X_SHIFT], dt)

    s[S_T] = t
    s[S_P_WORK_EXTEND], s[S_P_WORK_RETRACT] = p_we, p_wr
    s[S_PILOT_PISTON], s[S_PILOT_ROD] = pilot_piston, pilot_rod
    s[S_Q_EXTEND], s[S_Q_RETRACT] = q_extend, q_retract
    s[S_V_IDEAL] = v_ideal
    s[S_FED_PISTON], s[S_FED_ROD] = fed_piston, fed_rod
    s[S_P_PISTON], s[S_P_ROD] = p_piston, p_rod
    s[S_SOURCE_PISTON], s[S_SOURCE_ROD] = piston, rod
    s[S_X_HAT], s[S_X_IDEAL], s[S_V_HAT] = x_new, x_ideal, v_hat
    s[S_HAS_OUTPUT] = 1.0
    s[S_OUT] = t
    s[S_OUT + 1] = mode
    s[S_OUT + 2] = p_piston
    s[S_OUT + 3] = p_rod
    s[S_OUT + 4] = x_new
    s[S_OUT + 5] = v_hat
    s[S_OUT + 6] = x_ideal
    s[S_OUT + 7] = x_error
    s[S_OUT + 8] = dx_error
    s[S_OUT + 9] = normalise(x_error, k[K_X_ERROR_MIN], k[K_X_ERROR_MAX])
    s[S_OUT + 10] = normalise(dx_error, k[K_DX_ERROR_MIN], k[K_DX_ERROR_MAX])


estimator_step_py = cast(Callable[[Array, Array, float, float, float, float, float], None],
                         _estimator_step)
estimator_step = cast(Callable[[Array, Array, float, float, float, float, float], None],
                      njit(cache=True)(_estimator_step))
