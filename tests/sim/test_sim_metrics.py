"""Overshoot and settling definitions on signals with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boomstab_sim.core.metrics import command_events, event_metrics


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
    assert metric.overshoot_pct == pytest.approx(50.0, rel=1e-3)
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
