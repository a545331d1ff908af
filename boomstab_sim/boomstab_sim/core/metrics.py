"""Table 6 metrics: pressure overshoot and settling time after each command change.

Definitions (see docs/plant.md for why this reading of the seed's Table 6):

- the signal is the piston-side chamber pressure P1 as a gauge pressure (what the seed's
  chamber transducer 8.3 reads and Figure 15 plots);
- an event is every change of the operator's command; its window runs to the next event (or
  the end of the run);
- ``P_final`` is the mean of the signal over the last ``final_window_s`` (0.4 s) of the window;
  ``P_before`` is the signal's last sample before the event (where it starts from);
- overshoot (the Table 6 number, ``overshoot_pct``) = the largest excursion beyond ``P_final``
  on the far side from ``P_before``, ``max(0, max(s (P1 - P_final))) / P_final`` with
  ``s = sign(P_final - P_before)``, in percent; where the level does not change
  (``|P_final - P_before| < level_change * P_final``, ``level_change`` 0.05: the stops) it is
  ``max |P1 - P_final| / P_final``. A monotonic rise or fall to a new level scores 0;
- ``overshoot_step_pct`` = the same far-side excursion relative to the step,
  ``/ |P_final - P_before|`` (NaN where the level does not change);
- ``overshoot_level_pct`` = ``max |P1 - P_final| / P_final`` at every event, an earlier reading
  kept as a labelled extra only: at a level change it counts the step itself, so it is not an
  overshoot;
- settling time = time from the event to the last instant the signal is outside the band
  ``P_final * (1 +- band)`` (band 0.05), 0 if it never leaves it.

End-stop events (:func:`end_stop_flags`): an event at which the cylinder sits on one of its end
stops, pushed into it: a stop whose motion before it ended on that stop (the boom landed on the
stop before the command returned to zero), or a start that drives the cylinder into the stop it
rests on. Nothing moves there: the pressure transient is the stop's and the relief's, not the
boom's oscillation, so such an event is not a Table 6 event (the lab scores it apart).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = [
    'END_STOP_MARGIN_M',
    'CommandEvent',
    'EventMetric',
    'command_events',
    'end_stop_flags',
    'event_metrics',
]

Array = npt.NDArray[np.float64]

_EPS_COMMAND = 1e-12

#: A cylinder within this distance of an end of its stroke sits on that end stop (m).
#: Reasoning: the plant's steel stop (1e8 N/m, plant_node.yaml) under the largest load of the
#: suites (about 40 kN at x1.5) compresses by 0.4 mm; 1 mm is well clear of that and far below
#: any motion a Table 6 event needs (the paper's moves travel 50-300 mm).
END_STOP_MARGIN_M = 1e-3


@dataclass(frozen=True, kw_only=True)
class CommandEvent:
    """One change of the operator command."""

    name: str  # extend_start, extend_stop, retract_start, retract_stop or step
    t_s: float  # s, time of the change
    u_before: float  # command before the change, fraction of full scale
    u_after: float  # command after the change


@dataclass(frozen=True, kw_only=True)
class EventMetric:
    """Overshoot and settling after one command event."""

    name: str
    t_s: float  # s
    signal: str  # which pressure the metric was computed on
    overshoot_pct: float  # %, the Table 6 overshoot (beyond the final value, far side)
    settling_time_s: float  # s
    p_final_pa: float  # Pa gauge, the level the signal settles to
    window_end_s: float  # s, end of the evaluation window
    p_before_pa: float  # Pa gauge, the signal's last sample before the event
    level_changes: bool  # |P_final - P_before| >= level_change * |P_final|
    overshoot_step_pct: float  # %, far-side excursion / |P_final - P_before|; NaN if no change
    overshoot_level_pct: float  # %, max |P1 - P_final| / P_final (earlier reading, extra only)


def _event_name(u_before: float, u_after: float) -> str:
    if abs(u_before) <= _EPS_COMMAND and u_after > 0:
        return 'extend_start'
    if u_before > 0 and abs(u_after) <= _EPS_COMMAND:
        return 'extend_stop'
    if abs(u_before) <= _EPS_COMMAND and u_after < 0:
        return 'retract_start'
    if u_before < 0 and abs(u_after) <= _EPS_COMMAND:
        return 'retract_stop'
    return 'step'


def command_events(times: Sequence[float], values: Sequence[float]) -> list[CommandEvent]:
    """Events from a piecewise-constant command given as (time, value) steps.

    The command is 0 before the first step. Steps that do not change the value are skipped.
    """
    events: list[CommandEvent] = []
    current = 0.0
    for t, value in zip(times, values, strict=True):
        if abs(value - current) > _EPS_COMMAND:
            events.append(CommandEvent(
                name=_event_name(current, value), t_s=float(t), u_before=current,
                u_after=float(value)))
        current = float(value)
    return events


def event_metrics(
    t: Array,
    signal: Array,
    events: Sequence[CommandEvent],
    *,
    signal_name: str = 'p_chamber_piston',
    band: float = 0.05,
    final_window_s: float = 0.4,
    level_change: float = 0.05,
    end_time_s: float | None = None,
) -> list[EventMetric]:
    """Overshoot and settling time of ``signal`` after each event.

    Args:
        t: Sample times (s), ascending.
        signal: Signal samples (Pa gauge) at ``t``.
        events: Command events in time order.
        signal_name: Name written into the results.
        band: Relative settling band (0.05 = +-5 % of the final value).
        final_window_s: Length of the averaging window for the final value (s).
        level_change: Relative step below which an event counts as keeping its level
            (0.05 = 5 % of the final value); there the overshoot is two-sided.
        end_time_s: End of the last window; the last sample time when None.

    Raises:
        ValueError: Arrays of different length, non-finite samples, or a bad band/window.
    """
    t = np.asarray(t, dtype=np.float64)
    signal = np.asarray(signal, dtype=np.float64)
    if t.shape != signal.shape or t.ndim != 1:
        raise ValueError('signal: must be a 1-D array of the same length as t')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(signal))):
        raise ValueError('signal: contains non-finite samples')
    if not 0.0 < band < 1.0:
        raise ValueError('band: must lie in (0, 1)')
    if final_window_s <= 0:
        raise ValueError('final_window_s: must be > 0')
    if not 0.0 <= level_change < 1.0:
        raise ValueError('level_change: must lie in [0, 1)')
    end = float(t[-1]) if end_time_s is None else float(end_time_s)
    results: list[EventMetric] = []
    for index, event in enumerate(events):
        window_end = events[index + 1].t_s if index + 1 < len(events) else end
        in_window = (t >= event.t_s - 1e-12) & (t < window_end - 1e-12)
        if not np.any(in_window):
            continue
        t_win = t[in_window]
        s_win = signal[in_window]
        first = int(np.argmax(in_window))
        p_before = float(signal[first - 1]) if first > 0 else float(s_win[0])
        tail = t_win >= window_end - final_window_s - 1e-12
        p_final = float(np.mean(s_win[tail]))
        scale = abs(p_final)
        step = p_final - p_before
        level_changes = abs(step) >= level_change * scale
        if scale <= 0.0:
            overshoot = overshoot_level = float('inf')
            overshoot_step = float('nan')
            settling = float(t_win[-1] - event.t_s)
        else:
            deviation = np.abs(s_win - p_final)
            overshoot_level = float(np.max(deviation) / scale * 100.0)
            side = 1.0 if step >= 0.0 else -1.0
            beyond = max(0.0, float(np.max(side * (s_win - p_final))))
            overshoot = beyond / scale * 100.0 if level_changes else overshoot_level
            overshoot_step = (beyond / abs(step) * 100.0 if level_changes
                              else float('nan'))
            outside = np.nonzero(deviation > band * scale)[0]
            if outside.size == 0:
                settling = 0.0
            else:
                last = int(outside[-1])
                settling = float(t_win[min(last + 1, t_win.size - 1)] - event.t_s)
        results.append(EventMetric(
            name=event.name, t_s=event.t_s, signal=signal_name, overshoot_pct=overshoot,
            settling_time_s=settling, p_final_pa=p_final, window_end_s=window_end,
            p_before_pa=p_before, level_changes=bool(level_changes),
            overshoot_step_pct=overshoot_step, overshoot_level_pct=overshoot_level))
    return results


def end_stop_flags(
    t: Array,
    position: Array,
    events: Sequence[CommandEvent],
    *,
    stroke_m: float,
    margin_m: float = END_STOP_MARGIN_M,
) -> list[bool]:
    """Per event: whether the cylinder sits on an end stop, pushed into it, at the event.

    A stop (``extend_stop``, ``retract_stop``) is an end-stop event when the cylinder is within
    ``margin_m`` of the end its motion drove it to (the fully extended end for an extension,
    0 for a retraction) at the event time: it landed on the stop before the command returned to
    zero. A start is one when the command drives the cylinder into the stop it already sits on
    (an extension at the fully extended end, a retraction at 0). A ``step`` is one when the
    command keeps driving into the stop the cylinder sits on.

    Args:
        t: Sample times (s), ascending.
        position: Cylinder position (m, 0 = fully retracted) at ``t``.
        events: Command events in time order.
        stroke_m: The cylinder's stroke (m).
        margin_m: Distance from an end within which the cylinder sits on its stop (m).

    Raises:
        ValueError: Arrays of different length, non-finite samples, or a bad stroke or margin.
    """
    t = np.asarray(t, dtype=np.float64)
    position = np.asarray(position, dtype=np.float64)
    if t.shape != position.shape or t.ndim != 1 or t.size == 0:
        raise ValueError('position: must be a non-empty 1-D array of the same length as t')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(position))):
        raise ValueError('position: contains non-finite samples')
    if not (np.isfinite(stroke_m) and stroke_m > 0.0):
        raise ValueError(f'stroke_m: must be finite and > 0, got {stroke_m!r}')
    if not 0.0 < margin_m < stroke_m / 2:
        raise ValueError(f'margin_m: must lie in (0, stroke_m / 2), got {margin_m!r}')
    flags: list[bool] = []
    for event in events:
        index = min(int(np.searchsorted(t, event.t_s - 1e-12)), t.size - 1)
        x = float(position[index])
        at_extended = x >= stroke_m - margin_m
        at_retracted = x <= margin_m
        if event.name in ('extend_stop', 'extend_start'):
            flags.append(at_extended)
        elif event.name in ('retract_stop', 'retract_start'):
            flags.append(at_retracted)
        else:
            flags.append((event.u_after > 0.0 and at_extended)
                         or (event.u_after < 0.0 and at_retracted))
    return flags
