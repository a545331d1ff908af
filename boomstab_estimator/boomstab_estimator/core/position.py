"""Actuator position and velocity from the pressure build-up equations, Section 4.2.

The build-up equations (Eqs. 28-29) with the chamber volumes (Eqs. 30-31) give Eqs. 32-33:

    P1_dot = beta_1 / (V1min + A1 x) (Q1 - A1 x_dot)
    P2_dot = beta_2 / (V2max - A2 x) (Q2 + A2 x_dot)

Solved for ``x_dot`` they give the velocity with compressibility (Eq. 34 for the piston side):

    x_dot = Q1 / A1 - P1_dot (V1min + A1 x) / (beta_1 A1)
    x_dot = -Q2 / A2 + P2_dot (V2max - A2 x) / (beta_2 A2)

``Q`` here is what reaches the chamber; the valve's flow first fills the hose between valve and
counterbalance block, which sits at the work-port pressure, so the valve flow is
``Q_valve = V_line / beta_line P_w_dot + Q``. With ``V_line = 0`` the functions below are Eqs.
32-34 exactly. The integration uses the pressure *increments* of one step, so sensor noise
telescopes instead of accumulating into drift. The per-sample maths is the compiled kernel's
(:mod:`.kernel`); this module is its Python face.
"""

from __future__ import annotations

from boomstab_estimator.core import kernel as kn
from boomstab_estimator.core.params import EstimatorParams

__all__ = ['chamber_volumes', 'clamp_to_stroke', 'position_increment']


def chamber_volumes(x: float, params: EstimatorParams) -> tuple[float, float]:
    """``(V1, V2)`` in m^3 at position ``x`` (Eqs. 30-31), ``x`` clamped to the stroke."""
    v1, v2 = kn.chamber_volumes(x, params.piston_dead_volume_m3, params.piston_area_m2,
                                params.rod_max_volume_m3, params.rod_side_area_m2,
                                params.stroke_m)
    return float(v1), float(v2)


def clamp_to_stroke(x: float, params: EstimatorParams) -> float:
    """Clamp a position to ``[0, stroke]`` (m)."""
    return float(kn.clamp_to_stroke(x, params.stroke_m))


def position_increment(
    x: float,
    *,
    side: str,
    valve_volume_m3: float,
    dp_chamber: float,
    dp_work: float,
    params: EstimatorParams,
) -> float:
    """Position increment (m) over one step from one chamber's build-up equation.

    ``side='piston'``: Eq. 32 solved for ``x_dot`` (Eq. 34),
    ``dx = (dV_valve - V1/beta_1 dP1 - V_line/beta_line dP_we) / A1``.
    ``side='rod'``: Eq. 33 solved for ``x_dot``,
    ``dx = (V2/beta_2 dP2 + V_line/beta_line dP_wr - dV_valve) / A2``.

    Args:
        x: Position at the start of the step (m).
        side: ``'piston'`` or ``'rod'``.
        valve_volume_m3: Valve flow into that side's line integrated over the step (m^3).
        dp_chamber: Change of that chamber's pressure estimate over the step (Pa).
        dp_work: Change of that side's work-port pressure over the step (Pa).
        params: Estimator parameters.
    """
    v1, v2 = chamber_volumes(x, params)
    if side == 'piston':
        volume, bulk = v1, params.bulk_modulus_piston_pa
        line, area = params.line_volume_extend_m3, params.piston_area_m2
    elif side == 'rod':
        volume, bulk = v2, params.bulk_modulus_rod_pa
        # Rod side: the valve's inflow RETRACTS, so the signed area is -A2.
        line, area = params.line_volume_retract_m3, -params.rod_side_area_m2
    else:
        raise ValueError(f"side: must be 'piston' or 'rod', got {side!r}")
    return float(kn.compressibility_increment(volume, bulk, line, params.bulk_modulus_line_pa,
                                              area, valve_volume_m3, dp_chamber, dp_work))
