"""Valve flow from the valve command: the load-independent flow of Eqs. 1-2 and 16.

With the pressure compensator holding the metering drop at ``P_PC`` (Eq. 1), the flow through
the proportional valve is ``Q = K_Q A_DCV(U) sqrt(2 P_PC / rho)`` (Eq. 2), i.e. proportional
to the spool opening: ``Q = Q_max * x_v`` with ``Q_max`` the flow at full opening (Eq. 16).
The spool follows the command through the second-order lag of Eq. 3 (``omega_n``, ``zeta``
from the datasheet) behind an optional slew-rate limit (full stroke in ``t_fs``), the way a
proportional valve with electrical position feedback responds to a large step.
The per-sample maths is the compiled kernel's (:mod:`.kernel`); this module is its Python face.
"""

from __future__ import annotations

import math

import numpy as np

from boomstab_estimator.core import kernel as kn

__all__ = ['SpoolModel', 'line_flows', 'meter_out_gain', 'supply_pressure', 'valve_flows']

line_flows = kn.line_flows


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
        self._state = np.zeros(3)  # reference, position, velocity
        self.reset()

    @property
    def reference(self) -> float:
        """Slew-limited reference (fraction)."""
        return float(self._state[0])

    @property
    def position(self) -> float:
        """Spool position x_v (fraction)."""
        return float(self._state[1])

    @property
    def velocity(self) -> float:
        """Spool velocity (1/s)."""
        return float(self._state[2])

    def reset(self, opening: float = 0.0) -> None:
        """Put the spool at rest at ``opening``."""
        self._state[:] = (opening, opening, 0.0)

    def step(self, command: float, dt: float) -> float:
        """Advance by ``dt`` holding ``command``; returns the new spool position."""
        return float(kn.spool_step(self._state, 0, command, dt, self._wn, self._zeta,
                                   self._rate))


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


def supply_pressure(*, relief_abs_pa: float, relief_override_pa: float, pump_flow_m3s: float,
                    valve_flow_m3s: float) -> float:
    """Pump-line pressure (Pa abs) when the valve's demand leaves the rest over the relief.

    The fixed pump's surplus ``Q_pump - Q_valve`` crosses the relief, which opens fully
    ``relief_override_pa`` above its setting, so ``P_s = P_relief + override (1 - Q/Q_pump)``.
    """
    return float(kn.supply_pressure(relief_abs_pa, relief_override_pa, pump_flow_m3s,
                                    valve_flow_m3s))
