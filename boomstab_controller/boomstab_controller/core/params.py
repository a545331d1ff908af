"""Parameters of the controller core, as ``controller_node`` loads them from its YAML file.

Units: gains act on the estimator's physical high-passed error ``x_error`` (m) and its derivative
``dx_error`` (m/s) and produce a valve fraction, so ``kp`` is in 1/m and ``kd`` in s/m. The
shipped values in ``boomstab_controller/config/controller_node.yaml`` are the same as the
defaults here; each carries its source there.

Sign convention: ``x_error = x_ideal - x_hat`` (seed Section 4.3) and a positive valve command
extends the cylinder. The gain ranges carry their sign: a range ``[kp_min, kp_max]`` may be
negative (``kp_min = 0, kp_max = -100`` is valid) but may not change sign, and "big" (K' = 1)
is the end with the larger magnitude, ``|kp_max| >= |kp_min|``. Negative gains are the default
because on a flow-controlled valve the prototype in shared/notes/feasibility.md found damping only
with negative Kd (and Kp): the lagged D term then acts as negative load-pressure (acceleration)
feedback, while the seed's positive gains removed damping.

To sweep, derive variants with ``dataclasses.replace(params, kd_max=-5.0)``; every variant is
validated again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Final

from boomstab_middleware.paramfile import load_dataclass, shipped_config_path

__all__ = [
    'CONTROLLER_MODES',
    'CORRECTING_MODES',
    'NODE_NAME',
    'ControllerParams',
    'default_params_path',
    'load_controller_params',
]

#: Operating modes: the conventional system, fixed-gain PD, fuzzy gain-scheduled PD (seed §5),
#: and high-passed load-pressure feedback (the classic active damping baseline).
CONTROLLER_MODES: Final = ('off', 'pd', 'fuzzy_pd', 'pressure_feedback')
#: The modes that correct the operator's command: all but ``'off'``.
CORRECTING_MODES: Final = tuple(mode for mode in CONTROLLER_MODES if mode != 'off')

#: The node whose ``ros__parameters`` section holds these parameters.
NODE_NAME: Final = 'controller_node'

_PACKAGE: Final = 'boomstab_controller'


def _check_range(name_min: str, k_min: float, name_max: str, k_max: float) -> None:
    if k_min * k_max < 0.0:
        raise ValueError(
            f'{name_max}: must have the same sign as {name_min} (or one of them be 0), '
            f'got {name_min}={k_min}, {name_max}={k_max}')
    if abs(k_max) < abs(k_min):
        raise ValueError(
            f'{name_max}: its magnitude is the "big" end of the range and must be at least '
            f'|{name_min}|, got {name_min}={k_min}, {name_max}={k_max}')


@dataclass(frozen=True, kw_only=True)
class ControllerParams:
    """Controller parameters (frozen; derive variants with :func:`dataclasses.replace`).

    Attributes:
        mode: ``'off'`` (u_valve = headroom * u_operator), ``'pd'`` (fixed gains),
            ``'fuzzy_pd'`` (gains scheduled by the Tables 3-4 rule base) or
            ``'pressure_feedback'`` (high-passed load pressure into the valve command).
        kp_min: Kp at K'_p = 0, 1/m (valve fraction per m of x_error), signed.
        kp_max: Kp at K'_p = 1, 1/m, signed, ``|kp_max| >= |kp_min|``.
        kd_min: Kd at K'_d = 0, s/m (valve fraction per m/s of dx_error), signed.
        kd_max: Kd at K'_d = 1, s/m, signed, ``|kd_max| >= |kd_min|``.
        kp_fixed: Kp of mode ``'pd'``, 1/m.
        kd_fixed: Kd of mode ``'pd'``, s/m.
        command_headroom: Fraction of the valve the operator's 100 % maps to, in (0, 1]: the
            machine's operator mapping. It applies in every mode, ``off`` and fallback
            included, so every mode runs the same machine; nothing resizes the valve.
        correction_limit: Largest |correction| the PD may add, valve fraction in (0, 2].
        stale_timeout_s: Inputs whose time stamp differs from the update time by more than
            this (s) are stale and the controller falls back to the operator's command.
        x_error_norm_scale: The fuzzy scheduler sees ``clip(scale * x_error_norm, -1, 1)``
            (1 = the estimator's normalisation ranges; > 1 narrows them).
        dx_error_norm_scale: The same for ``dx_error_norm``.
        pressure_feedback_gain: Mode ``pressure_feedback``: valve fraction per Pa of
            high-passed load pressure (1/Pa, signed; -3e-7 is -0.03 per bar).
        pressure_feedback_corner_rad_s: Corner of its first-order high-pass (rad/s).
        load_pressure_area_ratio: A2/A1 in the load pressure ``P1 - (A2/A1) P2`` (-).
        correction_lowpass_rad_s: Corner of a first-order low-pass on the correction of every
            controlled mode (rad/s; 0 = none): keeps transducer noise out of the valve.
        gate_enabled: Gate the correction by the estimator's mode and x_error (:mod:`.gate`,
            every controlled mode); false: the correction as the law computes it.
        gate_extend_delay_s: The gate stays shut this long into an extension (s).
        gate_retract_delay_s: The gate stays shut this long into a retraction (s).
        gate_fade_s: Time the gate's gain takes from 0 to 1 or back (s, > 0).
        gate_ring_threshold_m: In a stop the gate shuts once the envelope of |x_error| is below
            this (m).
        gate_stop_max_s: In a stop the gate shuts at the latest this long after it (s).
        gate_envelope_time_s: Decay time of the |x_error| envelope's peak hold (s, > 0).
    """

    mode: str = 'fuzzy_pd'
    kp_min: float = 0.0  # 1/m, feasibility.md: fuzzy PD prototype range 0..-100 /m
    kp_max: float = -100.0  # 1/m, feasibility.md: best fuzzy PD prototype, Kp -100 /m
    kd_min: float = 0.0  # s/m, feasibility.md: fuzzy PD prototype range 0..-10 s/m
    kd_max: float = -10.0  # s/m, feasibility.md: best fuzzy PD prototype, Kd -10 s/m
    kp_fixed: float = 0.0  # 1/m, feasibility.md: best fixed PD names only Kd (so Kp = 0)
    kd_fixed: float = -3.0  # s/m, feasibility.md: best fixed PD prototype, Kd -3 s/m
    command_headroom: float = 1.0  # -, 1 = the seed's scheme; prototype 0.7-0.9 gave authority
    correction_limit: float = 1.0  # -, valve fraction; 1 = no limit beyond the valve's range
    stale_timeout_s: float = 0.005  # s, 5 control periods of 1 ms (~27 deg of a 96 rad/s mode)
    x_error_norm_scale: float = 1.0  # -, 1 = the estimator's data-driven ranges (seed §5)
    dx_error_norm_scale: float = 1.0  # -, 1 = the estimator's data-driven ranges (seed §5)
    pressure_feedback_gain: float = -3e-7  # 1/Pa, feasibility.md: 0.03 per bar prototype
    pressure_feedback_corner_rad_s: float = 50.0  # rad/s, feasibility.md: 50 rad/s prototype
    load_pressure_area_ratio: float = 0.75  # -, seed Table 2: (50^2 - 25^2) / 50^2 mm^2
    correction_lowpass_rad_s: float = 0.0  # rad/s, 0 = no filter (the seed's law as written)
    gate_enabled: bool = True  # -, docs/controller.md (The gate): issue 19
    gate_extend_delay_s: float = 0.0  # s, no valve to wait for when lifting (reasoning)
    gate_retract_delay_s: float = 0.2  # s, piston-side CBV cracks 0.19 s into lowering (issue 19)
    gate_fade_s: float = 0.01  # s, paper case: cost 64.09 at 0.01 s, 70.74 at 0.05 s (tuning.md)
    gate_ring_threshold_m: float = 2e-4  # m, x_error of a died ring (docs/controller.md)
    gate_stop_max_s: float = 0.15  # s, P2 before the next start +9.9 % (limit 10 %) (tuning.md)
    gate_envelope_time_s: float = 0.05  # s, holds a peak across a half period (31 ms) (reasoning)

    def __post_init__(self) -> None:
        if self.mode not in CONTROLLER_MODES:
            raise ValueError(f'mode: must be one of {", ".join(CONTROLLER_MODES)}, '
                             f'got {self.mode!r}')
        for field in fields(self):
            value = getattr(self, field.name)
            if field.name != 'mode' and not (isinstance(value, (int, float))
                                             and math.isfinite(value)):
                raise ValueError(f'{field.name}: must be a finite number, got {value!r}')
        _check_range('kp_min', self.kp_min, 'kp_max', self.kp_max)
        _check_range('kd_min', self.kd_min, 'kd_max', self.kd_max)
        if not 0.0 < self.command_headroom <= 1.0:
            raise ValueError(
                f'command_headroom: must be in (0, 1], got {self.command_headroom}')
        if not 0.0 < self.correction_limit <= 2.0:
            raise ValueError(
                f'correction_limit: must be in (0, 2], got {self.correction_limit}')
        for name in ('x_error_norm_scale', 'dx_error_norm_scale'):
            if not 0.0 < getattr(self, name) <= 100.0:
                raise ValueError(f'{name}: must be in (0, 100], got {getattr(self, name)}')
        if self.pressure_feedback_corner_rad_s <= 0.0:
            raise ValueError('pressure_feedback_corner_rad_s: must be positive, got '
                             f'{self.pressure_feedback_corner_rad_s}')
        if self.correction_lowpass_rad_s < 0.0:
            raise ValueError('correction_lowpass_rad_s: must be >= 0 (0 = none), got '
                             f'{self.correction_lowpass_rad_s}')
        if not 0.0 < self.load_pressure_area_ratio <= 1.0:
            raise ValueError('load_pressure_area_ratio: must be in (0, 1], got '
                             f'{self.load_pressure_area_ratio}')
        if self.stale_timeout_s <= 0.0:
            raise ValueError(f'stale_timeout_s: must be positive, got {self.stale_timeout_s}')
        for name in ('gate_extend_delay_s', 'gate_retract_delay_s', 'gate_ring_threshold_m',
                     'gate_stop_max_s'):
            if getattr(self, name) < 0.0:
                raise ValueError(f'{name}: must be >= 0, got {getattr(self, name)}')
        for name in ('gate_fade_s', 'gate_envelope_time_s'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name}: must be > 0, got {getattr(self, name)}')


def default_params_path() -> Path:
    """The shipped ``controller_node.yaml``: source tree, ament install space or pip share.

    Raises:
        ConfigError: None of those places has the file.
    """
    return shipped_config_path(_PACKAGE, f'{NODE_NAME}.yaml',
                               source_package_dir=Path(__file__).resolve().parents[2])


def load_controller_params(path: str | Path | None = None) -> ControllerParams:
    """Load :class:`ControllerParams` from a ROS 2 parameter file (node ``controller_node``).

    Args:
        path: The YAML file; default the shipped ``config/controller_node.yaml``.

    Raises:
        ConfigError: Unreadable or malformed file, unknown key, or a value the parameters
            reject (the message names the key).
    """
    return load_dataclass(ControllerParams, path if path is not None else default_params_path(),
                          NODE_NAME)
