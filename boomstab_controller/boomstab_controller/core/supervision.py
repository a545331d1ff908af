"""Input supervision around the controller: fallback, bumpless return, sensor plausibility.

:class:`SupervisedController` wraps :class:`~boomstab_controller.core.controller.Controller`
(whose own checks stay: missing, stale, degraded, non-finite) and decides once per control
step whether the inputs are usable. When they are not, the valve gets the conventional command
(``clip(command_headroom * u_operator)``, the machine without the stabiliser) at that very step;
once the inputs have been usable for ``resume_after_s`` the correction is blended back in
linearly over ``resume_blend_s``, so the valve command never jumps by more than
``|correction| * control_period_s / resume_blend_s`` per step on the return.

The tests, each evaluated every step (``SensorMonitor``):

- **age**: the newest estimate is older than ``max_input_age_s`` (one control period);
- **rejected**: the estimate's ``rejected_samples`` counter rose on consecutive steps
  (``rejected_run_samples``; ``rejected_noise_run_samples`` where every rejected reading lies
  less than ``rejected_noise_depth_pa`` below the range floor: a port at the tank in noise);
- **non-finite** work-port reading, or none this step (a sensor dropout);
- **jump**: a reading moved more than ``max_step_pa`` in one period;
- **noise**: the RMS of a reading's second difference over ``noise_window_samples`` exceeds
  ``noise_rms_pa``;
- **stuck**: a reading repeated bit for bit ``stuck_samples`` times while the valve was open;
- **drift at rest**: with the valve closed for ``rest_settle_s``, a port's mean leaves the
  first-order relaxation envelope of :func:`rest_envelope`.

Every threshold, the healthy maximum it was set from and what it cannot see:
``docs/faults.md`` ("The sensor tests").

A sensor test that fails keeps the inputs unusable until the sensor has passed every test for
``resume_after_s``; the reason is kept as ``fallback_reason`` (``sensor_jump``, ...). The hold
and the blend are for a *return*: before the controller has first controlled (no estimate yet
at start-up) it engages at the first usable step.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from . import kernel as kn
from .controller import Controller, ControllerInput, ControllerOutput

__all__ = [
    'SUPERVISION_REASONS',
    'SensorMonitor',
    'SupervisedController',
    'SupervisionParams',
]

#: Reasons the supervision adds to the controller's own ``FALLBACK_REASONS``.
SUPERVISION_REASONS: Final = ('stale', 'rejected_sample', 'sensor_missing', 'sensor_non_finite',
                              'sensor_jump', 'sensor_noise', 'sensor_stuck', 'sensor_drift',
                              'resuming')


@dataclass(frozen=True, kw_only=True)
class SupervisionParams:
    """Thresholds of the input supervision (units and sources beside each)."""

    control_period_s: float = 1e-3  # s, the nodes' control_period_s (seed Section 7: 1 kHz)
    max_input_age_s: float = 1e-3  # s, one period: the 2nd step without an estimate falls back
    resume_after_s: float = 0.05  # s, good inputs before control returns (~1 boom period)
    resume_blend_s: float = 0.02  # s, linear blend of the correction on return (reasoning)
    max_step_pa: float = 10.0e5  # Pa per period, healthy max 5.59 bar/ms (measured)
    noise_window_samples: int = 20  # samples, 20 ms at 1 kHz (reasoning)
    # Pa, RMS 2nd difference: 1.5 x the training suite's healthy maximum under the transducer
    # model, 3.14 bar (train_paper_light_noisy, off and fuzzy_pd; 0.38 bar without noise, paper);
    # white 0.625 bar noise alone exceeds it less than 2e-5 times per hour (Chernoff bound)
    noise_rms_pa: float = 4.7e5
    stuck_samples: int = 10  # samples of identical reading while the valve is open; healthy max 1
    stuck_valve_min: float = 0.05  # valve fraction counted as open (reasoning: 5 % flow)
    rest_settle_s: float = 1.0  # s closed before the rest test; Table 6 settles within 0.84 s
    rest_valve_max: float = 0.01  # valve fraction counted as closed (estimator's valve_deadband)
    rest_window_samples: int = 20  # samples averaged (20 ms): 0.625 bar noise -> 0.14 bar std
    # Pa, allowance around the envelope: 2 x the largest excursion of a 20-sample mean from its
    # p0 at tank-pressure rests (pure transducer noise), 0.69 bar on the training suite, rounded up
    rest_band_pa: float = 1.5e5
    # Pa abs, lowest leak equilibrium: the tank the centre leakage vents to (plant yaml
    # tank_pressure_abs_pa, a vented reservoir)
    rest_p_eq_low_pa: float = 101325.0
    # Pa abs, highest leak equilibrium: 1.2 x the highest healthy windowed mean at rest on the
    # training suite (65.3 bar, train_three_quarter_heavy, off, after the retraction stop)
    rest_p_eq_high_pa: float = 78.4e5
    # s, shortest relaxation time constant: 0.5 x the longest one the training suite's rests
    # admit with the band and p_eq_high above (4.81 s falling, 5.58 s rising, both
    # train_three_quarter_heavy, off)
    rest_tau_min_s: float = 2.4
    rejected_run_samples: int = 3  # consecutive rejected samples: unusable (2 periods late)
    # Pa abs, the estimator's range floor (estimator_node.yaml p_work_valid_min_abs_pa, -1 bar
    # gauge): a reading below it is rejected
    p_work_valid_min_abs_pa: float = 1325.0
    # Pa, a rejection whose lowest reading is below the floor by less than this is the
    # transducer's noise at the range floor (a port at the tank): deepest healthy reading on the
    # training suite 1.24 bar below the floor (train_paper_light_noisy), 2.4 x margin; 3 bar is
    # 6.4 sigma of 0.625 bar below the tank, so a deeper one comes < 2e-5 times per hour
    rejected_noise_depth_pa: float = 3.0e5
    # samples, consecutive noise-floor rejections that fall back: longest healthy run on the
    # training suite 4 (2.5 x margin); with both ports at the tank each step is rejected with
    # probability 0.107 (0.625 bar noise, floor 1.6 sigma below the tank), so a run of 10 comes
    # 6.1e-4 times per hour (design: < 1e-3 per hour); the estimator's own degraded_after_samples
    # (10) flags the same run
    rejected_noise_run_samples: int = 10

    def __post_init__(self) -> None:
        for name in ('control_period_s', 'max_input_age_s', 'max_step_pa', 'noise_rms_pa',
                     'rest_band_pa', 'stuck_valve_min', 'rest_valve_max', 'rest_p_eq_low_pa',
                     'rest_p_eq_high_pa', 'rest_tau_min_s', 'rejected_noise_depth_pa'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name}: must be finite and > 0, got {value!r}')
        for name in ('resume_after_s', 'resume_blend_s', 'rest_settle_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'{name}: must be finite and >= 0, got {value!r}')
        if self.rejected_run_samples < 1:
            raise ValueError(f'rejected_run_samples: must be >= 1, got '
                             f'{self.rejected_run_samples!r}')
        if self.rejected_noise_run_samples < self.rejected_run_samples:
            raise ValueError(f'rejected_noise_run_samples: must be >= rejected_run_samples '
                             f'({self.rejected_run_samples!r}), got '
                             f'{self.rejected_noise_run_samples!r}')
        if not (math.isfinite(self.p_work_valid_min_abs_pa)
                and self.p_work_valid_min_abs_pa >= 0):
            raise ValueError(f'p_work_valid_min_abs_pa: must be finite and >= 0, got '
                             f'{self.p_work_valid_min_abs_pa!r}')
        for name in ('noise_window_samples', 'stuck_samples'):
            if getattr(self, name) < 2:
                raise ValueError(f'{name}: must be >= 2, got {getattr(self, name)!r}')
        if self.rest_window_samples < 1:
            raise ValueError(f'rest_window_samples: must be >= 1, got '
                             f'{self.rest_window_samples!r}')
        if self.rest_p_eq_high_pa <= self.rest_p_eq_low_pa:
            raise ValueError(f'rest_p_eq_high_pa: must be > rest_p_eq_low_pa '
                             f'({self.rest_p_eq_low_pa!r}), got {self.rest_p_eq_high_pa!r}')

    def steps(self, seconds: float) -> int:
        """A duration in whole control periods."""
        return round(seconds / self.control_period_s)


def rest_envelope(t_s: float, p0_pa: float, params: SupervisionParams) -> tuple[float, float]:
    """The band a healthy port's windowed mean stays in, ``t_s`` after the rest test armed.

    The port may only relax first-order from its mean at arming ``p0_pa`` toward a leak
    equilibrium in [``rest_p_eq_low_pa``, ``rest_p_eq_high_pa``] with a time constant no
    shorter than ``rest_tau_min_s``, give or take ``rest_band_pa``::

        upper = max(p0, p_eq_high - (p_eq_high - p0) exp(-t / tau_min)) + band
        lower = min(p0, p_eq_low + (p0 - p_eq_low) exp(-t / tau_min)) - band

    Args:
        t_s: Time since the first full window of the rest (s, >= 0).
        p0_pa: The windowed mean then (Pa abs).
        params: The thresholds.

    Returns:
        ``(lower, upper)`` in Pa abs.
    """
    p = params
    lower, upper = kn.rest_envelope_bounds(t_s, p0_pa, p.rest_tau_min_s, p.rest_p_eq_low_pa,
                                           p.rest_p_eq_high_pa, p.rest_band_pa)
    return float(lower), float(upper)


def sensor_constants(params: SupervisionParams) -> npt.NDArray[np.float64]:
    """The sensor tests' constants array (``kernel.Q_*``) for these thresholds."""
    q = np.zeros(kn.N_SENSOR_CONSTANTS)
    q[kn.Q_MAX_STEP] = params.max_step_pa
    q[kn.Q_STUCK_SAMPLES] = params.stuck_samples
    q[kn.Q_NOISE_WINDOW] = params.noise_window_samples
    q[kn.Q_NOISE_RMS] = params.noise_rms_pa
    q[kn.Q_REST_WINDOW] = params.rest_window_samples
    q[kn.Q_PERIOD] = params.control_period_s
    q[kn.Q_REST_TAU_MIN] = params.rest_tau_min_s
    q[kn.Q_REST_P_EQ_LOW] = params.rest_p_eq_low_pa
    q[kn.Q_REST_P_EQ_HIGH] = params.rest_p_eq_high_pa
    q[kn.Q_REST_BAND] = params.rest_band_pa
    return q


