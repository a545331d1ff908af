"""The controller's per-sample maths as plain functions on explicit arrays, numba-compiled.

The plant's and the estimator's pattern (:mod:`boomstab_sim.core.integrator`,
:mod:`boomstab_estimator.core.kernel`): every function below is plain Python marked
``register_jitable``; :func:`controlled_step` is the same source compiled with
``numba.njit(cache=True)`` and :func:`controlled_step_py` runs it in the interpreter. All the
compiled source lives in this one module, so numba's cache follows its edits.

What it computes, for a step whose inputs the caller has found usable: the gains (fixed, or
the Tables 3-4 rule base of :mod:`.inference` on the scaled normalised inputs), the PD
correction ``clip(kp x_error + kd dx_error, +-limit)`` or the load-pressure feedback
``clip(gain * HP(P1 - (A2/A1) P2))`` (:mod:`.pressure_feedback`), the optional low-pass of
the correction, and ``u_valve = clip(headroom u_operator + correction, -1, 1)``
(:mod:`.pd`). The constants are one float array (``K_*``, :func:`pack_constants`), the state
another (``S_*``, :func:`initial_state`): the filters' memories and the controller's counters.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numpy as np
import numpy.typing as npt
from numba import njit
from numba.extending import register_jitable

from .gate import MODE_UNKNOWN
from .gate import gate_step as _gate_step_source

Array = npt.NDArray[np.float64]

__all__ = [
    'controlled_step',
    'controlled_step_py',
    'initial_state',
    'sensor_port_check',
    'sensor_port_check_py',
    'sensor_port_state',
]

MODE_OFF = 0
MODE_PD = 1
MODE_FUZZY_PD = 2
MODE_PRESSURE_FEEDBACK = 3
MODE_CODES = {'off': MODE_OFF, 'pd': MODE_PD, 'fuzzy_pd': MODE_FUZZY_PD,
              'pressure_feedback': MODE_PRESSURE_FEEDBACK}
STATUS_OK = 0
STATUS_NON_FINITE = 1  # finite inputs whose correction is not (or non-finite pressures)

N_SETS = 7  # input sets NB..PB (membership.INPUT_SET_PEAKS)

# --- constants array
K_MODE = 0
K_KP_MIN = 1  # 1/m
K_KP_MAX = 2  # 1/m
K_KD_MIN = 3  # s/m
K_KD_MAX = 4  # s/m
K_KP_FIXED = 5  # 1/m
K_KD_FIXED = 6  # s/m
K_HEADROOM = 7
K_LIMIT = 8  # valve fraction
K_X_SCALE = 9
K_DX_SCALE = 10
K_PF_GAIN = 11  # 1/Pa
K_PF_CORNER = 12  # rad/s
K_AREA_RATIO = 13
K_LOWPASS = 14  # rad/s, 0 = none
K_OUTPUT_EXPONENT = 15  # the 4 of the output sets (membership.OUTPUT_SET_EXPONENT)
K_KP_BIG = 16  # 49: 1 where Table 3's rule (row x̄, column Δx̄) says B
K_KD_BIG = K_KP_BIG + N_SETS * N_SETS  # 49: Table 4
K_CELLS = K_KD_BIG + N_SETS * N_SETS  # 6 x 4: foot_high, falling_run, foot_low, rising_run
K_GATE = K_CELLS + 4 * (N_SETS - 1)  # the gate (core/gate.py): enabled, then its 6 settings
K_GATE_ENABLED = K_GATE
K_GATE_EXTEND_DELAY = K_GATE + 1  # s
K_GATE_RETRACT_DELAY = K_GATE + 2  # s
K_GATE_FADE = K_GATE + 3  # s
K_GATE_RING = K_GATE + 4  # m
K_GATE_STOP_MAX = K_GATE + 5  # s
K_GATE_ENVELOPE = K_GATE + 6  # s
N_CONSTANTS = K_GATE + 7

# --- state array
S_HP_SET = 0  # the load-pressure high-pass has a previous sample
S_HP_T = 1  # s
S_HP_P = 2  # Pa
S_HP_Y = 3  # Pa
S_LP_SET = 4  # the correction's low-pass has a previous sample
S_LP_T = 5  # s
S_LP_Y = 6  # valve fraction
S_IN_FALLBACK = 7
S_UPDATES = 8
S_FALLBACK_UPDATES = 9
S_FALLBACK_ENTRIES = 10
S_OPERATOR_REJECTED = 11
S_OPERATOR_CLIPPED = 12
S_BY_REASON = 13  # one counter per controller.FALLBACK_REASONS
N_REASONS = 5
S_GATE_SET = S_BY_REASON + N_REASONS  # the gate has a previous step
S_GATE_T = S_GATE_SET + 1  # s
S_GATE_GAIN = S_GATE_SET + 2  # the gate's gain, in [0, 1]
S_GATE_SINCE = S_GATE_SET + 3  # s in the last mode
S_GATE_ENVELOPE = S_GATE_SET + 4  # m
S_GATE_MODE = S_GATE_SET + 5  # the estimator's mode at the previous step
N_STATE = S_GATE_SET + 6


def initial_state() -> Array:
    """The state after a reset: filters empty, counters zero, not in fallback."""
    return np.zeros(N_STATE)


@register_jitable
def saturate(value: float) -> float:
    """Clip to [-1, 1]."""
    return min(1.0, max(-1.0, value))


@register_jitable
def valve_command(u_operator: float, correction: float, command_headroom: float) -> float:
    """``clip(command_headroom * u_operator + correction, -1, 1)``."""
    return min(1.0, max(-1.0, command_headroom * u_operator + correction))


@register_jitable
def pd_correction(x_error: float, dx_error: float, kp: float, kd: float,
                  correction_limit: float) -> float:
    """``kp x_error + kd dx_error``, limited to +-``correction_limit``."""
    return min(correction_limit, max(-correction_limit, kp * x_error + kd * dx_error))


@register_jitable
def cell(value: float, k: Array) -> tuple[int, float, float]:
    """Index of the input set whose peak is just below ``value`` and the two memberships.

    With neighbouring triangles crossing at 0.5, a (clipped) input lies between two adjacent
    peaks and only those two sets can be non-zero.
    """
    clipped = min(1.0, max(-1.0, value))
    lower = min(N_SETS - 2, max(0, math.floor((clipped + 1.0) * 3.0)))
    at = K_CELLS + 4 * lower
    membership_low = (k[at] - clipped) / k[at + 1]
    membership_high = (clipped - k[at + 2]) / k[at + 3]
    return lower, min(1.0, max(0.0, membership_low)), min(1.0, max(0.0, membership_high))


@register_jitable
def normalised_gains(x_error_norm: float, dx_error_norm: float,
                     k: Array) -> tuple[float, float]:
    """K'_p and K'_d of the rule base for one pair of inputs (:mod:`.inference`).

    From the at most four rules that can fire: product strength, each rule's output set
    inverted at its strength, strength-weighted mean.
    """
    row, x_low, x_high = cell(x_error_norm, k)
    column, dx_low, dx_high = cell(dx_error_norm, k)
    total = 0.0
    kp_sum = 0.0
    kd_sum = 0.0
    for corner in range(4):
        i = row + (corner >> 1)
        j = column + (corner & 1)
        strength = (x_high if corner >> 1 else x_low) * (dx_high if corner & 1 else dx_low)
        exponent = -k[K_OUTPUT_EXPONENT] * strength
        decay = math.exp(exponent)
        rising = -math.expm1(exponent)
        total += strength
        kp_sum += strength * (rising if k[K_KP_BIG + N_SETS * i + j] != 0.0 else decay)
        kd_sum += strength * (rising if k[K_KD_BIG + N_SETS * i + j] != 0.0 else decay)
    return kp_sum / total, kd_sum / total


@register_jitable
def load_pressure(p_chamber_piston: float, p_chamber_rod: float, area_ratio: float) -> float:
    """``P1 - area_ratio * P2`` (Pa): the force on the piston per piston area."""
    return p_chamber_piston - area_ratio * p_chamber_rod


@register_jitable
def load_pressure_highpass(s: Array, t: float, p_load: float, corner_rad_s: float) -> float:
    """First-order high-pass ``s / (s + corner)`` of the load pressure at the caller's stamps.

    A call with a time not after the previous one restarts the filter (returns 0).
    """
    if s[S_HP_SET] == 0.0 or not t > s[S_HP_T]:
        s[S_HP_SET], s[S_HP_T], s[S_HP_P], s[S_HP_Y] = 1.0, t, p_load, 0.0
        return 0.0
    dt = t - s[S_HP_T]
    y = (s[S_HP_Y] + p_load - s[S_HP_P]) / (1.0 + corner_rad_s * dt)
    s[S_HP_T], s[S_HP_P], s[S_HP_Y] = t, p_load, y
    return float(y)


@register_jitable
def correction_lowpass(s: Array, t: float, correction: float, corner_rad_s: float) -> float:
    """The correction through the first-order low-pass (exact at the step); 0 rad/s = none.

    Restarts at the current correction when it has no previous sample or time did not advance.
    """
    if corner_rad_s <= 0.0:
        return correction
    if s[S_LP_SET] == 0.0 or not t > s[S_LP_T]:
        s[S_LP_Y] = correction
    else:
        weight = 1.0 - math.exp(-corner_rad_s * (t - s[S_LP_T]))
        s[S_LP_Y] += weight * (correction - s[S_LP_Y])
    s[S_LP_SET] = 1.0
    s[S_LP_T] = t
    return float(s[S_LP_Y])


#: The gate's step (its source: core/gate.py, a plain function of floats on explicit state).
#: Numba's cache of the kernels below keys on this file: after an edit of gate.py, touch this
#: one (or clear __pycache__) so that the compiled kernel follows.
gate_step = register_jitable(_gate_step_source)


@register_jitable
def gate_gain(s: Array, k: Array, t: float, mode: int, x_error: float) -> float:
    """Advance the gate by one step on the state's gate block; its gain (1 when disabled)."""
    if k[K_GATE_ENABLED] == 0.0:
        return 1.0
    first = s[S_GATE_SET] == 0.0
    dt = 0.0 if first else max(0.0, t - s[S_GATE_T])
    last_mode = MODE_UNKNOWN if first else int(s[S_GATE_MODE])
    gain, since, envelope, new_mode = gate_step(
        s[S_GATE_GAIN], s[S_GATE_SINCE], s[S_GATE_ENVELOPE], last_mode, mode, x_error, dt,
        k[K_GATE_EXTEND_DELAY], k[K_GATE_RETRACT_DELAY], k[K_GATE_FADE], k[K_GATE_RING],
        k[K_GATE_STOP_MAX], k[K_GATE_ENVELOPE])
    s[S_GATE_SET] = 1.0
    s[S_GATE_T] = t
    s[S_GATE_GAIN] = gain
    s[S_GATE_SINCE] = since
    s[S_GATE_ENVELOPE] = envelope
    s[S_GATE_MODE] = float(new_mode)
    return float(gain)


