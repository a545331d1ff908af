"""The estimator of Section 4: chamber pressures, position and x_error from work-port pressures.

One call of :meth:`Estimator.update` per control period, with the time passed in. Inputs are
ONLY the two work-port pressures, the operator command and the valve command actually sent.
Order of one step:

1. Reject the sample if any input is non-finite, a port pressure lies outside
   ``[p_work_valid_min_abs_pa, p_work_valid_max_abs_pa]`` or time runs backwards: hold the last
   good state, count it, and report ``degraded`` after ``degraded_after_samples`` in a row.
2. Optional first-order low-pass of the port pressures; the mode logic (:mod:`.modes`).
3. Spool of the valve from ``u_valve`` and the valve's line flows (:mod:`.valve`, Eqs. 1-3, 16);
   a second, nominal spool from the command chosen by ``x_ideal_command_source`` (the
   operator's, or the valve command sent) drives ``x_ideal`` (Eqs. 35-36).
4. Position from the chamber whose pressure comes from its work port (:mod:`.position`,
   Eqs. 32-34): the fed chamber in motion (taken as sealed at the start of a motion until its
   one-way valve opens), the open side at a stop; frozen at REST. Put on an end of the stroke
   when the ports show the boom stalled on it: fed port at the relief, return port at tank
   (:func:`.kernel.end_stop`).
5. Chamber pressures (:mod:`.chamber`): work-port side algebraic (Eqs. 20, 22, 25-27), the
   other side by the implicit build-up step (Eqs. 21, 23, 24) with the new position.
6. ``x_error = x_ideal - x_hat`` (Eq. 37), high-passed, differentiated, normalised
   (:mod:`.oscillation`).

Steps 2-6 are one compiled kernel on explicit arrays (:mod:`.kernel`); this class checks the
inputs, keeps the kernel's constants and state, and turns its outputs into an
:class:`Estimate`. :meth:`Estimator.state` and :meth:`Estimator.with_state` take and restore
a complete snapshot (one float array).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass
from typing import Self

import numpy as np
import numpy.typing as npt

from boomstab_estimator.core import kernel as kn
from boomstab_estimator.core.chamber import ChamberSource
from boomstab_estimator.core.modes import EstimatorMode
from boomstab_estimator.core.oscillation import error_filter_matrices
from boomstab_estimator.core.params import EstimatorParams
from boomstab_estimator.core.valve import meter_out_gain

__all__ = ['Estimate', 'Estimator', 'EstimatorMode', 'pack_constants']

_LOG = logging.getLogger(__name__)

Array = npt.NDArray[np.float64]

_SOURCE_CODES = {ChamberSource.WORK_PORT.value: kn.SOURCE_WORK_PORT,
                 ChamberSource.BUILD_UP.value: kn.SOURCE_BUILD_UP,
                 ChamberSource.VALVE_BLOCK.value: kn.SOURCE_VALVE_BLOCK}
_IDEAL_SOURCE_CODES = {'operator': kn.IDEAL_FROM_OPERATOR, 'valve': kn.IDEAL_FROM_VALVE}


@dataclass(frozen=True, kw_only=True)
class Estimate:
    """One estimator output (interfaces.md); SI units, pressures absolute."""

    t: float  # s
    mode: EstimatorMode
    p_chamber_piston: float  # Pa abs, P1 hat
    p_chamber_rod: float  # Pa abs, P2 hat
    x_hat: float  # m, 0 = fully retracted
    v_hat: float  # m/s (Eq. 34)
    x_ideal: float  # m (Eq. 35)
    x_error: float  # m, high-passed x_ideal - x_hat (Eq. 37)
    dx_error: float  # m/s, time derivative of x_error
    x_error_norm: float  # in [-1, 1]
    dx_error_norm: float  # in [-1, 1]
    degraded: bool
    rejected_samples: int


def _rate(time_constant_s: float) -> float:
    """Cut-off (rad/s) of a first-order lag; 0 (no filter) for a zero time constant."""
    return 1.0 / time_constant_s if time_constant_s > 0.0 else 0.0


def pack_constants(p: EstimatorParams) -> Array:
    """The kernel's constants array (``kernel.K_*``) for these parameters."""
    k = np.zeros(kn.N_CONSTANTS)
    relief_abs = p.atmospheric_pressure_abs_pa + p.relief_setting_pa
    k[kn.K_PRESSURE_FILTER] = p.pressure_filter_rad_s
    k[kn.K_SPOOL_WN] = p.spool_wn_rad_s
    k[kn.K_SPOOL_ZETA] = p.spool_zeta
    k[kn.K_SPOOL_RATE] = (1.0 / p.spool_full_stroke_time_s if p.spool_full_stroke_time_s > 0
                          else math.inf)
    k[kn.K_COMMAND_DEADBAND] = p.command_deadband
    k[kn.K_VALVE_DEADBAND] = p.valve_deadband
    k[kn.K_REST_SETTLE] = p.rest_settle_time_s
    k[kn.K_REST_BAND] = p.rest_steady_band_pa
    k[kn.K_REST_FAST] = p.rest_fast_filter_rad_s
    k[kn.K_REST_SLOW] = p.rest_slow_filter_rad_s
    k[kn.K_SRC_RETRACTION_PISTON] = _SOURCE_CODES[p.stop_after_retraction_piston_source]
    k[kn.K_SRC_RETRACTION_ROD] = _SOURCE_CODES[p.stop_after_retraction_rod_source]
    k[kn.K_SRC_EXTENSION_ROD] = _SOURCE_CODES[p.stop_after_extension_rod_source]
    k[kn.K_RELIEF_ABS] = relief_abs
    k[kn.K_RELIEF_OVERRIDE] = p.relief_override_pa
    k[kn.K_PUMP_FLOW] = p.pump_flow_m3s
    k[kn.K_VALVE_MAX_FLOW] = p.valve_max_flow_m3s
    k[kn.K_COMPENSATOR_DP] = p.compensator_dp_pa
    k[kn.K_METER_OUT_GAIN] = meter_out_gain(valve_max_flow_m3s=p.valve_max_flow_m3s,
                                            compensator_dp_pa=p.compensator_dp_pa,
                                            meter_out_gain_ratio=p.meter_out_gain_ratio)
    k[kn.K_TANK] = p.tank_pressure_abs_pa
    k[kn.K_CENTRE_LEAKAGE] = p.valve_centre_leakage_m3_s_pa
    k[kn.K_PILOT_ROD_RATE] = _rate(p.cbv_rod_pilot_time_constant_s)
    k[kn.K_PILOT_PISTON_RATE] = _rate(p.cbv_pilot_time_constant_s)
    k[kn.K_OPERATOR_GAIN] = p.operator_to_valve_gain
    k[kn.K_IDEAL_THROUGH_SPOOL] = float(p.x_ideal_through_spool)
    k[kn.K_IDEAL_SOURCE] = _IDEAL_SOURCE_CODES[p.x_ideal_command_source]
    k[kn.K_A1] = p.piston_area_m2
    k[kn.K_A2] = p.rod_side_area_m2
    k[kn.K_STROKE] = p.stroke_m
    k[kn.K_R_FED_PISTON] = p.r1_pa_s_m3 + p.r_trans_extend_pa_s_m3  # R1 + R_trans(e), Eq. 20
    k[kn.K_R_FED_ROD] = p.r2_pa_s_m3 + p.r_trans_retract_pa_s_m3  # R2 + R_trans(r), Eq. 22
    k[kn.K_CHECK_TIMEOUT] = p.check_open_timeout_s
    k[kn.K_END_STOP_ON] = float(p.end_stop_recognition)
    k[kn.K_STALL] = relief_abs - p.end_stop_margin_pa  # fed port at the relief
    k[kn.K_DRAINED] = p.tank_pressure_abs_pa + p.end_stop_return_max_pa  # return port at tank
    k[kn.K_END_STOP_CONFIRM] = p.end_stop_confirm_time_s
    k[kn.K_END_STOP_WINDOW] = p.end_stop_window_m
    k[kn.K_VELOCITY_FILTER] = p.velocity_filter_rad_s
    k[kn.K_V1_MIN] = p.piston_dead_volume_m3
    k[kn.K_V2_MAX] = p.rod_max_volume_m3
    k[kn.K_BULK_PISTON] = p.bulk_modulus_piston_pa
    k[kn.K_BULK_ROD] = p.bulk_modulus_rod_pa
    k[kn.K_LINE_EXTEND] = p.line_volume_extend_m3
    k[kn.K_LINE_RETRACT] = p.line_volume_retract_m3
    k[kn.K_BULK_LINE] = p.bulk_modulus_line_pa
    k[kn.K_FLOOR] = p.chamber_pressure_floor_abs_pa
    k[kn.K_BLEND_TIME] = p.switch_blend_time_s
    k[kn.K_CHECK_MARGIN] = p.check_open_margin_pa
    k[kn.K_CHECK_GAIN] = p.check_flow_gain
    k[kn.K_CBV_GAIN] = p.cbv_flow_gain
    k[kn.K_CRACK_PISTON] = p.cbv_piston_crack_pa
    k[kn.K_SPAN_PISTON] = p.cbv_piston_span_pa
    k[kn.K_CRACK_ROD] = p.cbv_rod_crack_pa
    k[kn.K_SPAN_ROD] = p.cbv_rod_span_pa
    k[kn.K_PILOT_RATIO] = p.cbv_pilot_ratio
    k[kn.K_LINE_R_EXTEND] = p.r_trans_extend_pa_s_m3
    k[kn.K_LINE_R_RETRACT] = p.r_trans_retract_pa_s_m3
    k[kn.K_ATM] = p.atmospheric_pressure_abs_pa
    k[kn.K_OPENING_EXPONENT] = p.cbv_opening_exponent
    k[kn.K_PORT_REFERENCED] = float(p.cbv_port_referenced)
    k[kn.K_LOAD_TIME] = p.load_average_time_s
    k[kn.K_STATIC_TIME] = p.static_correction_time_s
    k[kn.K_X_ERROR_MIN] = p.x_error_min_m
    k[kn.K_X_ERROR_MAX] = p.x_error_max_m
    k[kn.K_DX_ERROR_MIN] = p.dx_error_min_m_s
    k[kn.K_DX_ERROR_MAX] = p.dx_error_max_m_s
    kn.put_error_filter(k, *error_filter_matrices(
        highpass_cutoff_rad_s=p.highpass_cutoff_rad_s, highpass_order=p.highpass_order,
        derivative_cutoff_rad_s=p.derivative_cutoff_rad_s))
    k[kn.K_INITIAL_FROM_PARAMETER] = float(p.initial_pressure_source == 'parameter')
    k[kn.K_INITIAL_P_PISTON] = p.initial_p_chamber_piston_abs_pa
    k[kn.K_INITIAL_P_ROD] = p.initial_p_chamber_rod_abs_pa
    k[kn.K_INITIAL_POSITION] = p.initial_position_m
    return k


