"""High-passed load-pressure feedback: the classic active damping of a hydraulic boom.

A hydraulics engineer's first try at damping a boom on a flow-controlled valve: feed the load
pressure ``p_L = P1 - (A2/A1) P2`` back into the valve command through a first-order high-pass,
so that only its oscillating part acts and the static load (which the operator's command must
hold) does not:

    correction = gain * HP(p_L),   HP(s) = s / (s + corner)

With a flow-controlled valve the load pressure follows the boom's acceleration, so this is the
acceleration feedback that adds the s**2 (damping) term position and velocity feedback cannot;
its sign comes from the search. ``P1`` and ``P2`` are the estimator's chamber pressures, which
it computes from the two work-port pressures and the commands only (seed Section 4), so this
mode needs the same sensors as the fuzzy PD.

The filter is the backward-Euler discretisation of ``s / (s + corner)`` at the actual time step
between calls, ``y_k = (y_{k-1} + p_k - p_{k-1}) / (1 + corner dt)``: deterministic for a given
sequence of time stamps, and its first output after :meth:`LoadPressureHighPass.reset` is 0
(bumpless start and resume).
"""

from __future__ import annotations

import math

from . import kernel as kn

__all__ = ['LoadPressureHighPass', 'load_pressure']


def load_pressure(p_chamber_piston: float, p_chamber_rod: float, *, area_ratio: float) -> float:
    """``P1 - area_ratio * P2`` (Pa): the force on the piston per piston area.

    Args:
        p_chamber_piston: Piston-side chamber pressure P1 (Pa, absolute or gauge).
        p_chamber_rod: Rod-side chamber pressure P2 (Pa, same reference).
        area_ratio: Annulus area over piston area, A2/A1 (-).
    """
    return float(kn.load_pressure(p_chamber_piston, p_chamber_rod, area_ratio))


class LoadPressureHighPass:
    """First-order high-pass of the load pressure, stepped at the caller's time stamps.

    Args:
        corner_rad_s: Corner frequency of ``s / (s + corner)`` (rad/s, > 0).
    """

    def __init__(self, corner_rad_s: float) -> None:
        if not (math.isfinite(corner_rad_s) and corner_rad_s > 0.0):
            raise ValueError(f'corner_rad_s: must be finite and > 0, got {corner_rad_s!r}')
        self._corner = corner_rad_s
        self._state = kn.initial_state()
        self.reset()

    def reset(self) -> None:
        """Forget the history: the next update returns 0."""
        self._state[kn.S_HP_SET:kn.S_HP_Y + 1] = 0.0

    def update(self, t: float, p_load: float) -> float:
        """The high-passed load pressure (Pa) at time ``t`` (s).

        :func:`.kernel.load_pressure_highpass`: a call with a time not after the previous one
        restarts the filter (returns 0).
        """
        return float(kn.load_pressure_highpass(self._state, t, p_load, self._corner))