@register_jitable
def _controlled_step(s: Array, k: Array, t: float, u_operator: float,  # noqa: PLR0917
                     x_error: float, dx_error: float, x_error_norm: float,
                     dx_error_norm: float, p_chamber_piston: float,
                     p_chamber_rod: float,
                     estimator_mode: int) -> tuple[int, float, float, float, float]:
    """One controlled step (mode pd, fuzzy_pd or pressure_feedback) on usable inputs.

    Args:
        s: State (updated in place).
        k: Constants.
        t: Update time (s).
        u_operator: Operator's command as used (finite, in [-1, 1]).
        x_error: High-passed position error (m).
        dx_error: Its derivative (m/s).
        x_error_norm: Normalised error seen, in [-1, 1].
        dx_error_norm: Normalised derivative seen, in [-1, 1].
        p_chamber_piston: P1 estimate (Pa abs; NaN: not given), pressure feedback only.
        p_chamber_rod: P2 estimate (Pa abs), likewise.
        estimator_mode: The estimator's mode (core/gate.py's ``MODE_*``; -1: none given).

    Returns:
        ``(status, u_valve, kp, kd, correction)``; on ``STATUS_NON_FINITE`` the caller falls
        back and the rest is meaningless.
    """
    mode = int(k[K_MODE])
    limit = k[K_LIMIT]
    kp = 0.0
    kd = 0.0
    if mode == MODE_PRESSURE_FEEDBACK:
        if not (math.isfinite(p_chamber_piston) and math.isfinite(p_chamber_rod)):
            return STATUS_NON_FINITE, 0.0, 0.0, 0.0, 0.0
        p_hp = load_pressure_highpass(
            s, t, load_pressure(p_chamber_piston, p_chamber_rod, k[K_AREA_RATIO]),
            k[K_PF_CORNER])
        correction = min(limit, max(-limit, k[K_PF_GAIN] * p_hp))
    else:
        if mode == MODE_PD:
            kp, kd = k[K_KP_FIXED], k[K_KD_FIXED]
        else:
            kp_norm, kd_norm = normalised_gains(saturate(k[K_X_SCALE] * x_error_norm),
                                                saturate(k[K_DX_SCALE] * dx_error_norm), k)
            kp = k[K_KP_MIN] + kp_norm * (k[K_KP_MAX] - k[K_KP_MIN])
            kd = k[K_KD_MIN] + kd_norm * (k[K_KD_MAX] - k[K_KD_MIN])
        raw = kp * x_error + kd * dx_error
        if not math.isfinite(raw):
            return STATUS_NON_FINITE, 0.0, 0.0, 0.0, 0.0
        correction = min(limit, max(-limit, raw))
    gate = gate_gain(s, k, t, estimator_mode, x_error)
    correction = correction_lowpass(s, t, gate * correction, k[K_LOWPASS])
    return (STATUS_OK, valve_command(u_operator, correction, k[K_HEADROOM]), float(kp),
            float(kd), float(correction))


