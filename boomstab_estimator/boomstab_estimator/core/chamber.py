"""Chamber pressures from work-port pressures, Section 4.1 (Eqs. 19-27).

Two kinds of source, chosen per chamber by the mode (see :func:`chamber_sources`):

* ``work_port``: the chamber is hydraulically connected to its work port, so its pressure is the
  port pressure minus the drops of the one-way valve and the line at the valve flow,
  ``P1 = P_we - R1 Q1 - R_trans(e) Q1`` (Eq. 20) or ``P2 = P_wr - R2 Q2 - R_trans(r) Q2``
  (Eq. 22); with no valve flow this is ``P = P_w`` (Eqs. 25-27).
* ``build_up``: the pressure build-up integral, ``P = P(t0) + int beta/V (Q - dV/dt) dt``
  (Eqs. 21, 23, 24), started from the current estimate so switching to it never jumps. ``Q`` is
  the flow through the chamber's valve block into the chamber: the one-way valve in from the port
  and the counterbalance valve out to it (Eqs. 8-10, 14, 18), each in series with the line
  resistance. The opening of the counterbalance valve follows its pilot force balance
  ``(alpha P_pilot + P - P_cr) / (P_op - P_cr)`` (Eqs. 5, 10, 15). The step is implicit Euler
  (the valve block makes the integral stiff: its time constant is ~1 ms), solved for the new
  pressure by Brent's method on a bracket where the residual is monotonic.

A switch from one source to an algebraic one hands over without a jump: the difference between
the previous estimate and the new source decays with ``switch_blend_time_s``
(:class:`BumplessSource`).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass

from scipy.optimize import brentq

from boomstab_estimator.core.modes import EstimatorMode

__all__ = [
    'BumplessSource',
    'ChamberSource',
    'ValveBlock',
    'build_up_step',
    'cbv_opening',
    'chamber_sources',
    'fed_chamber_pressure',
    'link_flow',
    'link_flow_at',
    'series_flow',
]

_BUILD_UP_CEILING_PA = 1e9  # Pa abs, bracket top for the implicit step (far above any relief)
_BRENT_XTOL_PA = 1e-2  # Pa, absolute tolerance of the implicit step


class ChamberSource(enum.Enum):
    """Where a chamber's pressure estimate comes from."""

    WORK_PORT = 'work_port'
    BUILD_UP = 'build_up'
    # A stop-mode choice, resolved every sample: the port while the chamber's valve block is
    # open (counterbalance valve piloted open, or the port above the chamber), held (built up)
    # once it is shut.
    VALVE_BLOCK = 'valve_block'


def fed_chamber_pressure(p_work: float, q_in: float, r_one_way: float, r_line: float) -> float:
    """Pressure of the chamber the valve feeds (Eqs. 20, 22): port minus valve and line drops.

    Args:
        p_work: Work-port pressure P_we or P_wr (Pa abs).
        q_in: Valve flow into that line (m^3/s, >= 0 when feeding).
        r_one_way: R1 or R2, one-way valve resistance (Pa s/m^3).
        r_line: R_trans(e) or R_trans(r), line resistance (Pa s/m^3).
    """
    return p_work - (r_one_way + r_line) * q_in


def series_flow(dp: float, orifice_gain: float, resistance: float) -> float:
    """Flow (m^3/s) through an orifice ``Q = K sqrt(dp_o)`` in series with ``dp_r = R Q``.

    Solves ``R Q + (Q / K)^2 = dp`` for ``Q >= 0``; zero for ``dp <= 0`` (one direction only).
    """
    g = orifice_gain * orifice_gain
    if dp <= 0.0 or g <= 0.0:
        return 0.0
    rg = resistance * g
    return 2.0 * dp * g / (rg + math.sqrt(rg * rg + 4.0 * dp * g))


def cbv_opening(pilot_equivalent_pa: float, crack_pa: float, span_pa: float) -> float:
    """Counterbalance opening U_CBV in [0, 1] (Eqs. 6-8 and 10).

    Args:
        pilot_equivalent_pa: ``alpha (P_pilot - P_atm) + (P_chamber - P_atm)`` (Eq. 5), Pa.
        crack_pa: Cracking pressure P_crCBV (Pa).
        span_pa: ``P_OPCBV - P_crCBV`` (Pa).
    """
    return min(max((pilot_equivalent_pa - crack_pa) / span_pa, 0.0), 1.0)


