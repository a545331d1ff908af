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
  pressure by Brent's method on a bracket where the residual is monotonic, to 0.01 Pa
  (:func:`.kernel.brent_root`, ``kernel.BUILD_UP_XTOL_PA``).

A switch from one source to an algebraic one hands over without a jump: the difference between
the previous estimate and the new source decays with ``switch_blend_time_s``
(:class:`BumplessSource`).

The per-sample maths is the compiled kernel's (:mod:`.kernel`); this module is its Python face.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from boomstab_estimator.core import kernel as kn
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

series_flow = kn.series_flow
cbv_opening = kn.cbv_opening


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
        reference = kn.pilot_reference(p_work, self.atmospheric_pa, self.port_referenced)
        return float(self.pilot_ratio * (p_pilot - reference) + (p_chamber - reference))

    def cbv_open(self, p_chamber: float, p_pilot: float, p_work: float) -> bool:
        """Whether the counterbalance valve is piloted open at these pressures."""
        return bool(kn.cbv_open(p_chamber, p_pilot, p_work, self.pilot_ratio, self.cbv_crack_pa,
                                self.atmospheric_pa, self.port_referenced))

    def constants(self, *, p_floor: float) -> npt.NDArray[np.float64]:
        """The kernel's constants array with this block's numbers (and the floor) filled in."""
        k = np.zeros(kn.N_CONSTANTS)
        k[kn.K_CHECK_GAIN] = self.check_flow_gain
        k[kn.K_CBV_GAIN] = self.cbv_flow_gain
        k[kn.K_PILOT_RATIO] = self.pilot_ratio
        k[kn.K_ATM] = self.atmospheric_pa
        k[kn.K_OPENING_EXPONENT] = self.opening_exponent
        k[kn.K_PORT_REFERENCED] = float(self.port_referenced)
        k[kn.K_FLOOR] = p_floor
        return k


def link_flow(block: ValveBlock, p_work: float, p_chamber: float, p_pilot: float) -> float:
    """Flow (m^3/s) from the work port into the chamber through its valve block.

    In through the one-way valve when ``p_work > p_chamber``; out through the counterbalance
    valve (Eq. 9 / Eq. 18 in series with the line) when it is piloted open and
    ``p_chamber > p_work`` (:func:`.kernel.link_flow`).

    Args:
        block: The valve block of that side.
        p_work: The side's own work-port pressure (Pa abs).
        p_chamber: Chamber pressure (Pa abs).
        p_pilot: Pilot pressure: the OTHER side's work port (Pa abs).
    """
    return link_flow_at(block, p_work, p_pilot)(p_chamber)


def link_flow_at(block: ValveBlock, p_work: float, p_pilot: float) -> Callable[[float], float]:
    """:func:`link_flow` as a function of the chamber pressure alone, ports and pilot held."""
    k = block.constants(p_floor=0.0)

    def flow(p_chamber: float) -> float:
        return float(kn.link_flow(p_chamber, p_work, p_pilot, k, block.cbv_crack_pa,
                                  block.cbv_span_pa, block.line_resistance))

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
    ``motion_inflow = -dV/dt`` (``-A1 x_dot`` piston side, ``+A2 x_dot`` rod side), to
    ``kernel.BUILD_UP_XTOL_PA`` (:func:`.kernel.build_up_step`). The residual is strictly
    increasing in ``P`` (more pressure, less inflow), so the root is unique.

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
    return float(kn.build_up_step(p_previous, dt, volume_m3, bulk_modulus_pa, motion_inflow_m3s,
                                  p_work, p_pilot, block.constants(p_floor=p_floor),
                                  block.cbv_crack_pa, block.cbv_span_pa, block.line_resistance))


class BumplessSource:
    """Hands a chamber's estimate over between sources without a jump.

    When the algebraic source changes (e.g. build-up -> work port at the start of a motion), the
    offset ``previous estimate - new source`` is remembered and decays as
    ``exp(-(t - t_switch) / tau)`` (:func:`.kernel.bumpless_output`). Switching TO a build-up
    needs no blending: the integral starts from the current estimate.
    """

    def __init__(self, blend_time_s: float) -> None:
        self._tau = blend_time_s
        self._state = np.zeros(2)  # offset, t_switch

    def reset(self) -> None:
        """Forget any pending offset."""
        self._state[0] = 0.0

    def switch(self, t: float, previous_estimate: float, new_source_value: float) -> None:
        """Record a hand-over at time ``t`` to a source that now reads ``new_source_value``."""
        kn.bumpless_switch(self._state, 0, t, previous_estimate, new_source_value, self._tau)

    def output(self, t: float, source_value: float) -> float:
        """The blended estimate at ``t`` for the current source value."""
        return float(kn.bumpless_output(self._state, 0, t, source_value, self._tau))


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