# ---------------------------------------------------------------------- sensor tests
# (supervision.SensorMonitor): the per-step plausibility tests of one work-port transducer.
SENSOR_OK = 0
SENSOR_JUMP = 1
SENSOR_STUCK = 2
SENSOR_NOISE = 3
SENSOR_DRIFT = 4

# constants of the sensor tests (their own array, supervision.sensor_constants)
Q_MAX_STEP = 0  # Pa per period
Q_STUCK_SAMPLES = 1
Q_NOISE_WINDOW = 2  # samples
Q_NOISE_RMS = 3  # Pa
Q_REST_WINDOW = 4  # samples
Q_PERIOD = 5  # s
Q_REST_TAU_MIN = 6  # s
Q_REST_P_EQ_LOW = 7  # Pa abs
Q_REST_P_EQ_HIGH = 8  # Pa abs
Q_REST_BAND = 9  # Pa
N_SENSOR_CONSTANTS = 10

# one port's block of the sensor state (sensor_port_state)
P_HISTORY_COUNT = 0
P_HISTORY_HEAD = 1  # next slot written
P_REPEATS = 2
P_REST_COUNT = 3
P_REST_HEAD = 4
P_REST_P0_SET = 5
P_REST_P0 = 6  # Pa abs
P_REST_STEPS = 7  # full windows since the one that gave p0
P_BUFFERS = 8  # history (noise window + 2 readings), then the rest window