_SENSOR_REASONS: Final = {kn.SENSOR_OK: None, kn.SENSOR_JUMP: 'sensor_jump',
                          kn.SENSOR_STUCK: 'sensor_stuck', kn.SENSOR_NOISE: 'sensor_noise',
                          kn.SENSOR_DRIFT: 'sensor_drift'}


class _PortMonitor:
    """The plausibility tests of one work-port transducer (:func:`.kernel.sensor_port_check`).

    Args:
        params: The thresholds.
        compiled: Run the compiled kernel; False runs the same source plain.
    """

    def __init__(self, params: SupervisionParams, *, compiled: bool = True) -> None:
        self._q = sensor_constants(params)
        self._m = kn.sensor_port_state(self._q)
        self._compiled = compiled

    def restart(self) -> None:
        """Forget the history (the next reading does not follow the last one)."""
        kn.sensor_port_restart(self._m)

    def check(self, reading: float | None, *, valve_open: bool, at_rest: bool) -> str | None:
        if reading is None:
            self.restart()
            return 'sensor_missing'
        if not math.isfinite(reading):
            self.restart()
            return 'sensor_non_finite'
        check = kn.sensor_port_check if self._compiled else kn.sensor_port_check_py
        return _SENSOR_REASONS[check(self._m, self._q, float(reading), valve_open, at_rest)]


