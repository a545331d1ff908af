"""The estimator of Section 4: chamber pressures, position and x_error from work-port pressures.

One call of :meth:`Estimator.update` per control period, with the time passed in. Inputs are
ONLY the two work-port pressures, the operator command and the valve command actually sent.
Order of one step:

1. Reject the sample if any input is non-finite, a port pressure lies outside
   ``[p_work_valid_min_abs_pa, p_work_valid_max_abs_pa]`` or time runs backwards: hold the last
   good state, count it, and report ``degraded`` after ``degraded_after_samples`` in a row.
2. Optional first-order low-pass of the port pressures; the mode logic (:mod:`.modes`).
3. Spool of the valve from ``u_valve`` and the valve's line flows (:mod:`.valve`, Eqs. 1-3, 16);
   a second, nominal spool from ``u_operator`` drives ``x_ideal`` (Eqs. 35-36).
4. Position from the chamber whose pressure comes from its work port (:mod:`.position`,
   Eqs. 32-34): the fed chamber in motion (taken as sealed at the start of a motion until its
   one-way valve opens), the open side at a stop; frozen at REST. Put on an end of the stroke
   when the ports show the boom stalled on it: fed port at the relief, return port at tank
   (:meth:`Estimator._end_stop`).
5. Chamber pressures (:mod:`.chamber`): work-port side algebraic (Eqs. 20, 22, 25-27), the
   other side by the implicit build-up step (Eqs. 21, 23, 24) with the new position.
6. ``x_error = x_ideal - x_hat`` (Eq. 37), high-passed, differentiated, normalised
   (:mod:`.oscillation`).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass

from boomstab_estimator.core.chamber import (
    BumplessSource,
    ChamberSource,
    ValveBlock,
    build_up_step,
    chamber_sources,
)
from boomstab_estimator.core.load import LoadEstimator
from boomstab_estimator.core.modes import EstimatorMode, ModeTracker, ModeTrackerSettings
from boomstab_estimator.core.oscillation import ErrorFilter, ideal_velocity, normalise
from boomstab_estimator.core.params import EstimatorParams
from boomstab_estimator.core.position import (
    chamber_volumes,
    clamp_to_stroke,
    position_increment,
)
from boomstab_estimator.core.valve import (
    SpoolModel,
    line_flows,
    meter_out_gain,
    supply_pressure,
)

__all__ = ['Estimate', 'Estimator', 'EstimatorMode']

_LOG = logging.getLogger(__name__)

# s, longest hold of the position whose increment is deferred to the reopening: a valve block
# that flickers shut for a few samples (transducer noise at the margin) must not bias the
# position, while over a real closure the port's change is the spool's leakage, not motion
# (reasoning: 50 samples at 1 kHz, far beyond noise flicker, far below a stop's seconds).
HOLD_DEFER_MAX_S = 0.05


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


@dataclass(frozen=True, kw_only=True)
class _Constants:
    """Numbers derived once from the parameters, each the expression the step would evaluate.

    A dataclass: the closed-loop linearisation (lab/poles.py) does not take it for state.
    """

    relief_abs_pa: float  # Pa abs, P_atm + relief setting
    meter_out_gain: float  # m^3/s/sqrt(Pa), valve.meter_out_gain
    pilot_rod_rad_s: float  # rad/s, rod-side CBV pilot orifice's lag
    pilot_piston_rad_s: float  # rad/s, piston-side CBV pilot orifice's lag
    r_fed_piston: float  # Pa s/m^3, R1 + R_trans(e) (Eq. 20)
    r_fed_rod: float  # Pa s/m^3, R2 + R_trans(r) (Eq. 22)
    stall_pa: float  # Pa abs, fed port at the relief (end-stop recognition)
    drained_pa: float  # Pa abs, return port at tank (end-stop recognition)

    @classmethod
    def of(cls, p: EstimatorParams) -> _Constants:
        relief_abs = p.atmospheric_pressure_abs_pa + p.relief_setting_pa
        return cls(
            relief_abs_pa=relief_abs,
            meter_out_gain=meter_out_gain(valve_max_flow_m3s=p.valve_max_flow_m3s,
                                          compensator_dp_pa=p.compensator_dp_pa,
                                          meter_out_gain_ratio=p.meter_out_gain_ratio),
            pilot_rod_rad_s=_rate(p.cbv_rod_pilot_time_constant_s),
            pilot_piston_rad_s=_rate(p.cbv_pilot_time_constant_s),
            r_fed_piston=p.r1_pa_s_m3 + p.r_trans_extend_pa_s_m3,
            r_fed_rod=p.r2_pa_s_m3 + p.r_trans_retract_pa_s_m3,
            stall_pa=relief_abs - p.end_stop_margin_pa,
            drained_pa=p.tank_pressure_abs_pa + p.end_stop_return_max_pa)


def _rate(time_constant_s: float) -> float:
    """Cut-off (rad/s) of a first-order lag; 0 (no filter) for a zero time constant."""
    return 1.0 / time_constant_s if time_constant_s > 0.0 else 0.0


def _low_pass(value: float, target: float, cutoff_rad_s: float, dt: float) -> float:
    if cutoff_rad_s <= 0.0:
        return target
    return target + (value - target) * math.exp(-cutoff_rad_s * dt)


class Estimator:
    """Section 4 estimator; see the module docstring for one step."""

    def __init__(self, params: EstimatorParams) -> None:
        self.params = params
        p = params
        self._modes = ModeTracker(ModeTrackerSettings(
            command_deadband=p.command_deadband,
            valve_deadband=p.valve_deadband,
            rest_settle_time_s=p.rest_settle_time_s,
            rest_steady_band_pa=p.rest_steady_band_pa,
            rest_fast_filter_rad_s=p.rest_fast_filter_rad_s,
            rest_slow_filter_rad_s=p.rest_slow_filter_rad_s))
        spool = {'wn_rad_s': p.spool_wn_rad_s, 'zeta': p.spool_zeta,
                 'full_stroke_time_s': p.spool_full_stroke_time_s}
        self._spool = SpoolModel(**spool)
        self._spool_ideal = SpoolModel(**spool)
        self._filter = ErrorFilter(highpass_cutoff_rad_s=p.highpass_cutoff_rad_s,
                                   highpass_order=p.highpass_order,
                                   derivative_cutoff_rad_s=p.derivative_cutoff_rad_s)
        self._block_piston = ValveBlock(
            check_flow_gain=p.check_flow_gain, cbv_flow_gain=p.cbv_flow_gain,
            cbv_crack_pa=p.cbv_piston_crack_pa, cbv_span_pa=p.cbv_piston_span_pa,
            pilot_ratio=p.cbv_pilot_ratio, line_resistance=p.r_trans_extend_pa_s_m3,
            atmospheric_pa=p.atmospheric_pressure_abs_pa, opening_exponent=p.cbv_opening_exponent,
            port_referenced=p.cbv_port_referenced)
        self._block_rod = ValveBlock(
            check_flow_gain=p.check_flow_gain, cbv_flow_gain=p.cbv_flow_gain,
            cbv_crack_pa=p.cbv_rod_crack_pa, cbv_span_pa=p.cbv_rod_span_pa,
            pilot_ratio=p.cbv_pilot_ratio, line_resistance=p.r_trans_retract_pa_s_m3,
            atmospheric_pa=p.atmospheric_pressure_abs_pa, opening_exponent=p.cbv_opening_exponent,
            port_referenced=p.cbv_port_referenced)
        self._load = LoadEstimator(piston_area_m2=p.piston_area_m2,
                                   rod_side_area_m2=p.rod_side_area_m2,
                                   atmospheric_pa=p.atmospheric_pressure_abs_pa,
                                   average_time_s=p.load_average_time_s)
        self._blend_piston = BumplessSource(p.switch_blend_time_s)
        self._blend_rod = BumplessSource(p.switch_blend_time_s)
        self._retraction_sources = (ChamberSource(p.stop_after_retraction_piston_source),
                                    ChamberSource(p.stop_after_retraction_rod_source))
        self._extension_rod_source = ChamberSource(p.stop_after_extension_rod_source)
        self._k = _Constants.of(p)
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget everything: the next accepted sample initialises the estimator again."""
        p = self.params
        self._initialised = False
        self._t = 0.0
        self._modes.reset()
        self._spool.reset()
        self._spool_ideal.reset()
        self._filter.reset()
        self._blend_piston.reset()
        self._blend_rod.reset()
        self._p_work_extend = p.atmospheric_pressure_abs_pa
        self._p_work_retract = p.atmospheric_pressure_abs_pa
        self._pilot_piston = p.atmospheric_pressure_abs_pa  # P_wr at the piston-side CBV pilot
        self._pilot_rod = p.atmospheric_pressure_abs_pa  # P_we at the rod-side CBV pilot
        self._q_extend = 0.0
        self._q_retract = 0.0
        self._v_ideal = 0.0
        self._fed_piston = p.atmospheric_pressure_abs_pa
        self._fed_rod = p.atmospheric_pressure_abs_pa
        self._p_piston = p.initial_p_chamber_piston_abs_pa
        self._p_rod = p.initial_p_chamber_rod_abs_pa
        self._sources = (ChamberSource.BUILD_UP, ChamberSource.BUILD_UP)
        self._load.reset(self._p_piston, self._p_rod)
        self._x_hat = p.initial_position_m
        self._x_ideal = p.initial_position_m
        self._v_hat = 0.0
        # end-stop re-referencing: stall direction (+1 extend, -1 retract, 0 none), its start,
        # and the sum of the corrections (kept out of x_error)
        self._stall_direction = 0
        self._stall_start = 0.0
        self._stall_confirmed = False
        self._x_shift = 0.0
        self.end_stops_recognised = 0
        self._gate_mode: EstimatorMode | None = None
        # (mode, fed P1, fed P2, P_we, P_wr, valve volume extend, retract) where the position
        # was last updated, while its chamber's valve block holds (see update)
        self._hold: tuple[EstimatorMode, float, float, float, float, float, float] | None = None
        self._hold_start = 0.0
        self._gate_start = 0.0
        self._gate_open = False
        self._rejected = 0
        self._consecutive_bad = 0
        self._last: Estimate | None = None

    @property
    def mode(self) -> EstimatorMode:
        """Current mode."""
        return self._modes.mode

    # ------------------------------------------------------------------ input checks
    def _sample_ok(self, t: float, p_work_extend: float, p_work_retract: float,
                   u_operator: float, u_valve: float) -> str | None:
        for v in (t, p_work_extend, p_work_retract, u_operator, u_valve):
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                return 'non-finite input'
        low, high = self.params.p_work_valid_min_abs_pa, self.params.p_work_valid_max_abs_pa
        if not (low <= p_work_extend <= high and low <= p_work_retract <= high):
            return 'work-port pressure out of range'
        if self._initialised and t < self._t:
            return 'time ran backwards'
        return None

    def _reject(self, t: float, reason: str) -> Estimate:
        self._rejected += 1
        self._consecutive_bad += 1
        degraded = self._consecutive_bad >= self.params.degraded_after_samples
        if self._consecutive_bad == self.params.degraded_after_samples:
            _LOG.warning('estimator degraded: %d consecutive rejected samples (%s)',
                         self._consecutive_bad, reason)
        t_out = t if isinstance(t, (int, float)) and math.isfinite(t) else self._t
        base = self._last if self._last is not None else self._held_estimate()
        return dataclasses.replace(base, t=float(t_out), degraded=degraded,
                                   rejected_samples=self._rejected)

    def _held_estimate(self) -> Estimate:
        return Estimate(
            t=self._t, mode=self._modes.mode, p_chamber_piston=self._p_piston,
            p_chamber_rod=self._p_rod, x_hat=self._x_hat, v_hat=self._v_hat,
            x_ideal=self._x_ideal, x_error=0.0, dx_error=0.0, x_error_norm=0.0,
            dx_error_norm=0.0, degraded=False, rejected_samples=self._rejected)

    def _initialise(self, t: float, p_work_extend: float, p_work_retract: float) -> None:
        p = self.params
        self._t = t
        self._p_work_extend = p_work_extend
        self._p_work_retract = p_work_retract
        self._fed_piston = p_work_extend
        self._fed_rod = p_work_retract
        self._pilot_piston = p_work_retract
        self._pilot_rod = p_work_extend
        if p.initial_pressure_source == 'parameter':
            # Counterbalance valves hold both chambers; a higher port pressure opens a check.
            self._p_piston = max(p.initial_p_chamber_piston_abs_pa, p_work_extend)
            self._p_rod = max(p.initial_p_chamber_rod_abs_pa, p_work_retract)
        else:
            self._p_piston = p_work_extend
            self._p_rod = p_work_retract
        self._load.reset(self._p_piston, self._p_rod)
        self._initialised = True

    # ------------------------------------------------------------------ one step
    def update(self, t: float, p_work_extend: float, p_work_retract: float,
               u_operator: float, u_valve: float) -> Estimate:
        """Process one sample.

        Args:
            t: Sample time (s).
            p_work_extend: Measured P_we (Pa abs).
            p_work_retract: Measured P_wr (Pa abs).
            u_operator: Operator command U_cmd, fraction of full scale (clipped to [-1, 1]).
            u_valve: Valve command actually sent, fraction (clipped to [-1, 1]).

        Returns:
            The estimate at ``t``; on a rejected sample the last good one, re-stamped.
        """
        reason = self._sample_ok(t, p_work_extend, p_work_retract, u_operator, u_valve)
        if reason is not None:
            return self._reject(t, reason)
        self._consecutive_bad = 0
        p = self.params
        t = float(t)
        u_operator = min(max(float(u_operator), -1.0), 1.0)
        u_valve = min(max(float(u_valve), -1.0), 1.0)
        if not self._initialised:
            self._initialise(t, float(p_work_extend), float(p_work_retract))
        dt = t - self._t

        p_we = _low_pass(self._p_work_extend, float(p_work_extend), p.pressure_filter_rad_s, dt)
        p_wr = _low_pass(self._p_work_retract, float(p_work_retract), p.pressure_filter_rad_s,
                         dt)
        # Valve flows (Eqs. 1-3, 16), trapezoidal over the step.
        spool = self._spool.step(u_valve, dt)
        mode = self._modes.update(t, u_operator, p_we, p_wr, dt, valve_opening=spool)
        sources = chamber_sources(
            mode, self._modes.stop_mode_equations(),
            stop_after_retraction_piston=self._retraction_sources[0],
            stop_after_retraction_rod=self._retraction_sources[1],
            stop_after_extension_rod=self._extension_rod_source)
        k = self._k
        p_supply = supply_pressure(
            relief_abs_pa=k.relief_abs_pa,
            relief_override_pa=p.relief_override_pa, pump_flow_m3s=p.pump_flow_m3s,
            valve_flow_m3s=p.valve_max_flow_m3s * abs(spool))
        q_extend, q_retract = line_flows(
            spool, p_we, p_wr, p.valve_max_flow_m3s, p.compensator_dp_pa, k.meter_out_gain,
            p.tank_pressure_abs_pa, p_supply, p.valve_centre_leakage_m3_s_pa)
        # Counterbalance pilots: each sees the other work port behind its damping orifice.
        pilot_rod = _low_pass(self._pilot_rod, p_we, k.pilot_rod_rad_s, dt)
        pilot_piston = _low_pass(self._pilot_piston, p_wr, k.pilot_piston_rad_s, dt)
        sources = self._resolve_valve_blocks(sources, p_we=p_we, p_wr=p_wr,
                                             pilot_piston=pilot_piston, pilot_rod=pilot_rod)
        volume_extend = 0.5 * (self._q_extend + q_extend) * dt
        volume_retract = 0.5 * (self._q_retract + q_retract) * dt

        # Ideal position (Eqs. 35-36).
        ideal_command = p.operator_to_valve_gain * u_operator
        if p.x_ideal_through_spool:
            ideal_command = self._spool_ideal.step(ideal_command, dt)
        v_ideal = ideal_velocity(ideal_command, valve_max_flow_m3s=p.valve_max_flow_m3s,
                                 piston_area_m2=p.piston_area_m2,
                                 rod_side_area_m2=p.rod_side_area_m2)
        x_ideal = clamp_to_stroke(self._x_ideal + 0.5 * (self._v_ideal + v_ideal) * dt, p)

        # Work-port-side chamber pressures (Eqs. 20, 22; with no flow Eqs. 25-27).
        # fed_chamber_pressure with the resistances' sums taken once
        fed_piston = p_we - k.r_fed_piston * q_extend
        fed_rod = p_wr - k.r_fed_rod * q_retract

        # Position from the chamber that reads its port (Eqs. 32-34).
        x_old = self._x_hat
        sources, check_closed = self._gate_fed_side(t, mode, sources, fed_piston, fed_rod)
        if mode == EstimatorMode.REST or dt <= 0.0:
            x_new = x_old
        else:
            # Reference of the increment: the previous sample, or where the position was last
            # updated if it has been held since (so the port noise still telescopes).
            ref = (self._hold if self._hold is not None and self._hold[0] == mode
                   and t - self._hold_start <= HOLD_DEFER_MAX_S else None)
            base = ((mode, self._fed_piston, self._fed_rod, self._p_work_extend,
                     self._p_work_retract, 0.0, 0.0) if ref is None else ref)
            if check_closed:  # the fed chamber is sealed: only the hose takes up volume
                use_piston = mode == EstimatorMode.EXTENSION
                dp_piston = dp_rod = 0.0
            else:
                use_piston = sources[0] == ChamberSource.WORK_PORT and (
                    sources[1] != ChamberSource.WORK_PORT or spool >= 0.0)
                dp_piston = fed_piston - base[1]
                dp_rod = fed_rod - base[2]
            if (not check_closed and abs(spool) <= p.valve_deadband
                    and not self._position_side_connected(
                        use_piston, sources, p_we=p_we, p_wr=p_wr, pilot_piston=pilot_piston,
                        pilot_rod=pilot_rod)):
                # Its valve block is shut: the boom is held, the port says nothing. The
                # increment is deferred to the next sample with the block open in this stop.
                if ref is None:
                    self._hold_start = t
                self._hold = (*base[:5], base[5] + volume_extend, base[6] + volume_retract)
                dx = 0.0
            elif use_piston:
                self._hold = None
                dx = position_increment(
                    x_old, side='piston', valve_volume_m3=volume_extend + base[5],
                    dp_chamber=dp_piston, dp_work=p_we - base[3], params=p)
            else:
                self._hold = None
                dx = position_increment(
                    x_old, side='rod', valve_volume_m3=volume_retract + base[6],
                    dp_chamber=dp_rod, dp_work=p_wr - base[4], params=p)
            x_new = clamp_to_stroke(x_old + dx, p)
        x_flow = x_new
        x_new = self._end_stop(t, mode, spool, p_we=p_we, p_wr=p_wr, x=x_new)
        # The chambers move with the flow, not with a re-referencing.
        velocity = (x_flow - x_old) / dt if dt > 0.0 else 0.0
        v_hat = _low_pass(self._v_hat, velocity, p.velocity_filter_rad_s, dt)

        # Chamber pressures (Eqs. 20-27).
        v1, v2 = chamber_volumes(x_new, p)
        p_piston = self._chamber(
            t, dt, sources[0], self._sources[0], self._p_piston, fed_piston,
            self._blend_piston, v1, p.bulk_modulus_piston_pa, -p.piston_area_m2 * velocity,
            self._block_piston, p_we, pilot_piston)
        p_rod = self._chamber(
            t, dt, sources[1], self._sources[1], self._p_rod, fed_rod, self._blend_rod, v2,
            p.bulk_modulus_rod_pa, p.rod_side_area_m2 * velocity, self._block_rod, p_wr,
            pilot_rod)

        p_piston, p_rod = self._static_balance(mode, sources, dt, p_piston, p_rod)

        # Oscillation (Eq. 37), high-pass, derivative, normalisation.
        # A re-referencing at an end stop is no motion of the boom: x_error does not see it.
        x_error, dx_error = self._filter.step(x_ideal - x_new + self._x_shift, dt)

        self._t = t
        self._p_work_extend, self._p_work_retract = p_we, p_wr
        self._pilot_piston, self._pilot_rod = pilot_piston, pilot_rod
        self._q_extend, self._q_retract = q_extend, q_retract
        self._v_ideal = v_ideal
        self._fed_piston, self._fed_rod = fed_piston, fed_rod
        self._p_piston, self._p_rod = p_piston, p_rod
        self._sources = sources
        self._x_hat, self._x_ideal, self._v_hat = x_new, x_ideal, v_hat
        self._last = Estimate(
            t=t, mode=mode, p_chamber_piston=p_piston, p_chamber_rod=p_rod, x_hat=x_new,
            v_hat=v_hat, x_ideal=x_ideal, x_error=x_error, dx_error=dx_error,
            x_error_norm=normalise(x_error, p.x_error_min_m, p.x_error_max_m),
            dx_error_norm=normalise(dx_error, p.dx_error_min_m_s, p.dx_error_max_m_s),
            degraded=False, rejected_samples=self._rejected)
        return self._last

    def _end_stop(self, t: float, mode: EstimatorMode, spool: float, *, p_we: float,
                  p_wr: float, x: float) -> float:
        """``x`` re-referenced to the end of the stroke when the ports show the boom on it.

        With the spool open one way and the boom on that end stop nothing flows: the pump's
        whole flow crosses the relief, so the fed work port sits at the relief pressure, and
        the return port falls to tank. In motion the return port carries the meter-out drop
        (17-22 bar on the shipped plant); at the start of a retraction the fed port also
        reaches the relief while the piston-side counterbalance valve opens, but the return
        port leaves tank within tens of milliseconds. Both held for
        ``end_stop_confirm_time_s``, with ``x_hat`` within ``end_stop_window_m`` of that end
        (a stall elsewhere, e.g. a blocked boom, is not taken for the stop), put ``x_hat`` on
        the end for as long as the stall lasts: every visit to an end stop bounds the flow
        integral's drift.
        """
        p = self.params
        if not p.end_stop_recognition or mode == EstimatorMode.REST:
            self._stall_direction = 0
            return x
        stall, drained = self._k.stall_pa, self._k.drained_pa
        if spool > p.valve_deadband and p_we >= stall and p_wr <= drained:
            direction, end = 1, p.stroke_m
        elif spool < -p.valve_deadband and p_wr >= stall and p_we <= drained:
            direction, end = -1, 0.0
        else:
            self._stall_direction = 0
            return x
        if direction != self._stall_direction:
            self._stall_direction, self._stall_start = direction, t
            self._stall_confirmed = False
        if t - self._stall_start < p.end_stop_confirm_time_s:
            return x
        if not self._stall_confirmed:
            if abs(end - x) > p.end_stop_window_m:
                return x
            self._stall_confirmed = True
            self.end_stops_recognised += 1
            _LOG.debug('end stop recognised at t=%.3f s: x_hat %.4f m -> %.4f m', t, x, end)
        self._x_shift += end - x
        return end

    def _resolve_valve_blocks(self, sources: tuple[ChamberSource, ChamberSource], *,
                              p_we: float, p_wr: float, pilot_piston: float,
                              pilot_rod: float) -> tuple[ChamberSource, ChamberSource]:
        """``valve_block`` sources: the port while the block is open, else held (built up)."""
        margin = self.params.check_open_margin_pa
        piston, rod = sources
        if piston == ChamberSource.VALVE_BLOCK:
            is_open = (p_we > self._p_piston + margin
                       or self._block_piston.cbv_open(self._p_piston, pilot_piston, p_we))
            piston = ChamberSource.WORK_PORT if is_open else ChamberSource.BUILD_UP
        if rod == ChamberSource.VALVE_BLOCK:
            is_open = (p_wr > self._p_rod + margin
                       or self._block_rod.cbv_open(self._p_rod, pilot_rod, p_wr))
            rod = ChamberSource.WORK_PORT if is_open else ChamberSource.BUILD_UP
        return piston, rod

    def _position_side_connected(self, use_piston: bool,
                                 sources: tuple[ChamberSource, ChamberSource], *, p_we: float,
                                 p_wr: float, pilot_piston: float, pilot_rod: float) -> bool:
        """Whether the chamber carrying the position equation is open to its port.

        A chamber read from its port is (Eqs. 20, 22, 25-27). One that is built up (a stop
        whose counterbalance valve may close, e.g. once a centre-leaking spool has vented its
        pilot) is open while its one-way valve would pass (port above chamber) or its
        counterbalance valve is piloted open; otherwise the port's pressure says nothing about
        the boom and the position holds. (Not asked while the spool is still open: what the
        valve delivers into the line goes on into the chamber.)
        """
        side = 0 if use_piston else 1
        if sources[side] == ChamberSource.WORK_PORT:
            return True
        margin = self.params.check_open_margin_pa
        if use_piston:
            return p_we > self._p_piston + margin or self._block_piston.cbv_open(
                self._p_piston, pilot_piston, p_we)
        return p_wr > self._p_rod + margin or self._block_rod.cbv_open(self._p_rod, pilot_rod,
                                                                        p_wr)

    def _gate_fed_side(self, t: float, mode: EstimatorMode,
                       sources: tuple[ChamberSource, ChamberSource], fed_piston: float,
                       fed_rod: float) -> tuple[tuple[ChamberSource, ChamberSource], bool]:
        """Keep the fed chamber sealed until its one-way valve opens at the start of a motion.

        At the start of an extension the valve first fills the hose: P_we rises from the line's
        pressure, and until ``P_we - (R1 + R_trans) Q`` reaches the chamber's estimate the
        one-way valve is shut and the chamber is sealed (build-up); the position equation then
        counts the chamber's pressure as constant, so the valve flow goes into the hose's
        compression and whatever is left (if the sealed estimate was too high) into motion.
        Once the port reaches the chamber (or after ``check_open_timeout_s``) the chamber
        follows its port for the rest of the motion. Retraction likewise on the rod side.
        Returns the sources and whether the one-way valve is taken as shut.
        """
        if mode not in (EstimatorMode.EXTENSION, EstimatorMode.RETRACTION):
            self._gate_mode = None
            return sources, False
        if mode != self._gate_mode:
            self._gate_mode = mode
            self._gate_start = t
            self._gate_open = False
        if not self._gate_open:
            if mode == EstimatorMode.EXTENSION:
                reached = fed_piston >= self._p_piston
            else:
                reached = fed_rod >= self._p_rod
            timed_out = t - self._gate_start >= self.params.check_open_timeout_s
            self._gate_open = reached or timed_out
        if self._gate_open:
            return sources, False
        return (ChamberSource.BUILD_UP, ChamberSource.BUILD_UP), True

    def _static_balance(self, mode: EstimatorMode, sources: tuple[ChamberSource, ChamberSource],
                        dt: float, p_piston: float, p_rod: float) -> tuple[float, float]:
        """Learn the load in motion; pull a sealed chamber to the force balance at a stop."""
        p = self.params
        if mode in (EstimatorMode.EXTENSION, EstimatorMode.RETRACTION):
            self._load.update(p_piston, p_rod, dt)
            return p_piston, p_rod
        if p.static_correction_time_s <= 0.0 or dt <= 0.0 or self._modes.last_motion is None:
            return p_piston, p_rod
        weight = 1.0 - math.exp(-dt / p.static_correction_time_s)
        floor = p.chamber_pressure_floor_abs_pa
        if sources[0] == ChamberSource.BUILD_UP and sources[1] in (ChamberSource.WORK_PORT,
                                                                   ChamberSource.BUILD_UP):
            # Piston side sealed: it carries the load against the rod side (read from its port,
            # or itself sealed once the valve blocks closed after the stop).
            target = self._load.static_pressure(side='piston', p_other=p_rod)
            p_piston = max(p_piston + weight * (target - p_piston), floor)
        elif sources == (ChamberSource.WORK_PORT, ChamberSource.BUILD_UP):
            target = self._load.static_pressure(side='rod', p_other=p_piston)
            p_rod = max(p_rod + weight * (target - p_rod), floor)
        return p_piston, p_rod

    def _chamber(self, t: float, dt: float, source: ChamberSource,  # noqa: PLR0917
                 previous_source: ChamberSource, previous: float, fed: float,
                 blend: BumplessSource, volume: float, bulk: float, motion_inflow: float,
                 block: ValveBlock, p_work: float, p_pilot: float, /) -> float:
        """One chamber's pressure: from its port (blended after a switch) or built up."""
        floor = self.params.chamber_pressure_floor_abs_pa
        if source is ChamberSource.WORK_PORT:
            if previous_source is not ChamberSource.WORK_PORT:
                blend.switch(t, previous, fed)
            return max(blend.output(t, fed), floor)
        blend.reset()
        return build_up_step(previous, dt, volume_m3=volume, bulk_modulus_pa=bulk,
                             motion_inflow_m3s=motion_inflow, block=block, p_work=p_work,
                             p_pilot=p_pilot, p_floor=floor)
