"""Operating modes of Section 4.1 with memory of the previous motion.

The mode follows the operator's command ``U_cmd`` (not the corrected valve command, whose small
corrections would otherwise flip the mode around a stop):

* ``EXTENSION`` while ``U_cmd > +deadband`` (Section 4.1.1, Eqs. 19-21),
* ``RETRACTION`` while ``U_cmd < -deadband`` (Eqs. 22-23),
* ``STOP_AFTER_EXTENSION`` / ``STOP_AFTER_RETRACTION`` once ``|U_cmd| <= deadband``, keeping
  which motion came last (Section 4.1.2, Eqs. 24-27); a controller holding the valve open
  (``|x_v| > valve_deadband``) while the operator's command is zero keeps a stop mode (and,
  before any motion, creates the memory of one in the valve's direction),
* ``REST`` when a stop has lasted ``rest_settle_time_s`` AND both work-port pressures are
  steady: the envelope (peak hold decaying at the slow filter's rate) of the gap between a fast
  and a slow first-order low-pass of each port stays within ``rest_steady_band_pa``. A
  disturbance that makes the pressures unsteady again returns to the remembered stop mode.
  Before any motion the estimator is in ``REST``.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from boomstab_estimator.core import kernel as kn

__all__ = ['EstimatorMode', 'ModeTracker', 'ModeTrackerSettings']


class EstimatorMode(enum.IntEnum):
    """The estimator's operating mode (interfaces.md)."""

    REST = 0
    EXTENSION = 1
    RETRACTION = 2
    STOP_AFTER_EXTENSION = 3
    STOP_AFTER_RETRACTION = 4


@dataclass(frozen=True, kw_only=True)
class ModeTrackerSettings:
    """The few numbers the mode logic needs (taken from EstimatorParams)."""

    command_deadband: float
    valve_deadband: float
    rest_settle_time_s: float
    rest_steady_band_pa: float
    rest_fast_filter_rad_s: float
    rest_slow_filter_rad_s: float


class ModeTracker:
    """Section 4.1 mode logic; remembers the last motion and the time of the stop.

    The per-sample maths is the compiled kernel's (:func:`.kernel.mode_update`); this class is
    its Python face, on a state array of the kernel's layout.
    """

    def __init__(self, settings: ModeTrackerSettings) -> None:
        self._settings = settings
        self._k = np.zeros(kn.N_CONSTANTS)
        self._k[kn.K_COMMAND_DEADBAND] = settings.command_deadband
        self._k[kn.K_VALVE_DEADBAND] = settings.valve_deadband
        self._k[kn.K_REST_SETTLE] = settings.rest_settle_time_s
        self._k[kn.K_REST_BAND] = settings.rest_steady_band_pa
        self._k[kn.K_REST_FAST] = settings.rest_fast_filter_rad_s
        self._k[kn.K_REST_SLOW] = settings.rest_slow_filter_rad_s
        self.reset()

    def reset(self) -> None:
        """Back to REST with no memory of a motion."""
        self._s = kn.initial_state(self._k)

    @property
    def mode(self) -> EstimatorMode:
        """Current mode."""
        return EstimatorMode(int(self._s[kn.S_MODE]))

    @property
    def last_motion(self) -> EstimatorMode | None:
        """The last motion (EXTENSION or RETRACTION), None before any."""
        code = self._s[kn.S_LAST_MOTION]
        return None if code == kn.NONE else EstimatorMode(int(code))

    def steady(self) -> bool:
        """Whether both work-port pressures are currently steady."""
        if self._s[kn.S_FAST_SET] == 0.0:
            return True
        band = self._settings.rest_steady_band_pa
        return bool(self._s[kn.S_ENVELOPE_EXTEND] <= band
                    and self._s[kn.S_ENVELOPE_RETRACT] <= band)

    def update(self, t: float, u_operator: float, p_work_extend: float,
               p_work_retract: float, dt: float, *, valve_opening: float = 0.0) -> EstimatorMode:
        """Advance the mode logic by one sample.

        Args:
            t: Sample time (s).
            u_operator: Operator command U_cmd, fraction of full scale.
            p_work_extend: P_we (Pa abs), possibly pre-filtered.
            p_work_retract: P_wr (Pa abs), possibly pre-filtered.
            dt: Time since the previous accepted sample (s), 0 on the first.
            valve_opening: Spool position (fraction). While the operator's command is zero, a
                valve held open by a controller moves the boom: that is no REST (the stop's
                settle time restarts), and before any operator motion it counts as one.
        """
        return EstimatorMode(kn.mode_update(self._s, self._k, t, u_operator, p_work_extend,
                                            p_work_retract, dt, valve_opening))

    def stop_mode_equations(self) -> EstimatorMode:
        """Which stop mode's pressure equations apply now (REST uses the remembered one).

        Returns REST itself before any motion: then no chamber is known to be open to its
        port (both counterbalance valves hold), so both chambers are built up from their
        initial values (and follow their ports only if a one-way valve opens).
        """
        return EstimatorMode(kn.stop_mode_equations(int(self._s[kn.S_MODE]),
                                                    self._s[kn.S_LAST_MOTION]))