class SensorMonitor:
    """Both work-port transducers' plausibility tests (see the module docstring).

    Args:
        params: The thresholds.
    """

    def __init__(self, params: SupervisionParams, *, compiled: bool = True) -> None:
        self._params = params
        self._ports = (_PortMonitor(params, compiled=compiled),
                       _PortMonitor(params, compiled=compiled))
        self._closed_steps = 0
        self._step: int | None = None

    def check(self, pressures: tuple[float | None, float | None],
              u_valve_previous: float, *, step: int | None = None) -> str | None:
        """The first failed test of this step's readings, or ``None`` (call once per step).

        Args:
            pressures: This step's (P_we, P_wr) readings, Pa abs; ``None`` where none came.
            u_valve_previous: The valve command held over the last period (the one that made
                these readings).
            step: The readings' step index; when it does not follow the last one checked
                (samples skipped, as in real time under load), the history restarts, so the
                jump, noise, stuck and rest tests never compare samples that are not adjacent.
        """
        p = self._params
        if step is not None:
            if self._step is not None and step != self._step + 1:
                for port in self._ports:
                    port.restart()
                self._closed_steps = 0
            self._step = step
        closed = abs(u_valve_previous) <= p.rest_valve_max
        self._closed_steps = self._closed_steps + 1 if closed else 0
        at_rest = self._closed_steps > p.steps(p.rest_settle_s)
        valve_open = abs(u_valve_previous) > p.stuck_valve_min
        reasons = [port.check(reading, valve_open=valve_open, at_rest=at_rest)
                   for port, reading in zip(self._ports, pressures, strict=True)]
        return next((r for r in reasons if r is not None), None)


