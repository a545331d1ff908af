"""Undesired oscillation: x_ideal, x_error and its derivative, normalisation (Section 4.3).

* ``x_ideal`` (Eqs. 35-36): the integral of the velocity the command asks for,
  ``Q_max U+ / A1 - Q_max U- / A2``.
* ``x_error = x_ideal - x_hat`` (Eq. 37), then high-pass filtered: the seed's controller acts on
  the high-pass filtered error (Section 5). The filter is a Butterworth high-pass (order 1 or 2,
  default 2 at 20 rad/s). Why: the boom mode is 85-140 rad/s (feasibility notes), while a
  flow-gain error makes ``x_error`` a RAMP during a motion and the lag of the pressure build-up
  a STEP at each command event. A second-order high-pass removes both (a first-order one turns
  the ramp into a constant offset ``slope / omega_c``), and at 20 rad/s it passes the boom mode
  with less than 2 % gain error and ~16-19 degrees of phase lead. The notes' prototypes used
  10-20 rad/s; 20 rad/s forgets the command-event transients twice as fast as 10.
* ``dx_error``: the derivative of the filtered error through a first-order roll-off,
  ``omega_d s / (s + omega_d)`` (default 300 rad/s: above the boom mode, so ~18 degrees of
  lag at 100 rad/s that about cancels the high-pass lead; below the 1 kHz Nyquist limit).

Both filters form one linear state-space system, stepped by the trapezoidal rule (Tustin),
which is stable for any step and needs no fixed sample rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ['ErrorFilter', 'ideal_velocity', 'normalise']

Array = npt.NDArray[np.float64]


def ideal_velocity(spool_or_command: float, *, valve_max_flow_m3s: float,
                   piston_area_m2: float, rod_side_area_m2: float) -> float:
    """Integrand of Eq. 35 with the split of Eq. 36 (m/s).

    Args:
        spool_or_command: U_cmd (or the nominal spool response to it), fraction in [-1, 1].
        valve_max_flow_m3s: Q_max (m^3/s).
        piston_area_m2: A1 (m^2).
        rod_side_area_m2: A2 (m^2).
    """
    u = min(max(spool_or_command, -1.0), 1.0)
    u_positive = u if u > 0.0 else 0.0  # Eq. 36, U_cmd(+ve)
    u_negative = -u if u < 0.0 else 0.0  # Eq. 36, U_cmd(-ve) = |U_cmd|
    return (valve_max_flow_m3s * u_positive / piston_area_m2
            - valve_max_flow_m3s * u_negative / rod_side_area_m2)


def normalise(value: float, lower: float, upper: float) -> float:
    """Map ``[lower, 0, upper]`` piecewise-linearly onto ``[-1, 0, 1]`` and clip.

    Piecewise so that zero error stays zero even for an asymmetric range (a PD controller must
    see no correction without an error); ``lower < 0 < upper`` is required.
    """
    scaled = value / upper if value >= 0.0 else -value / lower
    return min(max(scaled, -1.0), 1.0)


@dataclass(frozen=True)
class _InputStep:
    """``0.5 dt B`` of the trapezoidal step at one ``dt``.

    A constant, not filter state: a dataclass, which the closed-loop linearisation of
    lab/poles.py does not perturb.
    """

    dt: float
    half_dt_b: Array


class ErrorFilter:
    """High-pass of x_error and the filtered differentiator, one state-space system."""

    def __init__(self, *, highpass_cutoff_rad_s: float, highpass_order: int,
                 derivative_cutoff_rad_s: float) -> None:
        wc = highpass_cutoff_rad_s
        wd = derivative_cutoff_rad_s
        if highpass_order == 1:
            # s / (s + wc): x' = -wc x + u, y = u - wc x
            a_hp = np.array([[-wc]])
            b_hp = np.array([1.0])
            c_hp = np.array([-wc])
        elif highpass_order == 2:
            # s^2 / (s^2 + sqrt(2) wc s + wc^2), controllable canonical form
            a_hp = np.array([[0.0, 1.0], [-wc * wc, -math.sqrt(2.0) * wc]])
            b_hp = np.array([0.0, 1.0])
            c_hp = np.array([-wc * wc, -math.sqrt(2.0) * wc])
        else:
            raise ValueError(f'highpass_order: must be 1 or 2, got {highpass_order!r}')
        n = a_hp.shape[0]
        # Append the roll-off state z' = wd (y - z), y = c_hp x + u; dx_error = wd (y - z).
        a = np.zeros((n + 1, n + 1))
        a[:n, :n] = a_hp
        a[n, :n] = wd * c_hp
        a[n, n] = -wd
        b = np.zeros(n + 1)
        b[:n] = b_hp
        b[n] = wd
        self._a = a
        self._b = b
        self._c_error = np.concatenate([c_hp, [0.0]])
        self._c_rate = np.concatenate([wd * c_hp, [-wd]])
        self._d_rate = wd
        self._cached_dt = -1.0
        self._input_step = _InputStep(dt=-1.0, half_dt_b=0.5 * -1.0 * b)
        self._lhs_inv: Array = np.eye(n + 1)
        self._rhs: Array = np.eye(n + 1)
        self.reset()

    def reset(self, value: float = 0.0) -> None:
        """Put the filter at steady state for a constant input ``value``."""
        # A constant input leaves a high-pass at zero output: steady state x_ss = -A^-1 B u.
        self._state: Array = -np.linalg.solve(self._a, self._b) * value
        self._last_input = value

    def step(self, x_error: float, dt: float) -> tuple[float, float]:
        """Advance by ``dt`` to the new input; returns ``(x_error_filtered, dx_error)``."""
        if dt > 0.0:
            if abs(dt - self._cached_dt) > 1e-9 * dt:  # same period up to rounding of t
                identity = np.eye(self._a.shape[0])
                self._lhs_inv = np.asarray(np.linalg.inv(identity - 0.5 * dt * self._a),
                                           dtype=np.float64)
                self._rhs = identity + 0.5 * dt * self._a
                self._cached_dt = dt
            step = self._input_step
            if step.dt != dt:  # 0.5 dt B at exactly this dt (the matrices above allow rounding)
                step = self._input_step = _InputStep(dt=dt, half_dt_b=0.5 * dt * self._b)
            self._state = self._lhs_inv @ (
                self._rhs @ self._state + step.half_dt_b * (self._last_input + x_error))
            self._last_input = x_error
        # With dt == 0 the state holds; the outputs use the stored input (no step in time).
        u = self._last_input
        filtered = float(self._c_error @ self._state) + u
        rate = float(self._c_rate @ self._state) + self._d_rate * u
        return filtered, rate