def sensor_port_state(q: Array) -> Array:
    """An empty state block of one port for the sensor constants ``q``."""
    return np.zeros(P_BUFFERS + int(q[Q_NOISE_WINDOW]) + 2 + int(q[Q_REST_WINDOW]))


@register_jitable
def exact_sum(values: Array, start: int, count: int) -> float:
    """The correctly rounded sum of ``values[start:start + count]`` (finite), as ``math.fsum``.

    Shewchuk's exact partials, then the round-half-even correction of the last partials.
    """
    partials = np.empty(count + 1)
    n = 0
    for index in range(start, start + count):
        x = values[index]
        i = 0
        for j in range(n):
            y = partials[j]
            if abs(x) < abs(y):
                x, y = y, x
            hi = x + y
            lo = y - (hi - x)
            if lo != 0.0:
                partials[i] = lo
                i += 1
            x = hi
        n = i
        partials[n] = x
        n += 1
    if n == 0:
        return 0.0
    n -= 1
    hi = partials[n]
    lo = 0.0
    while n > 0:
        x = hi
        n -= 1
        y = partials[n]
        hi = x + y
        lo = y - (hi - x)
        if lo != 0.0:
            break
    if n > 0 and ((lo < 0.0 and partials[n - 1] < 0.0) or (lo > 0.0 and partials[n - 1] > 0.0)):
        y = lo * 2.0
        x = hi + y
        if y == x - hi:
            hi = x
    return float(hi)


@register_jitable
def rest_envelope_bounds(t_s: float, p0_pa: float, tau_min_s: float,  # noqa: PLR0917
                         p_eq_low_pa: float, p_eq_high_pa: float,
                         band_pa: float) -> tuple[float, float]:
    """``(lower, upper)`` a healthy port's windowed mean stays in (supervision.rest_envelope)."""
    decay = math.exp(-t_s / tau_min_s)
    upper = max(p0_pa, p_eq_high_pa - (p_eq_high_pa - p0_pa) * decay)
    lower = min(p0_pa, p_eq_low_pa + (p0_pa - p_eq_low_pa) * decay)
    return lower - band_pa, upper + band_pa