@dataclass(frozen=True, kw_only=True)
class ValveBlock:
    """One side's one-way valve and counterbalance valve between port and chamber."""

    check_flow_gain: float  # m^3/s/sqrt(Pa), one-way valve fully open
    cbv_flow_gain: float  # m^3/s/sqrt(Pa), counterbalance valve fully open
    cbv_crack_pa: float  # Pa, cracking
    cbv_span_pa: float  # Pa, full open minus cracking
    pilot_ratio: float  # alpha of Eq. 5
    line_resistance: float  # Pa s/m^3, R_trans in series with either valve
    atmospheric_pa: float  # Pa abs, gauge reference of the pilot balance
    opening_exponent: float = 1.0  # metering area ~ opening**n (1: Eq. 10 as printed)
    port_referenced: bool = False  # the valve-side port acts on the poppet's back (cartridges
    # vented to port 1: its pressure adds to the setting); False = gauge pressures, Eq. 5

    def pilot_equivalent(self, p_chamber: float, p_pilot: float, p_work: float) -> float:
        """Opening pressure of the poppet (Eq. 5): ``alpha P_pilot + P_load``.

        Both above the reference: the atmosphere, or the valve-side port when
        ``port_referenced``.
        """
        reference = p_work if self.port_referenced else self.atmospheric_pa
        return self.pilot_ratio * (p_pilot - reference) + (p_chamber - reference)

    def cbv_open(self, p_chamber: float, p_pilot: float, p_work: float) -> bool:
        """Whether the counterbalance valve is piloted open at these pressures."""
        return self.pilot_equivalent(p_chamber, p_pilot, p_work) > self.cbv_crack_pa


def link_flow(block: ValveBlock, p_work: float, p_chamber: float, p_pilot: float) -> float:
    """Flow (m^3/s) from the work port into the chamber through its valve block.

    In through the one-way valve when ``p_work > p_chamber``; out through the counterbalance
    valve (Eq. 9 / Eq. 18 in series with the line) when it is piloted open and
    ``p_chamber > p_work``.

    Args:
        block: The valve block of that side.
        p_work: The side's own work-port pressure (Pa abs).
        p_chamber: Chamber pressure (Pa abs).
        p_pilot: Pilot pressure: the OTHER side's work port (Pa abs).
    """
    return link_flow_at(block, p_work, p_pilot)(p_chamber)


def link_flow_at(block: ValveBlock, p_work: float, p_pilot: float) -> Callable[[float], float]:
    """:func:`link_flow` as a function of the chamber pressure alone, ports and pilot held.

    What stays fixed while the implicit step searches the chamber pressure is worked out once:
    the one-way valve's ``K^2`` and ``R K^2`` (:func:`series_flow`) and the pilot's share of
    the poppet's opening pressure, ``alpha (P_pilot - reference)`` (Eq. 5). The flows are those
    of :func:`series_flow` and :func:`cbv_opening`, term for term.
    """
    resistance = block.line_resistance
    check_g = block.check_flow_gain * block.check_flow_gain
    check_rg = resistance * check_g
    cbv_gain = block.cbv_flow_gain
    reference = p_work if block.port_referenced else block.atmospheric_pa
    pilot_share = block.pilot_ratio * (p_pilot - reference)
    crack, span, exponent = block.cbv_crack_pa, block.cbv_span_pa, block.opening_exponent

    def flow(p_chamber: float) -> float:
        # In through the one-way valve (series_flow of the port's excess).
        dp = p_work - p_chamber
        if dp <= 0.0 or check_g <= 0.0:
            inflow = 0.0
        else:
            inflow = 2.0 * dp * check_g / (check_rg + math.sqrt(check_rg * check_rg
                                                                + 4.0 * dp * check_g))
        # Out through the counterbalance valve, open by its pilot balance (cbv_opening).
        opening = min(max((pilot_share + (p_chamber - reference) - crack) / span, 0.0), 1.0)
        if exponent != 1.0:
            opening **= exponent
        gain = cbv_gain * opening
        g = gain * gain
        dp = p_chamber - p_work
        if dp <= 0.0 or g <= 0.0:
            outflow = 0.0
        else:
            rg = resistance * g
            outflow = 2.0 * dp * g / (rg + math.sqrt(rg * rg + 4.0 * dp * g))
        return inflow - outflow

    return flow


