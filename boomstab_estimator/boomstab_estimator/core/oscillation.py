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
which is stable for any step and needs no fixed sample rate. The per-sample maths is the
compiled kernel's (:mod:`.kernel`); the functions and the class here are its Python face.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from boomstab_estimator.core import kernel as kn

__all__ = ['ErrorFilter', 'error_filter_matrices', 'ideal_velocity', 'normalise']

Array = npt.NDArray[np.float64]

normalise = kn.normalise


def ideal_velocity(spool_or_command: float, *, valve_max_flow_m3s: float,
                   piston_area_m2: float, rod_side_area_m2: float) -> float:
    """Integrand of Eq. 35 with the split of Eq. 36 (m/s).

    Args:
        spool_or_command: U_cmd (or the nominal spool response to it), fraction in [-1, 1].
        valve_max_flow_m3s: Q_max (m^3/s).
        piston_area_m2: A1 (m^2).
        rod_side_area_m2: A2 (m^2).
    """
    return float(kn.ideal_velocity(spool_or_command, valve_max_flow_m3s, piston_area_m2,
                                   rod_side_area_m2))


def error_filter_matrices(*, highpass_cutoff_rad_s: float, highpass_order: int,
                          derivative_cutoff_rad_s: float
                          ) -> tuple[Array, Array, Array, Array, float]:
    """``(A, B, C_error, C_rate, D_rate)`` of the high-pass and the filtered differentiator.

    Raises:
        ValueError: ``highpass_order`` not 1 or 2.
    """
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
    c_error = np.concatenate([c_hp, [0.0]])
    c_rate = np.concatenate([wd * c_hp, [-wd]])
    return a, b, c_error, c_rate, wd


class ErrorFilter:
    """High-pass of x_error and the filtered differentiator, one state-space system."""

    def __init__(self, *, highpass_cutoff_rad_s: float, highpass_order: int,
                 derivative_cutoff_rad_s: float) -> None:
        self._a, self._b, c_error, c_rate, d_rate = error_filter_matrices(
            highpass_cutoff_rad_s=highpass_cutoff_rad_s, highpass_order=highpass_order,
            derivative_cutoff_rad_s=derivative_cutoff_rad_s)
        self._k = np.zeros(kn.N_CONSTANTS)
        kn.put_error_filter(self._k, self._a, self._b, c_error, c_rate, d_rate)
        self._s = np.zeros(kn.N_STATE)
        self.reset()

    def reset(self, value: float = 0.0) -> None:
        """Put the filter at steady state for a constant input ``value``."""
        # A constant input leaves a high-pass at zero output: steady state x_ss = -A^-1 B u.
        n = self._b.shape[0]
        self._s[kn.S_FILTER_X:kn.S_FILTER_X + n] = -np.linalg.solve(self._a, self._b) * value
        self._s[kn.S_FILTER_INPUT] = value
        self._s[kn.S_FILTER_DT] = -1.0
        self._s[kn.S_FILTER_STEP_DT] = -1.0

    def step(self, x_error: float, dt: float) -> tuple[float, float]:
        """Advance by ``dt`` to the new input; returns ``(x_error_filtered, dx_error)``."""
        filtered, rate = kn.error_filter_step(self._s, self._k, x_error, dt)
        return float(filtered), float(rate)