@register_jitable
def sensor_port_restart(m: Array) -> None:
    """Forget the port's history (the next reading does not follow the last one)."""
    m[P_HISTORY_COUNT] = m[P_HISTORY_HEAD] = m[P_REPEATS] = 0.0
    sensor_port_end_rest(m)


@register_jitable
def sensor_port_end_rest(m: Array) -> None:
    """Leave the rest test: its window and its mean at arming are forgotten."""
    m[P_REST_COUNT] = m[P_REST_HEAD] = m[P_REST_P0_SET] = m[P_REST_STEPS] = 0.0


@register_jitable
def _sensor_port_check(m: Array, q: Array, reading: float, valve_open: bool,
                       at_rest: bool) -> int:
    """The first failed test of one finite reading (``SENSOR_*``), updating the port's state.

    Jump (more than the largest step from the previous reading), stuck (the same reading
    ``stuck_samples`` times with the valve open), noise (RMS of the second difference over the
    window), drift at rest (the windowed mean outside :func:`rest_envelope_bounds`).
    """
    window = int(q[Q_NOISE_WINDOW])
    size = window + 2
    count = int(m[P_HISTORY_COUNT])
    head = int(m[P_HISTORY_HEAD])
    reason = SENSOR_OK
    if count > 0:
        previous = m[P_BUFFERS + (head - 1) % size]
        if abs(reading - previous) > q[Q_MAX_STEP]:
            reason = SENSOR_JUMP
        m[P_REPEATS] = m[P_REPEATS] + 1.0 if reading == previous and valve_open else 0.0
        if m[P_REPEATS] >= q[Q_STUCK_SAMPLES] - 1 and reason == SENSOR_OK:
            reason = SENSOR_STUCK
    m[P_BUFFERS + head] = reading
    head = (head + 1) % size
    count = min(count + 1, size)
    m[P_HISTORY_HEAD] = head
    m[P_HISTORY_COUNT] = count
    if count >= size:
        # oldest first: the slot after the newest
        total = 0.0
        for i in range(2, size):
            v0 = m[P_BUFFERS + (head + i - 2) % size]
            v1 = m[P_BUFFERS + (head + i - 1) % size]
            v2 = m[P_BUFFERS + (head + i) % size]
            d = v2 - 2 * v1 + v0
            total += d * d
        rms = math.sqrt(total / (size - 2))
        if rms > q[Q_NOISE_RMS] and reason == SENSOR_OK:
            reason = SENSOR_NOISE
    if at_rest:
        rest = int(q[Q_REST_WINDOW])
        at = P_BUFFERS + size
        m[at + int(m[P_REST_HEAD])] = reading
        m[P_REST_HEAD] = (m[P_REST_HEAD] + 1) % rest
        m[P_REST_COUNT] = min(m[P_REST_COUNT] + 1, rest)
        if m[P_REST_COUNT] == rest:
            mean = exact_sum(m, at, rest) / rest
            if m[P_REST_P0_SET] == 0.0:
                m[P_REST_P0_SET] = 1.0
                m[P_REST_P0] = mean
            else:
                m[P_REST_STEPS] += 1.0
                lower, upper = rest_envelope_bounds(
                    m[P_REST_STEPS] * q[Q_PERIOD], m[P_REST_P0], q[Q_REST_TAU_MIN],
                    q[Q_REST_P_EQ_LOW], q[Q_REST_P_EQ_HIGH], q[Q_REST_BAND])
                if not lower <= mean <= upper and reason == SENSOR_OK:
                    reason = SENSOR_DRIFT
    else:
        sensor_port_end_rest(m)
    return reason


StepFunction = Callable[[Array, Array, float, float, float, float, float, float, float, float,
                         int], tuple[int, float, float, float, float]]
controlled_step_py = cast(StepFunction, _controlled_step)
controlled_step = cast(StepFunction, njit(cache=True)(_controlled_step))
SensorFunction = Callable[[Array, Array, float, bool, bool], int]
sensor_port_check_py = cast(SensorFunction, _sensor_port_check)
sensor_port_check = cast(SensorFunction, njit(cache=True)(_sensor_port_check))
