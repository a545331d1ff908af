"""Valve flow from the valve command: the load-independent flow of Eqs. 1-2 and 16.

With the pressure compensator holding the metering drop at ``P_PC`` (Eq. 1), the flow through
the proportional valve is ``Q = K_Q A_DCV(U) sqrt(2 P_PC / rho)`` (Eq. 2), i.e. proportional
to the spool opening: ``Q = Q_max * x_v`` with ``Q_max`` the flow at full opening (Eq. 16).
The spool follows the command through the second-order lag of Eq. 3 (``omega_n``, ``zeta``
from the datasheet) behind an optional slew-rate limit (full stroke in ``t_fs``), the way a
proportional valve with electrical position feedback responds to a large step.
"""

from __future__ import annotations

import math

__all__ = ['SpoolModel', 'line_flows', 'meter_out_gain', 'supply_pressure', 'valve_flows']

_MAX_WN_DT_PER_SUBSTEP = 0.2  # semi-implicit Euler sub-step size (accuracy ~1 % at 0.2)


class SpoolModel:
    """Spool position x_v (fraction of full opening) from a command in [-1, 1] (Eq. 3)."""

    def __init__(self, *, wn_rad_s: float, zeta: float, full_stroke_time_s: float) -> None:
        """Create the model.

        Args:
            wn_rad_s: Natural frequency of Eq. 3 (rad/s); 0 makes the spool follow at once.
            zeta: Damping ratio of Eq. 3.
            full_stroke_time_s: Time for a full-stroke (0 -> 1) slew (s); 0 disables the limit.
        """
        self._wn = wn_rad_s
        self._zeta = zeta
        self._rate = 1.0 / full_stroke_time_s if full_stroke_time_s > 0 else math.inf
        self.reset()

    def reset(self, opening: float = 0.0) -> None:
        """Put the spool at rest at ``opening``."""
        self.reference = opening
        self.position = opening
        self.velocity = 0.0

    def step(self, command: float, dt: float) -> float:
        """Advance by ``dt`` holding ``command``; returns the new spool position."""
        command = min(max(command, -1.0), 1.0)
        if self._wn <= 0.0 and math.isinf(self._rate):
            self.reference = self.position = command
            return command
        if dt <= 0.0:
            return self.position
        if self._wn <= 0.0:
            self.reference = self._slew(command, dt)
            self.position = self.reference
            self.velocity = 0.0
            return self.position
        substeps = max(1, math.ceil(self._wn * dt / _MAX_WN_DT_PER_SUBSTEP))
        h = dt / substeps
        wn2 = self._wn * self._wn
        damping = 2.0 * self._zeta * self._wn
        reference, velocity, position = self.reference, self.velocity, self.position
        # the slew limit of _slew, written out (one sub-step's largest change of the reference)
        max_change = self._rate * h
        limited = not math.isinf(self._rate)
        for _ in range(substeps):
            if limited:
                reference += min(max(command - reference, -max_change), max_change)
            else:
                reference = command
            velocity += h * (wn2 * (reference - position) - damping * velocity)
            position += h * velocity
        self.reference, self.velocity, self.position = reference, velocity, position
        return position

    def _slew(self, command: float, h: float) -> float:
        if math.isinf(self._rate):
            return command
        max_change = self._rate * h
        return self.reference + min(max(command - self.reference, -max_change), max_change)


