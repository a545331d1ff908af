"""The controller core: one valve command per control step from the operator and the estimator.

``Controller.update(t, u_operator, inputs)`` returns a :class:`ControllerOutput` whose
``u_valve`` is always finite and in [-1, 1], whatever the arguments:

- The operator's command is clipped to [-1, 1]; a non-finite one is rejected and replaced by 0
  (valve neutral). Both are counted and logged (first, 10th, 100th, ... occurrence).
- Mode ``'off'``: ``u_valve = clip(command_headroom * u_operator, -1, 1)``; inputs are ignored.
- Modes ``'pd'`` and ``'fuzzy_pd'``: if the inputs are missing (``None``), stale (time stamp
  more than ``stale_timeout_s`` from ``t``), degraded, or not finite, or ``t`` is not finite,
  the controller falls back to the conventional command ``clip(command_headroom * u_operator)``
  with ``fallback=True`` and zero gains; it resumes as soon as a fresh, valid input arrives
  (no internal state depends on the fallback, so the resume is immediate).
- Otherwise: gains (fixed, or scheduled from the normalised inputs by the Tables 3-4 rule
  base), ``correction = clip(kp x_error + kd dx_error, +-correction_limit)`` on the physical
  inputs, ``u_valve = clip(command_headroom * u_operator + correction, -1, 1)``.
- Mode ``'pressure_feedback'``: ``correction = clip(gain * HP(P1 - (A2/A1) P2))`` from the
  estimator's chamber pressures (:mod:`.pressure_feedback`); the same fallback rules, plus
  non-finite pressures. The high-pass restarts (at 0) after every fallback.
- ``gate_enabled``: every controlled mode's correction is multiplied by the gate's gain
  (:mod:`.gate`: by the estimator's mode and x_error; off at rest, after the start of lowering
  and once a stop's ring has died; bumpless); the gate shuts at a fallback and fades in again.
- ``correction_lowpass_rad_s`` > 0: every controlled mode's correction passes a first-order
  low-pass (exact discretisation at the actual step) before it is added; it restarts at the
  current correction after a fallback.

Time is an argument; the core keeps no clock and does not use ROS.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Final, Protocol

import numpy as np
import numpy.typing as npt

from .gate import GATE_INITIAL, MODE_UNKNOWN, gate_step
from .inference import FuzzyGainScheduler, denormalise_gain
from .params import ControllerParams
from .pd import valve_command
from .pressure_feedback import LoadPressureHighPass, load_pressure
from .rules import PAPER_RULE_BASE, RuleBase

__all__ = [
    'FALLBACK_REASONS',
    'Controller',
    'ControllerDiagnostics',
    'ControllerInput',
    'ControllerOutput',
    'EstimateLike',
]

_LOG = logging.getLogger(__name__)

#: Why an update fell back to the operator's command.
FALLBACK_REASONS: Final = ('bad_time', 'missing', 'non_finite', 'stale', 'degraded')


class EstimateLike(Protocol):
    """What :meth:`ControllerInput.from_estimate` reads (``boomstab_estimator.core.Estimate``)."""

    @property
    def t(self) -> float: ...  # noqa: D102
    @property
    def x_error(self) -> float: ...  # noqa: D102
    @property
    def dx_error(self) -> float: ...  # noqa: D102
    @property
    def x_error_norm(self) -> float: ...  # noqa: D102
    @property
    def dx_error_norm(self) -> float: ...  # noqa: D102
    @property
    def degraded(self) -> bool: ...  # noqa: D102
    @property
    def mode(self) -> int: ...  # noqa: D102


@dataclass(frozen=True, kw_only=True)
class ControllerInput:
    """The estimator's signals the controller uses, stamped with their sample time.

    Attributes:
        t: Time of the estimate (s).
        x_error: High-passed position error x_ideal - x_hat (m); the PD acts on it.
        dx_error: Its time derivative (m/s); the PD acts on it.
        x_error_norm: x_error normalised to [-1, 1]; feeds the fuzzy scheduler.
        dx_error_norm: dx_error normalised to [-1, 1]; feeds the fuzzy scheduler.
        degraded: The estimator does not trust its estimate (controller falls back).
        p_chamber_piston: Estimated piston-side chamber pressure P1 (Pa abs); only mode
            ``pressure_feedback`` uses it (NaN: not given).
        p_chamber_rod: Estimated rod-side chamber pressure P2 (Pa abs), likewise.
        mode: The estimator's operating mode (boomstab_msgs/Estimate's constants; the gate's
            ``MODE_*``); ``MODE_UNKNOWN`` (-1): none given, the gate stays open.
    """

    t: float
    x_error: float
    dx_error: float
    x_error_norm: float
    dx_error_norm: float
    degraded: bool = False
    p_chamber_piston: float = math.nan
    p_chamber_rod: float = math.nan
    mode: int = MODE_UNKNOWN

    @classmethod
    def from_estimate(cls, estimate: EstimateLike) -> ControllerInput:
        """Take the fields from an estimator ``Estimate`` (or anything with the same names)."""
        return cls(t=estimate.t, x_error=estimate.x_error, dx_error=estimate.dx_error,
                   x_error_norm=estimate.x_error_norm, dx_error_norm=estimate.dx_error_norm,
                   degraded=bool(estimate.degraded),
                   p_chamber_piston=float(getattr(estimate, 'p_chamber_piston', math.nan)),
                   p_chamber_rod=float(getattr(estimate, 'p_chamber_rod', math.nan)),
                   mode=int(getattr(estimate, 'mode', MODE_UNKNOWN)))


@dataclass(frozen=True, kw_only=True)
class ControllerOutput:
    """One control step's result.

    Attributes:
        t: The update time (s), as passed to :meth:`Controller.update`.
        u_valve: Valve command, fraction of full scale, always finite and in [-1, 1].
        u_operator: The operator's command as used (clipped; 0 if it was rejected).
        kp: Proportional gain applied, 1/m (0 in mode ``'off'`` and in fallback).
        kd: Derivative gain applied, s/m (0 in mode ``'off'`` and in fallback).
        correction: Correction added to the headroom-scaled operator command (valve fraction).
        gate: The gate's gain applied to the correction (1 when the gate is disabled).
        x_error_norm: Normalised error seen (saturated to [-1, 1]; 0 if unusable).
        dx_error_norm: Normalised error derivative seen (saturated to [-1, 1]; 0 if unusable).
        fallback: True when the inputs were unusable and the operator's command was passed on.
        fallback_reason: One of :data:`FALLBACK_REASONS`, or ``''`` when not in fallback.
    """

    t: float
    u_valve: float
    u_operator: float
    kp: float
    kd: float
    correction: float
    x_error_norm: float
    dx_error_norm: float
    fallback: bool
    fallback_reason: str = ''
    gate: float = 1.0


@dataclass(frozen=True, kw_only=True)
class ControllerDiagnostics:
    """Counters since construction or the last :meth:`Controller.reset`.

    Attributes:
        updates: Calls to :meth:`Controller.update`.
        fallback_updates: Updates that fell back to the operator's command.
        fallback_entries: Transitions from normal operation into fallback.
        by_reason: Fallback updates per reason in :data:`FALLBACK_REASONS`.
        operator_rejected: Non-finite operator commands replaced by 0.
        operator_clipped: Operator commands outside [-1, 1] clipped.
    """

    updates: int
    fallback_updates: int
    fallback_entries: int
    by_reason: dict[str, int]
    operator_rejected: int
    operator_clipped: int


def _finite(value: object) -> bool:
    if type(value) is float:  # the common case, without the isinstance chain
        return math.isfinite(value)
    return isinstance(value, (int, float, np.floating, np.integer)) and math.isfinite(value)


def _saturate(value: float) -> float:
    return min(1.0, max(-1.0, value))


class Controller:
    """Fuzzy gain-scheduled PD (seed Section 5), fixed PD, load-pressure feedback, or off.

    Args:
        params: Controller parameters; default :class:`ControllerParams` ().
        rule_base: The K'_p and K'_d rule tables; default the seed's Tables 3 and 4.
        logger: Where warnings go; default this module's logger.
    """

    def __init__(
        self,
        params: ControllerParams | None = None,
        *,
        rule_base: RuleBase = PAPER_RULE_BASE,
        logger: logging.Logger | None = None,
    ) -> None:
        self._params = params if params is not None else ControllerParams()
        self._scheduler = FuzzyGainScheduler(rule_base)
        self._highpass = LoadPressureHighPass(self._params.pressure_feedback_corner_rad_s)
        self._log = logger if logger is not None else _LOG
        self.reset()

    @property
    def params(self) -> ControllerParams:
        """The parameters this controller runs with."""
        return self._params

    def reconfigure(self, params: ControllerParams) -> None:
        """Run with ``params`` from the next update on (gains or mode changed at run time).

        The counters and the fallback state carry on.
        """
        self._params = params

    def reset(self) -> None:
        """Clear the counters and the fallback state."""
        self._updates = 0
        self._fallback_updates = 0
        self._fallback_entries = 0
        self._by_reason = dict.fromkeys(FALLBACK_REASONS, 0)
        self._operator_rejected = 0
        self._operator_clipped = 0
        self._in_fallback = False
        self._highpass.reset()
        self._lowpass_t: float | None = None
        self._lowpass_y = 0.0
        self._gate_state: tuple[float, float, float, int] = GATE_INITIAL
        self._gate_t: float | None = None

    def diagnostics(self) -> ControllerDiagnostics:
        """A snapshot of the counters."""
        return ControllerDiagnostics(
            updates=self._updates, fallback_updates=self._fallback_updates,
            fallback_entries=self._fallback_entries, by_reason=dict(self._by_reason),
            operator_rejected=self._operator_rejected, operator_clipped=self._operator_clipped)

    def scheduled_gains(
        self, x_error_norm: npt.ArrayLike, dx_error_norm: npt.ArrayLike,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The fuzzy schedule's physical gains (kp in 1/m, kd in s/m) for arrays of inputs.

        This is the surface of the seed's Figures 11-12 in physical units; it does not depend on
        the mode.
        """
        kp_norm, kd_norm = self._scheduler.normalised_gains(x_error_norm, dx_error_norm)
        params = self._params
        return (denormalise_gain(kp_norm, params.kp_min, params.kp_max),
                denormalise_gain(kd_norm, params.kd_min, params.kd_max))

    def update(
        self, t: float, u_operator: float, inputs: ControllerInput | None,
    ) -> ControllerOutput:
        """One control step.

        Args:
            t: Update time (s).
            u_operator: Operator's command, fraction of full scale in [-1, 1].
            inputs: The latest estimator signals, or ``None`` if none has arrived.

        Returns:
            The valve command and what produced it; ``u_valve`` is always in [-1, 1].
        """
        self._updates += 1
        params = self._params
        u_used = self._sanitise_operator(u_operator)
        conventional = _saturate(params.command_headroom * u_used)
        x_norm, dx_norm = self._seen_norms(inputs)
        if params.mode == 'off':
            return ControllerOutput(t=t, u_valve=conventional, u_operator=u_used, kp=0.0,
                                    kd=0.0, correction=0.0, x_error_norm=x_norm,
                                    dx_error_norm=dx_norm, fallback=False)
        reason = self._unusable(t, inputs)
        if reason is None and inputs is not None and params.mode == 'pressure_feedback':
            p1 = getattr(inputs, 'p_chamber_piston', math.nan)
            p2 = getattr(inputs, 'p_chamber_rod', math.nan)
            if _finite(p1) and _finite(p2):
                p_hp = self._highpass.update(float(t), load_pressure(
                    float(p1), float(p2), area_ratio=params.load_pressure_area_ratio))
                correction = min(params.correction_limit, max(
                    -params.correction_limit, params.pressure_feedback_gain * p_hp))
                return self._controlled(t, u_used, correction, inputs, kp=0.0, kd=0.0,
                                        x_norm=x_norm, dx_norm=dx_norm)
            reason = 'non_finite'
        elif reason is None and inputs is not None:
            if params.mode == 'pd':
                kp, kd = params.kp_fixed, params.kd_fixed
            else:
                kp_norm, kd_norm = self._scheduler.normalised_gains_scalar(
                    _saturate(params.x_error_norm_scale * x_norm),
                    _saturate(params.dx_error_norm_scale * dx_norm))
                kp = params.kp_min + kp_norm * (params.kp_max - params.kp_min)
                kd = params.kd_min + kd_norm * (params.kd_max - params.kd_min)
            raw = kp * float(inputs.x_error) + kd * float(inputs.dx_error)
            if math.isfinite(raw):
                # pd_correction's clip of the same sum
                limit = params.correction_limit
                correction = min(limit, max(-limit, raw))
                return self._controlled(t, u_used, correction, inputs, kp=kp, kd=kd,
                                        x_norm=x_norm, dx_norm=dx_norm)
            reason = 'non_finite'  # finite inputs whose correction overflows
        return self._fallback(t, reason or 'missing', u_used=u_used, conventional=conventional,
                              x_norm=x_norm, dx_norm=dx_norm)

    def _filtered(self, t: float, correction: float) -> float:
        """The correction through the optional first-order low-pass (exact at the step)."""
        corner = self._params.correction_lowpass_rad_s
        if corner <= 0.0:
            return correction
        if self._lowpass_t is None or not t > self._lowpass_t:
            self._lowpass_y = correction
        else:
            weight = 1.0 - math.exp(-corner * (t - self._lowpass_t))
            self._lowpass_y += weight * (correction - self._lowpass_y)
        self._lowpass_t = t
        return self._lowpass_y

    def _gated(self, t: float, inputs: ControllerInput) -> float:
        """Advance the gate (:func:`.gate.gate_step`) and return its gain."""
        p = self._params
        if not p.gate_enabled:
            return 1.0
        dt = 0.0 if self._gate_t is None else max(0.0, t - self._gate_t)
        self._gate_t = t
        gain, since, envelope, mode = self._gate_state
        self._gate_state = gate_step(
            gain, since, envelope, mode, int(getattr(inputs, 'mode', MODE_UNKNOWN)),
            float(inputs.x_error), dt,
            p.gate_extend_delay_s, p.gate_retract_delay_s, p.gate_fade_s,
            p.gate_ring_threshold_m, p.gate_stop_max_s, p.gate_envelope_time_s)
        return self._gate_state[0]

    def _controlled(self, t: float, u_used: float, correction: float, inputs: ControllerInput,
                    *, kp: float, kd: float, x_norm: float, dx_norm: float) -> ControllerOutput:
        gate = self._gated(float(t), inputs)
        correction = self._filtered(float(t), gate * correction)
        u_valve = valve_command(u_used, correction, command_headroom=self._params.command_headroom)
        if self._in_fallback:
            self._log.info('controller: fresh inputs at t=%.6f s, control resumed', t)
            self._in_fallback = False
        return ControllerOutput(t=t, u_valve=u_valve, u_operator=u_used, kp=kp, kd=kd,
                                correction=correction, x_error_norm=x_norm,
                                dx_error_norm=dx_norm, fallback=False, gate=gate)

    def _fallback(self, t: float, reason: str, *, u_used: float, conventional: float,
                  x_norm: float, dx_norm: float) -> ControllerOutput:
        self._fallback_updates += 1
        self._by_reason[reason] += 1
        self._highpass.reset()
        self._lowpass_t = None
        self._gate_state = GATE_INITIAL
        self._gate_t = None
        if not self._in_fallback:
            self._fallback_entries += 1
            self._in_fallback = True
        self._warn(self._by_reason[reason],
                   'controller: %s inputs at t=%s, falling back to the operator command',
                   reason, t)
        return ControllerOutput(t=t, u_valve=conventional, u_operator=u_used, kp=0.0, kd=0.0,
                                correction=0.0, x_error_norm=x_norm, dx_error_norm=dx_norm,
                                fallback=True, fallback_reason=reason, gate=0.0)

    def _sanitise_operator(self, u_operator: float) -> float:
        if not _finite(u_operator):
            self._operator_rejected += 1
            self._warn(self._operator_rejected,
                       'controller: non-finite operator command %r rejected (used 0)',
                       u_operator)
            return 0.0
        value = float(u_operator)
        if abs(value) > 1.0:
            self._operator_clipped += 1
            self._warn(self._operator_clipped,
                       'controller: operator command %r outside [-1, 1] clipped', value)
            return _saturate(value)
        return value

    def _unusable(self, t: float, inputs: ControllerInput | None) -> str | None:
        if not _finite(t):
            return 'bad_time'
        if inputs is None:
            return 'missing'
        if not _finite(inputs.t):
            return 'bad_time'
        if not (_finite(inputs.x_error) and _finite(inputs.dx_error)
                and _finite(inputs.x_error_norm) and _finite(inputs.dx_error_norm)):
            return 'non_finite'
        if abs(float(t) - float(inputs.t)) > self._params.stale_timeout_s:
            return 'stale'
        if inputs.degraded:
            return 'degraded'
        return None

    @staticmethod
    def _seen_norms(inputs: ControllerInput | None) -> tuple[float, float]:
        if inputs is None:
            return 0.0, 0.0
        x_norm = inputs.x_error_norm
        dx_norm = inputs.dx_error_norm
        return (min(1.0, max(-1.0, float(x_norm))) if _finite(x_norm) else 0.0,
                min(1.0, max(-1.0, float(dx_norm))) if _finite(dx_norm) else 0.0)

    def _warn(self, count: int, message: str, *args: object) -> None:
        """Log the 1st, 10th, 100th, ... occurrence of one kind of problem, with its count."""
        if count > 0 and 10 ** int(math.log10(count)) == count:
            self._log.warning(message + ' (occurrence %d)', *args, count)
