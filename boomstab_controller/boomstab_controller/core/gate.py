"""The correction's gate: where the oscillation is, by the estimator's mode and x_error itself.

One control step of the gate is :func:`gate_step`, a plain function of floats and ints on an
explicit state ``(gain, since_s, envelope_m, last_mode)`` (no objects, no globals), so that it
can be compiled as it stands. The controller multiplies its correction by the returned gain
(docs/controller.md, *The gate*):

- **at rest** (``REST``) the gain goes to 0: nothing oscillates, a correction could only move
  the boom or pump oil into the chambers the counterbalance valves hold;
- **in motion** (``EXTENSION``, ``RETRACTION``) it goes to 1, but only ``extend_delay_s`` /
  ``retract_delay_s`` after the motion began: at the start of lowering, x_error reads the
  rod-side compression while the piston-side counterbalance valve is still shut, and a
  correction there slows the pilot's build-up (issue 19: the valve cracks 39 ms later);
- **in a stop** (``STOP_AFTER_EXTENSION``, ``STOP_AFTER_RETRACTION``) it stays at 1 while the
  stop rings and goes to 0 once the ring has died: once the envelope of |x_error| (a peak hold
  decaying with ``envelope_time_s``) has stayed below ``ring_threshold_m``, or at the latest
  ``stop_max_s`` after the stop; a correction held on after that only pumps pressure through
  the check valves into the trapped chambers;
- the gain moves at most ``dt / fade_s`` per step (a linear fade over ``fade_s``): bumpless;
- an unknown mode (``MODE_UNKNOWN``, the estimate carries none) leaves the gain at 1: the PD
  as written.
"""

from __future__ import annotations

import math
from typing import Final

__all__ = [
    'GATE_INITIAL',
    'MODE_EXTENSION',
    'MODE_REST',
    'MODE_RETRACTION',
    'MODE_STOP_AFTER_EXTENSION',
    'MODE_STOP_AFTER_RETRACTION',
    'MODE_UNKNOWN',
    'gate_step',
]

# The estimator's modes, as boomstab_msgs/Estimate carries them (its constants; the estimator's
# EstimatorMode has the same values, tests/controller/test_gate.py holds them equal).
MODE_UNKNOWN: Final = -1
MODE_REST: Final = 0
MODE_EXTENSION: Final = 1
MODE_RETRACTION: Final = 2
MODE_STOP_AFTER_EXTENSION: Final = 3
MODE_STOP_AFTER_RETRACTION: Final = 4

#: The gate's state before the first step: closed (at rest), no time in a mode, no ring, no mode.
GATE_INITIAL: Final = (0.0, 0.0, 0.0, MODE_UNKNOWN)


def gate_step(  # noqa: PLR0917 (plain positionals: compilable as is)
        gain: float, since_s: float, envelope_m: float, last_mode: int, mode: int,
        x_error: float, dt: float, extend_delay_s: float, retract_delay_s: float,
        fade_s: float, ring_threshold_m: float, stop_max_s: float,
        envelope_time_s: float) -> tuple[float, float, float, int]:
    """One step of the gate.

    Args:
        gain: The gate's gain at the previous step, in [0, 1].
        since_s: Time spent in ``last_mode`` up to the previous step (s).
        envelope_m: The envelope of |x_error| at the previous step (m).
        last_mode: The estimator's mode at the previous step (``MODE_*``).
        mode: The estimator's mode now (``MODE_*``; ``MODE_UNKNOWN``: none given).
        x_error: The high-passed position error now (m).
        dt: Time since the previous step (s, >= 0; 0 on the first).
        extend_delay_s: The gate stays shut this long into an extension (s).
        retract_delay_s: The gate stays shut this long into a retraction (s).
        fade_s: Time the gain takes from 0 to 1 or back (s, > 0).
        ring_threshold_m: In a stop, the ring has died once the envelope is below this (m).
        stop_max_s: In a stop, the gate shuts at the latest this long after it (s).
        envelope_time_s: Decay time of the envelope's peak hold (s, > 0); a stop's ring is
            judged only after this long in the stop.

    Returns:
        ``(gain, since_s, envelope_m, mode)``: the gain to apply now and the new state.
    """
    step = dt if dt > 0.0 else 0.0
    envelope = max(abs(x_error), envelope_m * math.exp(-step / envelope_time_s))
    if mode == MODE_UNKNOWN:
        return 1.0, 0.0, envelope, mode
    since = since_s + step if mode == last_mode else 0.0
    # Where the gain heads for in this mode (one function, no calls: compilable as it stands).
    target = 0.0  # MODE_REST and anything else the estimator may add
    if mode == MODE_EXTENSION:
        target = 1.0 if since >= extend_delay_s else 0.0
    elif mode == MODE_RETRACTION:
        target = 1.0 if since >= retract_delay_s else 0.0
    elif mode in (MODE_STOP_AFTER_EXTENSION, MODE_STOP_AFTER_RETRACTION):
        ring_died = since >= envelope_time_s and envelope < ring_threshold_m
        target = 0.0 if since >= stop_max_s or ring_died else 1.0
    rate = step / fade_s
    gain = min(target, gain + rate) if target > gain else max(target, gain - rate)
    return gain, since, envelope, mode