def build_up_step(
    p_previous: float,
    dt: float,
    *,
    volume_m3: float,
    bulk_modulus_pa: float,
    motion_inflow_m3s: float,
    block: ValveBlock,
    p_work: float,
    p_pilot: float,
    p_floor: float,
) -> float:
    """One implicit-Euler step of the build-up integral (Eqs. 21, 23, 24).

    Solves ``P = P_prev + dt beta / V (Q_link(P) + motion_inflow)`` for ``P``, where
    ``motion_inflow = -dV/dt`` (``-A1 x_dot`` piston side, ``+A2 x_dot`` rod side). The residual
    is strictly increasing in ``P`` (more pressure, less inflow), so the root is unique.

    Args:
        p_previous: Estimate at the previous sample (Pa abs).
        dt: Step (s), >= 0.
        volume_m3: Chamber volume at the new position (Eqs. 30-31).
        bulk_modulus_pa: beta_1 or beta_2.
        motion_inflow_m3s: ``-dV/dt`` over the step (m^3/s).
        block: The chamber's valve block.
        p_work: The chamber's own work-port pressure (Pa abs).
        p_pilot: The other work port's pressure, its counterbalance pilot (Pa abs).
        p_floor: Cavitation floor (Pa abs): the estimate never goes below it.
    """
    if dt <= 0.0:
        return max(p_previous, p_floor)
    gain = dt * bulk_modulus_pa / volume_m3
    flow = link_flow_at(block, p_work, p_pilot)

    def residual(p: float) -> float:
        return p - p_previous - gain * (flow(p) + motion_inflow_m3s)

    # Bracket: g(P_prev) = -dt beta/V (Q(P_prev) + inflow); the explicit-Euler value P_e lies on
    # the other side of the root because Q falls with P, so the root lies between the two.
    start = min(max(p_previous, p_floor), _BUILD_UP_CEILING_PA)
    g_start = residual(start)
    if g_start == 0.0:
        return start
    explicit = min(max(start - g_start, p_floor), _BUILD_UP_CEILING_PA)
    g_explicit = residual(explicit)
    if g_explicit == 0.0 or explicit == start:
        return explicit
    if (g_start < 0.0) == (g_explicit < 0.0):  # clipped at the floor or ceiling
        return explicit
    low, high = (start, explicit) if start < explicit else (explicit, start)
    return float(brentq(residual, low, high, xtol=_BRENT_XTOL_PA))


class BumplessSource:
    """Hands a chamber's estimate over between sources without a jump.

    When the algebraic source changes (e.g. build-up -> work port at the start of a motion), the
    offset ``previous estimate - new source`` is remembered and decays as
    ``exp(-(t - t_switch) / tau)``. Switching TO a build-up needs no blending: the integral
    starts from the current estimate.
    """

    def __init__(self, blend_time_s: float) -> None:
        self._tau = blend_time_s
        self._offset = 0.0
        self._t_switch = 0.0

    def reset(self) -> None:
        """Forget any pending offset."""
        self._offset = 0.0

    def switch(self, t: float, previous_estimate: float, new_source_value: float) -> None:
        """Record a hand-over at time ``t`` to a source that now reads ``new_source_value``."""
        self._offset = previous_estimate - new_source_value if self._tau > 0 else 0.0
        self._t_switch = t

    def output(self, t: float, source_value: float) -> float:
        """The blended estimate at ``t`` for the current source value."""
        if self._offset == 0.0:
            return source_value
        elapsed = max(t - self._t_switch, 0.0)
        decay = math.exp(-elapsed / self._tau)
        if decay < 1e-9:
            self._offset = 0.0
            return source_value
        return source_value + self._offset * decay


def chamber_sources(
    mode: EstimatorMode,
    equations_of: EstimatorMode,
    *,
    stop_after_retraction_piston: ChamberSource,
    stop_after_retraction_rod: ChamberSource,
    stop_after_extension_rod: ChamberSource = ChamberSource.WORK_PORT,
) -> tuple[ChamberSource, ChamberSource]:
    """(piston, rod) sources for a mode (Section 4.1).

    Extension: piston from the port (Eq. 20), rod by build-up (Eq. 21). Retraction: rod from the
    port (Eq. 22), piston by build-up (Eq. 23). Stop after extension: piston by build-up
    (Eq. 24), rod from the port (Eq. 25). Stop after retraction: both from the ports
    (Eqs. 26-27). The choices after a retraction are parameters: whether both counterbalance
    valves really stay open after that stop depends on the machine. REST uses ``equations_of``;
    before any motion (``equations_of`` is REST) both chambers are built up.

    Args:
        mode: Current mode.
        equations_of: The stop mode whose equations REST uses (REST: no motion yet).
        stop_after_retraction_piston: Source of P1 after a retraction.
        stop_after_retraction_rod: Source of P2 after a retraction.
        stop_after_extension_rod: Source of P2 after an extension (Eq. 25: the port).
    """
    if mode == EstimatorMode.EXTENSION:
        return ChamberSource.WORK_PORT, ChamberSource.BUILD_UP
    if mode == EstimatorMode.RETRACTION:
        return ChamberSource.BUILD_UP, ChamberSource.WORK_PORT
    stop = equations_of if mode == EstimatorMode.REST else mode
    if stop == EstimatorMode.REST:  # before any motion: both sealed
        return ChamberSource.BUILD_UP, ChamberSource.BUILD_UP
    if stop == EstimatorMode.STOP_AFTER_RETRACTION:
        return stop_after_retraction_piston, stop_after_retraction_rod
    return ChamberSource.BUILD_UP, stop_after_extension_rod
