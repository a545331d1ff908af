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
import math
from dataclasses import dataclass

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
    """Section 4.1 mode logic; remembers the last motion and the time of the stop."""

    def __init__(self, settings: ModeTrackerSettings) -> None:
        self._settings = settings
        self.reset()

    def reset(self) -> None:
        """Back to REST with no memory of a motion."""
        self.mode = EstimatorMode.REST
        self.last_motion: EstimatorMode | None = None
        self._t_stop: float | None = None
        self._fast: tuple[float, float] | None = None
        self._slow: tuple[float, float] = (0.0, 0.0)
        self._envelope: tuple[float, float] = (0.0, 0.0)

    def steady(self) -> bool:
        """Whether both work-port pressures are currently steady."""
        if self._fast is None:
            return True
        band = self._settings.rest_steady_band_pa
        return all(envelope <= band for envelope in self._envelope)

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
        s = self._settings
        if self._fast is None:
            self._fast = (p_work_extend, p_work_retract)
            self._slow = (p_work_extend, p_work_retract)
        else:
            # Exact first-order low-pass steps (stable for any dt >= 0) of each port.
            fast_decay = math.exp(-s.rest_fast_filter_rad_s * dt)
            decay = math.exp(-s.rest_slow_filter_rad_s * dt)
            fast_extend, fast_retract = self._fast
            slow_extend, slow_retract = self._slow
            fast_extend = p_work_extend + (fast_extend - p_work_extend) * fast_decay
            fast_retract = p_work_retract + (fast_retract - p_work_retract) * fast_decay
            slow_extend = p_work_extend + (slow_extend - p_work_extend) * decay
            slow_retract = p_work_retract + (slow_retract - p_work_retract) * decay
            self._fast = (fast_extend, fast_retract)
            self._slow = (slow_extend, slow_retract)
            envelope_extend, envelope_retract = self._envelope
            self._envelope = (max(abs(fast_extend - slow_extend), envelope_extend * decay),
                              max(abs(fast_retract - slow_retract), envelope_retract * decay))
        if u_operator > s.command_deadband:
            self.mode = self.last_motion = EstimatorMode.EXTENSION
            self._t_stop = None
        elif u_operator < -s.command_deadband:
            self.mode = self.last_motion = EstimatorMode.RETRACTION
            self._t_stop = None
        else:
            valve_moves = abs(valve_opening) > s.valve_deadband
            if valve_moves:
                if self.last_motion is None:
                    self.last_motion = (EstimatorMode.EXTENSION if valve_opening > 0
                                        else EstimatorMode.RETRACTION)
                self._t_stop = t
            if self.last_motion is None:
                self.mode = EstimatorMode.REST
                return self.mode
            if self._t_stop is None:
                self._t_stop = t
            stop_mode = (EstimatorMode.STOP_AFTER_EXTENSION
                         if self.last_motion == EstimatorMode.EXTENSION
                         else EstimatorMode.STOP_AFTER_RETRACTION)
            settled = t - self._t_stop >= s.rest_settle_time_s
            self.mode = EstimatorMode.REST if settled and self.steady() else stop_mode
        return self.mode

    def stop_mode_equations(self) -> EstimatorMode:
        """Which stop mode's pressure equations apply now (REST uses the remembered one).

        Returns REST itself before any motion: then no chamber is known to be open to its
        port (both counterbalance valves hold), so both chambers are built up from their
        initial values (and follow their ports only if a one-way valve opens).
        """
        if self.mode in (EstimatorMode.STOP_AFTER_EXTENSION, EstimatorMode.STOP_AFTER_RETRACTION):
            return self.mode
        if self.last_motion == EstimatorMode.RETRACTION:
            return EstimatorMode.STOP_AFTER_RETRACTION
        if self.last_motion == EstimatorMode.EXTENSION:
            return EstimatorMode.STOP_AFTER_EXTENSION
        return EstimatorMode.REST