@dataclass(frozen=True, kw_only=True)
class SupervisionDiagnostics:
    """Counters of the supervision.

    Attributes:
        unusable_steps: Steps whose inputs were unusable (conventional command sent).
        entries: Transitions from control into fallback.
        by_reason: Unusable steps per first reason (:data:`SUPERVISION_REASONS` and the core's).
        first_unusable_t: Time of the first unusable step (s), NaN if none.
        max_resume_step: Largest change of the valve command between two steps during a
            blend back into control (valve fraction).
    """

    unusable_steps: int
    entries: int
    by_reason: dict[str, int]
    first_unusable_t: float
    max_resume_step: float


class SupervisedController:
    """A controller whose inputs are supervised (see the module docstring).

    Args:
        controller: The controller core (its own fallback checks still apply).
        params: Supervision thresholds; default :class:`SupervisionParams` ().
    """

    def __init__(self, controller: Controller, params: SupervisionParams | None = None) -> None:
        self.controller = controller
        self.params = params if params is not None else SupervisionParams()
        self.reset()

    def reset(self) -> None:
        """Forget the history and the counters."""
        self._monitor = SensorMonitor(self.params,
                                      compiled=getattr(self.controller, 'compiled', True))
        self._rejected: int | None = None
        self._rejected_run = 0
        self._rejected_run_hard = False  # the run has a rejection not explained by floor noise
        self._u_valve = 0.0
        self._good_steps = 0
        self._was_unusable = False
        self._engaged = False  # has controlled at least once
        self._falling = False  # the last step was unusable
        self._blend_step = 0
        self._unusable_steps = 0
        self._entries = 0
        self._by_reason: dict[str, int] = {}
        self._first_unusable_t = math.nan
        self._max_resume_step = 0.0
        self._last_reason = ''
        self.controller.reset()

    @property
    def reason(self) -> str:
        """The reason of the last unusable step ('' while controlling)."""
        return self._last_reason

    def diagnostics(self) -> SupervisionDiagnostics:
        """A snapshot of the counters."""
        return SupervisionDiagnostics(
            unusable_steps=self._unusable_steps, entries=self._entries,
            by_reason=dict(self._by_reason), first_unusable_t=self._first_unusable_t,
            max_resume_step=self._max_resume_step)

    def update(self, t: float, u_operator: float, inputs: ControllerInput | None, *,
               rejected_samples: int | None = None,
               pressures: tuple[float | None, float | None] | None = None) -> ControllerOutput:
        """One control step.

        Args:
            t: Update time (s).
            u_operator: The operator's command.
            inputs: The newest estimate delivered (``None`` if none yet).
            rejected_samples: That estimate's ``rejected_samples`` counter (``None``: unknown).
            pressures: This step's work-port readings (``None``: do not run the sensor tests).

        Returns:
            The controller's output, the conventional one while the inputs are unusable, or a
            blend of the two on the return to control; ``u_valve`` always in [-1, 1].
        """
        p = self.params
        reason = self._input_reason(t, inputs, rejected_samples, pressures)
        if pressures is not None:
            step = round(t / p.control_period_s) if math.isfinite(t) else None
            sensor = self._monitor.check(pressures, self._u_valve, step=step)
            reason = reason or sensor
        output = self.controller.update(t, u_operator, inputs)
        if reason is None and output.fallback:
            reason = output.fallback_reason or 'missing'
        if reason is not None:
            self._good_steps = 0
            self._blend_step = 0
            return self._unusable(t, u_operator, reason)
        self._good_steps += 1
        if self._was_unusable and self._good_steps <= p.steps(p.resume_after_s):
            return self._unusable(t, u_operator, 'resuming', count_entry=False)
        blend_steps = p.steps(p.resume_blend_s)
        if self._was_unusable and self._blend_step < blend_steps:
            self._blend_step += 1
            weight = self._blend_step / blend_steps
            conventional = self._conventional(t, u_operator)
            u_valve = min(1.0, max(-1.0, conventional.u_valve
                                   + weight * (output.u_valve - conventional.u_valve)))
            output = dataclasses.replace(output, u_valve=u_valve,
                                         correction=weight * output.correction)
            self._max_resume_step = max(self._max_resume_step, abs(u_valve - self._u_valve))
            if self._blend_step == blend_steps:
                self._was_unusable = False
        else:
            self._was_unusable = False
        self._last_reason = ''
        self._engaged = True
        self._falling = False
        self._u_valve = output.u_valve
        return output

    def _input_reason(self, t: float, inputs: ControllerInput | None,
                      rejected_samples: int | None,
                      pressures: tuple[float | None, float | None] | None) -> str | None:
        p = self.params
        reason: str | None = None
        if inputs is not None and math.isfinite(inputs.t) and math.isfinite(t) and (
                t - inputs.t > p.max_input_age_s * (1 + 1e-9)):
            reason = 'stale'
        if rejected_samples is not None:
            rose = self._rejected is not None and rejected_samples > self._rejected
            if rose:
                self._rejected_run += 1
                self._rejected_run_hard = (self._rejected_run_hard
                                           or not self._floor_noise(pressures))
            else:
                self._rejected_run = 0
                self._rejected_run_hard = False
            limit = (p.rejected_run_samples if self._rejected_run_hard
                     else p.rejected_noise_run_samples)
            if self._rejected_run >= limit:
                reason = reason or 'rejected_sample'
            self._rejected = rejected_samples
        return reason

    def _floor_noise(self, pressures: tuple[float | None, float | None] | None) -> bool:
        """Whether this step's rejection is the transducer's noise at the range floor.

        That is: both readings known and finite, and the lowest below the estimator's floor by
        less than ``rejected_noise_depth_pa`` (what a port at the tank reads now and then). Any
        other rejection (a reading far below the floor, or one rejected for another reason)
        counts on the short ``rejected_run_samples``.
        """
        p = self.params
        if pressures is None or any(r is None or not math.isfinite(r) for r in pressures):
            return False
        lowest = min(r for r in pressures if r is not None)
        return (p.p_work_valid_min_abs_pa - p.rejected_noise_depth_pa
                <= lowest < p.p_work_valid_min_abs_pa)

    def _conventional(self, t: float, u_operator: float) -> ControllerOutput:
        """What the machine without the stabiliser would command (the core's fallback)."""
        core = self.controller
        headroom = core.params.command_headroom
        u_used = 0.0 if not math.isfinite(u_operator) else min(1.0, max(-1.0, u_operator))
        return ControllerOutput(t=t, u_valve=min(1.0, max(-1.0, headroom * u_used)),
                                u_operator=u_used, kp=0.0, kd=0.0, correction=0.0,
                                x_error_norm=0.0, dx_error_norm=0.0, fallback=True,
                                fallback_reason='')

    def _unusable(self, t: float, u_operator: float, reason: str, *,
                  count_entry: bool = True) -> ControllerOutput:
        output = dataclasses.replace(self._conventional(t, u_operator), fallback_reason=reason)
        self._unusable_steps += 1
        self._by_reason[reason] = self._by_reason.get(reason, 0) + 1
        if count_entry and not self._falling:
            self._entries += 1
            if math.isnan(self._first_unusable_t):
                self._first_unusable_t = t
        self._falling = True
        self._was_unusable = self._engaged  # a return needs the hold and blend
        self._last_reason = reason
        self._u_valve = output.u_valve
        return output
