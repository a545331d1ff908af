"""Estimator parameters: the frozen dataclass and its loader.

Every field is SI; pressures ending in ``_abs_pa`` are absolute, pressure *settings*
(cracking, span, bands) are differences and end in ``_pa``. These are the estimator's OWN
constants: on a real machine they come from the datasheets and from identification on the rig,
never from a plant model. The shipped values (with unit and source beside each) live in
``boomstab_estimator/config/estimator_node.yaml``; the defaults here are the same numbers so a
parameter file may override only a few.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from boomstab_middleware.paramfile import (
    dataclass_from_parameters,
    load_ros_parameters,
    shipped_config_path,
)

__all__ = [
    'NODE_NAME',
    'EstimatorParams',
    'default_estimator_param_path',
    'load_estimator_params',
]

NODE_NAME = 'estimator_node'

_CHAMBER_SOURCES = ('work_port', 'build_up', 'valve_block')
_INITIAL_SOURCES = ('work_port', 'parameter')
_IDEAL_COMMAND_SOURCES = ('operator', 'valve')


@dataclass(frozen=True, kw_only=True)
class EstimatorParams:
    """Constants of Section 4 of the seed (Eqs. 16-37) plus the filters and safety limits."""

    # --- cylinder geometry (seed Table 2, Eqs. 30-31)
    bore_diameter_m: float = 0.050  # m, D1, seed Table 2
    rod_diameter_m: float = 0.025  # m, D2, seed Table 2
    stroke_m: float = 0.325  # m, seed Table 2
    piston_dead_volume_m3: float = 0.000225618  # m^3, V1min of Eq. 30 (identification)
    rod_dead_volume_m3: float = 0.000499579  # m^3, V2 at full extension, V2max = this + A2*stroke
    line_volume_extend_m3: float = 0.000346896  # m^3, valve-to-CBV hose on the P_we side
    line_volume_retract_m3: float = 0.000346896  # m^3, valve-to-CBV hose on the P_wr side
    bulk_modulus_piston_pa: float = 1.25638e+09  # Pa, beta_1 (effective, identification)
    bulk_modulus_rod_pa: float = 9.98039e+08  # Pa, beta_2 (effective, identification)
    bulk_modulus_line_pa: float = 6.61554e+08  # Pa, hoses (effective, identification)
    atmospheric_pressure_abs_pa: float = 101325.0  # Pa absolute, standard atmosphere
    chamber_pressure_floor_abs_pa: float = 2e4  # Pa absolute, cavitation floor (reasoning)
    # --- proportional valve: load-independent flow (Eqs. 1-3, 16)
    valve_max_flow_m3s: float = 0.000201414  # m^3/s, Q_max at 100 % command (identification)
    spool_wn_rad_s: float = 174.15  # rad/s, Eq. 3 natural frequency (datasheet); 0 = no lag
    spool_zeta: float = 0.7  # Eq. 3 damping ratio (datasheet)
    spool_full_stroke_time_s: float = 0.0119315  # s, slew limit 0 -> 100 % (datasheet); 0 = none
    compensator_dp_pa: float = 10e5  # Pa, P_PC of Eq. 1, sets the meter-out gain (datasheet)
    meter_out_gain_ratio: float = 1.0  # meter-out / meter-in flow gain (datasheet)
    tank_pressure_abs_pa: float = 101325.0  # Pa abs, vented reservoir (reasoning)
    pump_flow_m3s: float = 4.5e-4  # m^3/s, 27 l/min fixed pump, seed Table 2
    relief_setting_pa: float = 150e5  # Pa gauge, main relief 150 bar, seed Table 2
    relief_override_pa: float = 5e5  # Pa, relief fully open this far above its setting
    valve_centre_leakage_m3_s_pa: float = 4.3e-14  # m^3/(s Pa), each work port to tank through
    # the spool's overlapped lands (datasheet); 0 = leak-tight
    x_ideal_through_spool: bool = True  # x_ideal (Eq. 35) sees the nominal spool response
    operator_to_valve_gain: float = 1.0  # valve fraction per operator fraction (headroom)
    x_ideal_command_source: str = 'operator'  # command x_ideal integrates (Eqs. 35-36):
    # 'operator' (U_cmd of the operator times operator_to_valve_gain) or 'valve' (the valve
    # command sent, correction included: the seed's U_cmd, the control valve command signal)
    # --- one-way valves and lines (Eqs. 19-20, 22), linear resistances
    r1_pa_s_m3: float = 3.61707e+08  # Pa s/m^3, R1, one-way valve extension side (identification)
    r_trans_extend_pa_s_m3: float = 1.72956e+09  # Pa s/m^3, R_trans(e) (identification)
    r2_pa_s_m3: float = 3.61707e+08  # Pa s/m^3, R2, one-way valve retraction side (identification)
    r_trans_retract_pa_s_m3: float = 1.21127e+09  # Pa s/m^3, R_trans(r) (identification)
    # --- counterbalance valves for the return-side build-up (Eqs. 8-10, 14-15, 18)
    cbv_pilot_ratio: float = 3.0  # alpha, seed Table 2
    cbv_flow_gain: float = 3.18138e-07  # m^3/s/sqrt(Pa), K_CBV fully open (identification)
    check_flow_gain: float = 7.5e-07  # m^3/s/sqrt(Pa), one-way valve fully open (identification)
    cbv_piston_crack_pa: float = 2.03693e+07  # Pa, piston-side cracking P_crCBV (identification)
    cbv_piston_span_pa: float = 3.50996e+06  # Pa, P_OPCBV - P_crCBV, piston side (identification)
    cbv_rod_crack_pa: float = 3.63932e+06  # Pa, rod-side cracking (identification)
    cbv_rod_span_pa: float = 4.63049e+06  # Pa, rod side full-open minus cracking (identification)
    cbv_opening_exponent: float = 1.30209  # metering area ~ opening**n; 1 = Eq. 10 (datasheet)
    cbv_pilot_time_constant_s: float = 1.43855  # s, piston-side CBV pilot lag (damping orifice)
    cbv_rod_pilot_time_constant_s: float = 0.914987  # s, rod-side CBV pilot lag (damping orifice)
    cbv_port_referenced: bool = False  # valve-side port pressure adds to the setting (datasheet)
    # --- which chamber comes from its work port in the stop modes (Eqs. 25-27)
    stop_after_retraction_piston_source: str = 'valve_block'  # Eq. 24 form; 'work_port' = Eq. 26
    stop_after_retraction_rod_source: str = 'valve_block'  # Eq. 27: P2 = P_wr
    stop_after_extension_rod_source: str = 'valve_block'  # Eq. 25: P2 = P_wr; 'build_up' when
    # the rod-side CBV closes after the stop (a centre-leaking spool vents its pilot)
    check_open_margin_pa: float = 2e5  # Pa, port above a held chamber before its one-way valve
    # counts as open (valve_block sources; 3 sigma of a 0.25 %-of-250-bar transducer)
    switch_blend_time_s: float = 0.02  # s, bumpless hand-over between pressure sources
    check_open_timeout_s: float = 0.1  # s, longest wait for the fed one-way valve; 0 = no wait
    # --- modes (Section 4.1)
    command_deadband: float = 0.01  # fraction, |U_cmd| below this counts as 0 (reasoning)
    valve_deadband: float = 0.01  # fraction, |x_v| above this moves the boom (reasoning)
    rest_settle_time_s: float = 1.0  # s after a stop before rest may start (reasoning)
    rest_steady_band_pa: float = 0.5e5  # Pa, |fast - slow low-pass| of both ports (reasoning)
    rest_fast_filter_rad_s: float = 50.0  # rad/s, fast low-pass of the port pressures
    rest_slow_filter_rad_s: float = 5.0  # rad/s, slow low-pass of the port pressures
    # --- initial state (Section 4.2)
    initial_position_m: float = 0.01  # m, x_hat(0); seed Section 4.2 takes x = 0
    initial_pressure_source: str = 'parameter'  # 'work_port' or 'parameter'
    initial_p_chamber_piston_abs_pa: float = 3.31142e+06  # Pa abs, holding pressure at start
    initial_p_chamber_rod_abs_pa: float = 300000.0  # Pa abs, trapped rod-side pressure at start
    # --- static load balance in the stop modes (an addition to the seed, docs/estimator.md)
    load_average_time_s: float = 0.5  # s, averaging of (P1-Patm)A1-(P2-Patm)A2 in motion
    static_correction_time_s: float = 0.3  # s, pull of a sealed chamber to the balance; 0 = off
    # --- end stops (an addition to the seed, docs/estimator.md "Position drift")
    end_stop_recognition: bool = True  # re-reference x_hat on an end stop seen at the port
    end_stop_margin_pa: float = 10e5  # Pa, fed port this close to the relief setting = stall
    end_stop_return_max_pa: float = 2.5e5  # Pa, return port at most this above tank = no outflow
    end_stop_confirm_time_s: float = 0.15  # s, stall held before x_hat is re-referenced
    end_stop_window_m: float = 0.03  # m, largest |end - x_hat| that is re-referenced
    # --- work-port pressure input
    pressure_filter_rad_s: float = 0.0  # rad/s, first-order low-pass on P_we, P_wr; 0 = none
    velocity_filter_rad_s: float = 500.0  # rad/s, first-order low-pass on v_hat; 0 = none
    p_work_valid_min_abs_pa: float = 1325.0  # Pa abs, -1 bar gauge (issue 3)
    p_work_valid_max_abs_pa: float = 401.01325e5  # Pa abs, 400 bar gauge (issue 3)
    degraded_after_samples: int = 10  # consecutive rejected samples before 'degraded'
    # --- oscillation estimate (Section 4.3)
    highpass_cutoff_rad_s: float = 20.0  # rad/s, 2nd-order Butterworth high-pass on x_error
    highpass_order: int = 2  # 1 or 2
    derivative_cutoff_rad_s: float = 300.0  # rad/s, roll-off of the dx_error differentiator
    x_error_min_m: float = -0.00332797  # m, normalisation range (boomstab ranges)
    x_error_max_m: float = 0.00566754  # m, normalisation range (boomstab ranges)
    dx_error_min_m_s: float = -0.16631  # m/s, normalisation range (boomstab ranges)
    dx_error_max_m_s: float = 0.188939  # m/s, normalisation range (boomstab ranges)

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.type in ('float', float):
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ValueError(f'{field.name}: must be a number, got {value!r}')
                if not math.isfinite(value):
                    raise ValueError(f'{field.name}: must be finite, got {value!r}')
                if field.name in _SIGNED:
                    continue
                zero_ok = field.name in _MAY_BE_ZERO
                if value < 0 or (value == 0 and not zero_ok):
                    raise ValueError(f'{field.name}: must be {">= 0" if zero_ok else "> 0"}'
                                     f', got {value!r}')
        if self.rod_diameter_m >= self.bore_diameter_m:
            raise ValueError('rod_diameter_m: must be smaller than bore_diameter_m')
        if not 0.0 <= self.initial_position_m <= self.stroke_m:
            raise ValueError('initial_position_m: must lie within [0, stroke_m]')
        for name in ('x_ideal_through_spool', 'cbv_port_referenced', 'end_stop_recognition'):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f'{name}: must be true or false')
        for name in ('stop_after_retraction_piston_source', 'stop_after_retraction_rod_source',
                     'stop_after_extension_rod_source'):
            if getattr(self, name) not in _CHAMBER_SOURCES:
                raise ValueError(f'{name}: must be one of {_CHAMBER_SOURCES}')
        if self.cbv_opening_exponent < 1.0:
            raise ValueError('cbv_opening_exponent: must be >= 1 (area grows from cracking)')
        if self.x_ideal_command_source not in _IDEAL_COMMAND_SOURCES:
            raise ValueError(f'x_ideal_command_source: must be one of {_IDEAL_COMMAND_SOURCES}')
        if self.initial_pressure_source not in _INITIAL_SOURCES:
            raise ValueError(f'initial_pressure_source: must be one of {_INITIAL_SOURCES}')
        if self.command_deadband >= 1.0:
            raise ValueError('command_deadband: must be below 1')
        if self.valve_deadband >= 1.0:
            raise ValueError('valve_deadband: must be below 1')
        if self.rest_slow_filter_rad_s >= self.rest_fast_filter_rad_s:
            raise ValueError('rest_slow_filter_rad_s: must be below rest_fast_filter_rad_s')
        if self.end_stop_margin_pa >= self.relief_setting_pa:
            raise ValueError('end_stop_margin_pa: must be below relief_setting_pa')
        if self.end_stop_window_m >= 0.5 * self.stroke_m:
            raise ValueError('end_stop_window_m: must be below half the stroke')
        if self.p_work_valid_min_abs_pa >= self.p_work_valid_max_abs_pa:
            raise ValueError('p_work_valid_min_abs_pa: must be below p_work_valid_max_abs_pa')
        if self.chamber_pressure_floor_abs_pa >= self.atmospheric_pressure_abs_pa:
            raise ValueError('chamber_pressure_floor_abs_pa: must be below atmospheric')
        if not isinstance(self.degraded_after_samples, int) or self.degraded_after_samples < 1:
            raise ValueError('degraded_after_samples: must be an integer >= 1')
        if self.highpass_order not in (1, 2):
            raise ValueError('highpass_order: must be 1 or 2')
        if self.derivative_cutoff_rad_s <= self.highpass_cutoff_rad_s:
            raise ValueError('derivative_cutoff_rad_s: must exceed highpass_cutoff_rad_s')
        for low, high in (('x_error_min_m', 'x_error_max_m'),
                          ('dx_error_min_m_s', 'dx_error_max_m_s')):
            if not getattr(self, low) < 0.0:
                raise ValueError(f'{low}: must be < 0 (zero error maps to zero)')
            if not getattr(self, high) > 0.0:
                raise ValueError(f'{high}: must be > 0 (zero error maps to zero)')

    @cached_property
    def piston_area_m2(self) -> float:
        """A1, piston-side area (m^2), from D1 of Table 2."""
        return math.pi / 4.0 * self.bore_diameter_m**2

    @cached_property
    def rod_side_area_m2(self) -> float:
        """A2, annulus area (m^2), from D1 and D2 of Table 2."""
        return math.pi / 4.0 * (self.bore_diameter_m**2 - self.rod_diameter_m**2)

    @cached_property
    def rod_max_volume_m3(self) -> float:
        """V2,max of Eq. 31 (m^3): rod-side volume when fully retracted."""
        return self.rod_dead_volume_m3 + self.rod_side_area_m2 * self.stroke_m


_SIGNED = frozenset({'x_error_min_m', 'x_error_max_m', 'dx_error_min_m_s', 'dx_error_max_m_s'})
_MAY_BE_ZERO = frozenset({
    'spool_wn_rad_s', 'spool_full_stroke_time_s', 'line_volume_extend_m3',
    'line_volume_retract_m3', 'r1_pa_s_m3', 'r2_pa_s_m3', 'r_trans_extend_pa_s_m3',
    'r_trans_retract_pa_s_m3', 'switch_blend_time_s', 'command_deadband', 'valve_deadband',
    'rest_settle_time_s',
    'initial_position_m', 'pressure_filter_rad_s', 'rest_steady_band_pa',
    'velocity_filter_rad_s', 'meter_out_gain_ratio', 'static_correction_time_s',
    'relief_override_pa', 'check_open_timeout_s', 'valve_centre_leakage_m3_s_pa',
    'cbv_pilot_time_constant_s', 'check_open_margin_pa', 'cbv_rod_pilot_time_constant_s',
    'end_stop_confirm_time_s',
})


def default_estimator_param_path() -> Path:
    """The shipped ``boomstab_estimator/config/estimator_node.yaml`` (source tree or share)."""
    return shipped_config_path('boomstab_estimator', 'estimator_node.yaml',
                               source_package_dir=Path(__file__).resolve().parents[2])


def load_estimator_params(
    path: str | Path | None = None,
    *,
    overlays: tuple[str | Path, ...] = (),
    overrides: dict[str, Any] | None = None,
) -> EstimatorParams:
    """Load :class:`EstimatorParams` from a ROS parameter file (node ``estimator_node``).

    Args:
        path: Parameter file; the shipped one when None.
        overlays: Further parameter files applied in order on top (e.g. a ranges file written
            by ``boomstab ranges``); each may set only some keys.
        overrides: Flat ``name -> value`` applied last.

    Raises:
        ConfigError: Unreadable file, unknown key, wrong type or value out of range.
    """
    file_path = Path(path) if path is not None else default_estimator_param_path()
    params = dataclass_from_parameters(
        EstimatorParams, load_ros_parameters(file_path, NODE_NAME), path=file_path)
    for overlay in overlays:
        params = dataclass_from_parameters(
            EstimatorParams, load_ros_parameters(overlay, NODE_NAME), path=overlay, base=params)
    if overrides:
        params = dataclass_from_parameters(EstimatorParams, overrides, base=params)
    return params