def valve_flows(
    spool_position: float,
    *,
    p_work_extend: float,
    p_work_retract: float,
    valve_max_flow_m3s: float,
    compensator_dp_pa: float,
    meter_out_gain_ratio: float,
    tank_pressure_abs_pa: float,
    supply_pressure_abs_pa: float = math.inf,
    centre_leakage_m3_s_pa: float = 0.0,
) -> tuple[float, float]:
    """Net valve flows (m^3/s) INTO the extension and retraction lines (Eqs. 2, 16).

    The side the spool opens to the pump gets the load-independent ``Q_max * x_v``; the other
    side is opened to tank through the spool's meter-out edge, an orifice with the same gain
    scaled by ``meter_out_gain_ratio``: ``-K_out x_v sqrt(P_w - P_tank)``, where
    ``K_out = ratio * Q_max / sqrt(P_PC)`` (Eq. 2 at the compensator drop of Eq. 1).
    The compensator can hold the drop ``P_PC`` only while the supply allows: with the supply
    (pump line, at most the relief pressure) less than ``P_PC`` above the work port the meter-in
    flow falls to ``Q_max x_v sqrt((P_s - P_w) / P_PC)`` (Eq. 2 with the smaller drop).

    The spool's overlapped lands also leak each port to tank, ``G (P_w - P_tank)`` (laminar,
    ``centre_leakage_m3_s_pa`` from the datasheet): negligible while the valve meters, but at a
    stop it vents the lines and the counterbalance pilots.

    Returns:
        ``(Q_extend, Q_retract)``; positive means into the line.
    """
    k_out = meter_out_gain(valve_max_flow_m3s=valve_max_flow_m3s,
                           compensator_dp_pa=compensator_dp_pa,
                           meter_out_gain_ratio=meter_out_gain_ratio)
    return line_flows(spool_position, p_work_extend, p_work_retract, valve_max_flow_m3s,
                      compensator_dp_pa, k_out, tank_pressure_abs_pa, supply_pressure_abs_pa,
                      centre_leakage_m3_s_pa)


def meter_out_gain(*, valve_max_flow_m3s: float, compensator_dp_pa: float,
                   meter_out_gain_ratio: float) -> float:
    """``K_out = ratio * Q_max / sqrt(P_PC)`` of :func:`valve_flows` (m^3/s/sqrt(Pa))."""
    return meter_out_gain_ratio * valve_max_flow_m3s / math.sqrt(compensator_dp_pa)


def line_flows(  # noqa: PLR0917
        spool_position: float, p_work_extend: float, p_work_retract: float,
        valve_max_flow_m3s: float, compensator_dp_pa: float, k_out: float,
        tank_pressure_abs_pa: float, supply_pressure_abs_pa: float,
        centre_leakage_m3_s_pa: float) -> tuple[float, float]:
    """:func:`valve_flows` with the meter-out gain ``k_out`` given (:func:`meter_out_gain`).

    Positional, for the once-per-sample call of the estimator.
    """
    opening = min(max(spool_position, -1.0), 1.0)
    leak_extend = centre_leakage_m3_s_pa * (p_work_extend - tank_pressure_abs_pa)
    leak_retract = centre_leakage_m3_s_pa * (p_work_retract - tank_pressure_abs_pa)
    if opening >= 0.0:
        q_in = valve_max_flow_m3s * opening * _supply_factor(
            supply_pressure_abs_pa - p_work_extend, compensator_dp_pa)
        q_out = k_out * opening * math.sqrt(max(p_work_retract - tank_pressure_abs_pa, 0.0))
        return q_in - leak_extend, -q_out - leak_retract
    q_in = valve_max_flow_m3s * -opening * _supply_factor(
        supply_pressure_abs_pa - p_work_retract, compensator_dp_pa)
    q_out = k_out * -opening * math.sqrt(max(p_work_extend - tank_pressure_abs_pa, 0.0))
    return -q_out - leak_extend, q_in - leak_retract


def _supply_factor(available_dp: float, compensator_dp_pa: float) -> float:
    """``sqrt(min(dp, P_PC) / P_PC)``: 1 while the compensator holds its drop (Eq. 1)."""
    if available_dp >= compensator_dp_pa:
        return 1.0
    return math.sqrt(max(available_dp, 0.0) / compensator_dp_pa)


def supply_pressure(*, relief_abs_pa: float, relief_override_pa: float, pump_flow_m3s: float,
                    valve_flow_m3s: float) -> float:
    """Pump-line pressure (Pa abs) when the valve's demand leaves the rest over the relief.

    The fixed pump's surplus ``Q_pump - Q_valve`` crosses the relief, which opens fully
    ``relief_override_pa`` above its setting, so ``P_s = P_relief + override (1 - Q/Q_pump)``.
    """
    surplus = max(1.0 - valve_flow_m3s / pump_flow_m3s, 0.0)
    return relief_abs_pa + relief_override_pa * surplus