class Estimator:
    """Section 4 estimator; see the module docstring for one step.

    Args:
        params: The estimator's constants.
        compiled: Run the numba-compiled kernel (default); False runs the same source in the
            interpreter (debugging, the kernel tests).
    """

    def __init__(self, params: EstimatorParams, *, compiled: bool = True) -> None:
        self.params = params
        self.compiled = compiled
        self._k = pack_constants(params)
        self._s = kn.initial_state(self._k)
        self._end_stops_logged = 0.0
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget everything: the next accepted sample initialises the estimator again."""
        self._s = kn.initial_state(self._k)
        self._end_stops_logged = 0.0

    def warm_up(self) -> None:
        """Load the compiled kernel now (numba's cache, or a compilation), not at the first sample.

        One step on a scratch copy of the initial state; this estimator's state is untouched.
        The first call in a process takes seconds: a node does it before it serves.
        """
        if self.compiled:
            kn.estimator_step(kn.initial_state(self._k), self._k, 0.0,
                              self.params.atmospheric_pressure_abs_pa,
                              self.params.atmospheric_pressure_abs_pa, 0.0, 0.0)

    def state(self) -> Array:
        """A snapshot of the complete state (a copy of the kernel's state array)."""
        return self._s.copy()

    def with_state(self, state: Array) -> Self:
        """Restore a snapshot taken by :meth:`state` (copied in); returns this estimator.

        Raises:
            ValueError: Not a state array of this estimator's layout.
        """
        array = np.array(state, dtype=np.float64)
        if array.shape != (kn.N_STATE,):
            raise ValueError(f'state: must be an array of {kn.N_STATE} floats, '
                             f'got shape {array.shape}')
        self._s = array
        self._end_stops_logged = float(array[kn.S_END_STOPS])
        return self

    def continuous_states(self) -> tuple[int, ...]:
        """Indices into :meth:`state` of the real values that evolve between calls.

        What a linearisation perturbs: time stamps, the filters', spools' and mode logic's
        states, pressures, flows, position, the learnt load, the deferred increment while one is
        held and the stop's time while a stop lasts. Codes, flags, counters, the error filter's
        cached matrices and the last outputs are left out.
        """
        s = self._s
        n_filter = int(self._k[kn.K_FILTER_N])
        indices = [kn.S_T]
        if math.isfinite(s[kn.S_T_STOP]):
            indices.append(kn.S_T_STOP)
        if s[kn.S_FAST_SET] != 0.0:
            indices += [kn.S_FAST_EXTEND, kn.S_FAST_RETRACT]
        indices += [kn.S_SLOW_EXTEND, kn.S_SLOW_RETRACT, kn.S_ENVELOPE_EXTEND,
                    kn.S_ENVELOPE_RETRACT]
        indices += range(kn.S_SPOOL, kn.S_SPOOL + 3)
        indices += range(kn.S_SPOOL_IDEAL, kn.S_SPOOL_IDEAL + 3)
        indices += range(kn.S_FILTER_X, kn.S_FILTER_X + n_filter)
        indices += [kn.S_FILTER_INPUT, kn.S_FILTER_DT]
        indices += [kn.S_BLEND_PISTON, kn.S_BLEND_PISTON + 1, kn.S_BLEND_ROD, kn.S_BLEND_ROD + 1]
        indices += range(kn.S_P_WORK_EXTEND, kn.S_P_ROD + 1)
        indices += [kn.S_LOAD_FORCE, kn.S_X_HAT, kn.S_X_IDEAL, kn.S_V_HAT, kn.S_STALL_START,
                    kn.S_X_SHIFT]
        if s[kn.S_HOLD_SET] != 0.0:
            indices += range(kn.S_HOLD + 1, kn.S_HOLD + 7)
        indices += [kn.S_HOLD_START, kn.S_GATE_START]
        return tuple(indices)

    @property
    def mode(self) -> EstimatorMode:
        """Current mode."""
        return EstimatorMode(int(self._s[kn.S_MODE]))

    @property
    def load_force_n(self) -> float:
        """The load learnt in motion, ``(P1 - P_atm) A1 - (P2 - P_atm) A2`` averaged (N)."""
        return float(self._s[kn.S_LOAD_FORCE])

    @property
    def end_stops_recognised(self) -> int:
        """End stops recognised (x_hat re-referenced) since the last reset."""
        return int(self._s[kn.S_END_STOPS])

    # ------------------------------------------------------------------ input checks
    def _sample_ok(self, t: float, p_work_extend: float, p_work_retract: float,
                   u_operator: float, u_valve: float) -> str | None:
        for v in (t, p_work_extend, p_work_retract, u_operator, u_valve):
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                return 'non-finite input'
        low, high = self.params.p_work_valid_min_abs_pa, self.params.p_work_valid_max_abs_pa
        if not (low <= p_work_extend <= high and low <= p_work_retract <= high):
            return 'work-port pressure out of range'
        if self._s[kn.S_INITIALISED] != 0.0 and t < self._s[kn.S_T]:
            return 'time ran backwards'
        return None

    def _reject(self, t: float, reason: str) -> Estimate:
        s = self._s
        s[kn.S_REJECTED] += 1.0
        s[kn.S_CONSECUTIVE_BAD] += 1.0
        consecutive = int(s[kn.S_CONSECUTIVE_BAD])
        limit = self.params.degraded_after_samples
        if consecutive == limit:
            _LOG.warning('estimator degraded: %d consecutive rejected samples (%s)',
                         consecutive, reason)
        t_out = t if isinstance(t, (int, float)) and math.isfinite(t) else float(s[kn.S_T])
        if s[kn.S_HAS_OUTPUT] != 0.0:
            base = self._output()
        else:  # nothing accepted yet: the held state
            base = Estimate(
                t=float(s[kn.S_T]), mode=self.mode, p_chamber_piston=float(s[kn.S_P_PISTON]),
                p_chamber_rod=float(s[kn.S_P_ROD]), x_hat=float(s[kn.S_X_HAT]),
                v_hat=float(s[kn.S_V_HAT]), x_ideal=float(s[kn.S_X_IDEAL]), x_error=0.0,
                dx_error=0.0, x_error_norm=0.0, dx_error_norm=0.0, degraded=False,
                rejected_samples=0)
        return dataclasses.replace(base, t=float(t_out), degraded=consecutive >= limit,
                                   rejected_samples=int(s[kn.S_REJECTED]))

    def _output(self) -> Estimate:
        """The last accepted sample's estimate, from the state's output slots."""
        s = self._s
        (t, mode, p_piston, p_rod, x_hat, v_hat, x_ideal, x_error, dx_error, x_error_norm,
         dx_error_norm) = s[kn.S_OUT:kn.S_OUT + kn.N_OUTPUTS].tolist()
        return Estimate(
            t=t, mode=EstimatorMode(int(mode)), p_chamber_piston=p_piston, p_chamber_rod=p_rod,
            x_hat=x_hat, v_hat=v_hat, x_ideal=x_ideal, x_error=x_error, dx_error=dx_error,
            x_error_norm=x_error_norm, dx_error_norm=dx_error_norm, degraded=False,
            rejected_samples=int(s[kn.S_REJECTED]))

    # ------------------------------------------------------------------ one step
    def update(self, t: float, p_work_extend: float, p_work_retract: float,
               u_operator: float, u_valve: float) -> Estimate:
        """Process one sample.

        Args:
            t: Sample time (s).
            p_work_extend: Measured P_we (Pa abs).
            p_work_retract: Measured P_wr (Pa abs).
            u_operator: Operator command, fraction of full scale (clipped to [-1, 1]).
            u_valve: Valve command actually sent, fraction (clipped to [-1, 1]).

        Returns:
            The estimate at ``t``; on a rejected sample the last good one, re-stamped.
        """
        reason = self._sample_ok(t, p_work_extend, p_work_retract, u_operator, u_valve)
        if reason is not None:
            return self._reject(t, reason)
        step = kn.estimator_step if self.compiled else kn.estimator_step_py
        step(self._s, self._k, float(t), float(p_work_extend), float(p_work_retract),
             float(u_operator), float(u_valve))
        if self._s[kn.S_END_STOPS] != self._end_stops_logged:
            self._end_stops_logged = float(self._s[kn.S_END_STOPS])
            _LOG.debug('end stop recognised at t=%.3f s: x_hat -> %.4f m', t,
                       self._s[kn.S_X_HAT])
        return self._output()
