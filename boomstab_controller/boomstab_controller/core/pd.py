"""The PD law of the seed's Section 5 and how its correction enters the valve command.

``correction = kp * x_error + kd * dx_error`` (I = 0, as in the seed), on the estimator's
physical, high-passed position error ``x_error`` (m) and its derivative ``dx_error`` (m/s), so
``kp`` is in valve fraction per metre (1/m) and ``kd`` in valve fraction per m/s (s/m). The
correction is limited to +-``correction_limit`` and added to the operator's command scaled by the
command headroom; the sum is saturated to the valve's range [-1, 1]:

    u_valve = clip(command_headroom * u_operator + clip(correction, +-correction_limit), -1, 1)
"""

from __future__ import annotations

from . import kernel as kn

__all__ = ['pd_correction', 'valve_command']


def pd_correction(
    x_error: float, dx_error: float, *, kp: float, kd: float, correction_limit: float,
) -> float:
    """The PD correction ``kp x_error + kd dx_error``, limited to +-``correction_limit``.

    Args:
        x_error: High-passed position error x_ideal - x_hat (m).
        dx_error: Its time derivative (m/s).
        kp: Proportional gain (valve fraction per m, signed).
        kd: Derivative gain (valve fraction per m/s, signed).
        correction_limit: Largest correction magnitude (valve fraction, > 0).

    Returns:
        The correction as a valve fraction in [-correction_limit, correction_limit].
    """
    return float(kn.pd_correction(x_error, dx_error, kp, kd, correction_limit))


def valve_command(u_operator: float, correction: float, *, command_headroom: float) -> float:
    """``clip(command_headroom * u_operator + correction, -1, 1)``.

    Args:
        u_operator: Operator's command, fraction of full scale in [-1, 1].
        correction: Controller correction (valve fraction).
        command_headroom: Fraction of the valve the operator's 100 % maps to, in (0, 1].

    Returns:
        The valve command in [-1, 1].
    """
    return float(kn.valve_command(u_operator, correction, command_headroom))
