"""Overshoot and settling definitions on signals with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boomstab_sim.core.metrics import command_events, end_stop_flags, event_metrics


def test_event_names_follow_command_changes() -> None:
    events = command_events([0.0, 2.0, 5.0, 10.0, 12.0, 13.0, 14.0],
                            [0.0, 1.0, 0.0, -1.0, 0.0, 0.5, 0.2])
    assert [(e.name, e.t_s) for e in events] == [
        ('extend_start', 2.0), ('extend_stop', 5.0), ('retract_start', 10.0),
        ('retract_stop', 12.0), ('extend_start', 13.0), ('step', 14.0)]


def test_damped_oscillation() -> None:
    dt = 1e-3
    t = np.arange(0, 4.0 + dt / 2, dt)
    sigma, omega, level, amplitude = 3.0, 2 * math.pi * 10, 80e5, 40e5
    signal = np.where(t < 1.0, 50e5,
                      level + amplitude * np.exp(-sigma * (t - 1.0)) * np.cos(omega * (t - 1.0)))
    events = command_events([0.0, 1.0], [0.0, 1.0])
    (metric,) = event_metrics(t, signal, events, end_time_s=4.0)
    assert metric.name == 'extend_start'
    assert metric.p_final_pa == pytest.approx(level, rel=1e-4)
    assert metric.p_before_pa == 50e5
    assert metric.level_changes
    # P1 starts at 50 bar and settles at 80 bar: only the excursion above 80 bar (the first
    # peak, +40 bar = 50 % of 80) counts; the dip to 40 bar at the start of the ring lies on
    # the near side and is not an overshoot.
    assert metric.overshoot_pct == pytest.approx(50.0, rel=1e-3)
    assert metric.overshoot_step_pct == pytest.approx(40e5 / 30e5 * 100.0, rel=1e-3)
    assert metric.overshoot_level_pct == pytest.approx(50.0, rel=1e-3)
    # envelope amplitude*exp(-sigma*T) falls below 5 % of level at T = ln(10)/sigma = 0.768 s;
    # the last exit is at the last peak above the band, within one half period of that.
    assert 0.768 - 0.05 < metric.settling_time_s <= 0.768 + 1e-3


def test_window_ends_at_next_event_and_bad_input() -> None:
    t = np.arange(0, 2.0, 1e-3)
    signal = np.where(t < 1.0, 10e5, 20e5)
    events = command_events([0.0, 0.5, 1.0], [0.0, 1.0, 0.0])
    first, second = event_metrics(t, signal, events, end_time_s=2.0)
    assert first.window_end_s == 1.0
    assert first.overshoot_pct == 0.0
    assert first.settling_time_s == 0.0
    assert second.p_final_pa == pytest.approx(20e5)
    with pytest.raises(ValueError, match='non-finite'):
        event_metrics(t, np.full_like(t, np.nan), events)
    with pytest.raises(ValueError, match='band'):
        event_metrics(t, signal, events, band=0.0)
    with pytest.raises(ValueError, match='level_change'):
        event_metrics(t, signal, events, level_change=1.5)


def test_monotonic_rise_scores_zero_and_the_level_reading_does_not() -> None:
    dt = 1e-3
    t = np.arange(0, 3.0 + dt / 2, dt)
    # 42 -> 76 bar through a first-order rise (no excursion beyond the final value)
    signal = np.where(t < 1.0, 42e5, 76e5 - 34e5 * np.exp(-(t - 1.0) / 0.05))
    (metric,) = event_metrics(t, signal, command_events([0.0, 1.0], [0.0, 1.0]),
                              end_time_s=3.0)
    # (the tail mean lies a hair below the last samples: floating-point noise only)
    assert metric.overshoot_pct == pytest.approx(0.0, abs=1e-9)
    assert metric.overshoot_step_pct == pytest.approx(0.0, abs=1e-9)
    # the earlier reading counted the step itself: 34/76 = 44.7 %
    assert metric.overshoot_level_pct == pytest.approx(34.0 / 76.0 * 100.0, rel=1e-3)
    # 5 % band around 76 bar: 34 exp(-T/0.05) = 3.8 at T = 0.05 ln(34/3.8) = 0.1096 s
    assert metric.settling_time_s == pytest.approx(0.05 * math.log(34.0 / 3.8), abs=2e-3)


def test_falling_step_counts_the_undershoot_below_the_final_value() -> None:
    dt = 1e-3
    t = np.arange(0, 3.0 + dt / 2, dt)
    level, amp = 40e5, 20e5
    # 100 -> 40 bar, ringing: the first extreme is 40 - 20 = 20 bar (far side, 50 % of 40);
    # the rebound above 40 bar lies on the near side and does not count.
    signal = np.where(t < 1.0, 100e5,
                      level - amp * np.exp(-2.0 * (t - 1.0)) * np.sin(2 * math.pi * 5 * (t - 1.0)))
    (metric,) = event_metrics(t, signal, command_events([0.0, 1.0], [0.0, -1.0]),
                              end_time_s=3.0)
    p_final = metric.p_final_pa
    assert p_final == pytest.approx(level, rel=1e-3)
    peak = float(np.max(p_final - signal[t >= 1.0]))
    assert metric.overshoot_pct == pytest.approx(peak / p_final * 100.0, rel=1e-9)
    assert 40.0 < metric.overshoot_pct < 50.0
    assert metric.overshoot_step_pct == pytest.approx(
        peak / (100e5 - p_final) * 100.0, rel=1e-9)


def test_event_that_keeps_its_level_is_two_sided() -> None:
    dt = 1e-3
    t = np.arange(0, 3.0 + dt / 2, dt)
    level = 76e5
    # a stop: the level stays at 76 bar and rings +-26 bar about it, first swing downward
    ring = 26e5 * np.exp(-4.0 * (t - 1.0)) * np.sin(2 * math.pi * 15 * (t - 1.0))
    signal = np.where(t < 1.0, level, level - ring)
    _, metric = event_metrics(t, signal, command_events([0.0, 1.0], [1.0, 0.0]),
                              end_time_s=3.0)
    assert metric.name == 'extend_stop'
    assert not metric.level_changes
    expected = float(np.max(np.abs(signal[t >= 1.0] - metric.p_final_pa))) / metric.p_final_pa
    assert metric.overshoot_pct == pytest.approx(expected * 100.0, rel=1e-9)
    assert metric.overshoot_pct > 25.0
    assert math.isnan(metric.overshoot_step_pct)
    assert metric.overshoot_level_pct == metric.overshoot_pct


# ------------------------------------------------------------------------ end-stop events
def test_end_stop_flags_recognise_a_landing_on_the_stop() -> None:
    """A retraction that reaches x = 0 before its stop is an end-stop event; one that stops
    short of it is not; an extension from x = 0 is an ordinary start."""
    t = np.arange(0.0, 10.0, 1e-3)
    # Extends 0 -> 0.2 m over 1-3 s, holds, retracts to 0 by 6 s, the command stops at 7 s.
    x = np.interp(t, [0.0, 1.0, 3.0, 4.0, 6.0, 10.0], [0.0, 0.0, 0.2, 0.2, 0.0, 0.0])
    events = command_events([0.0, 1.0, 3.0, 4.0, 7.0], [0.0, 0.5, 0.0, -0.5, 0.0])
    assert [e.name for e in events] == ['extend_start', 'extend_stop', 'retract_start',
                                        'retract_stop']
    assert end_stop_flags(t, x, events, stroke_m=0.325) == [False, False, False, True]
    # Stopped 5 mm short of the stop: a Table 6 event.
    short = np.maximum(x, 5e-3)
    assert end_stop_flags(t, short, events, stroke_m=0.325)[3] is False
    # A retraction commanded while the cylinder sits at 0 drives into the stop.
    into = command_events([0.0, 1.0, 2.0], [0.0, -0.5, 0.0])
    assert end_stop_flags(t, np.zeros_like(t), into, stroke_m=0.325) == [True, True]


def test_end_stop_flags_reject_bad_input() -> None:
    t = np.arange(0.0, 1.0, 1e-3)
    events = command_events([0.0, 0.5], [0.0, 0.5])
    with pytest.raises(ValueError, match='position'):
        end_stop_flags(t, np.zeros(3), events, stroke_m=0.325)
    with pytest.raises(ValueError, match='stroke_m'):
        end_stop_flags(t, np.zeros_like(t), events, stroke_m=0.0)
    with pytest.raises(ValueError, match='margin_m'):
        end_stop_flags(t, np.zeros_like(t), events, stroke_m=0.325, margin_m=0.0)
