from __future__ import annotations

import math

import numpy as np
import pytest

from boomstab_estimator.core.oscillation import ErrorFilter, ideal_velocity, normalise

A1 = math.pi / 4 * 0.05**2
A2 = math.pi / 4 * (0.05**2 - 0.025**2)


def test_ideal_velocity_is_eqs_35_36():
    kwargs = {'valve_max_flow_m3s': 1.9e-4, 'piston_area_m2': A1, 'rod_side_area_m2': A2}
    assert ideal_velocity(1.0, **kwargs) == pytest.approx(1.9e-4 / A1)
    assert ideal_velocity(-0.5, **kwargs) == pytest.approx(-0.5 * 1.9e-4 / A2)
    assert ideal_velocity(0.0, **kwargs) == 0.0
    assert ideal_velocity(3.0, **kwargs) == ideal_velocity(1.0, **kwargs)


def test_normalise_keeps_zero_and_clips():
    assert normalise(0.0, -2.0, 1.0) == 0.0
    assert normalise(1.0, -2.0, 1.0) == 1.0
    assert normalise(-1.0, -2.0, 1.0) == -0.5
    assert normalise(-5.0, -2.0, 1.0) == -1.0
    assert normalise(5.0, -2.0, 1.0) == 1.0


def run_filter(signal, dt, **kwargs):
    filt = ErrorFilter(highpass_cutoff_rad_s=20.0, derivative_cutoff_rad_s=300.0, **kwargs)
    out = np.array([filt.step(value, dt if k else 0.0) for k, value in enumerate(signal)])
    return out[:, 0], out[:, 1]


def test_second_order_highpass_removes_steps_and_ramps():
    dt = 1e-3
    t = np.arange(0.0, 3.0, dt)
    ramp = np.where(t > 0.5, 0.01 * (t - 0.5), 0.0)
    filtered, rate = run_filter(ramp, dt, highpass_order=2)
    assert abs(filtered[-1]) < 1e-7
    assert abs(rate[-1]) < 1e-6
    first, _ = run_filter(ramp, dt, highpass_order=1)
    assert first[-1] == pytest.approx(0.01 / 20.0, rel=1e-3)  # order 1 leaves slope / wc


def test_boom_mode_passes_and_the_derivative_has_the_right_amplitude():
    dt = 1e-3
    w = 100.0
    t = np.arange(0.0, 2.0, dt)
    sine = 1e-4 * np.sin(w * t)
    filtered, rate = run_filter(sine, dt, highpass_order=2)
    tail = t > 1.0
    gain = filtered[tail].max() / 1e-4
    expected = w**2 / math.sqrt((w**2 - 400.0) ** 2 + 2 * 400.0 * w**2)
    assert gain == pytest.approx(expected, rel=0.01)
    rate_gain = rate[tail].max() / (1e-4 * w)
    assert rate_gain == pytest.approx(expected * 300.0 / math.hypot(300.0, w), rel=0.02)


def test_constant_input_after_reset_gives_zero_output():
    filt = ErrorFilter(highpass_cutoff_rad_s=20.0, highpass_order=2, derivative_cutoff_rad_s=300.0)
    filt.reset(0.3)
    for _ in range(10):
        value, rate = filt.step(0.3, 1e-3)
        assert value == pytest.approx(0.0, abs=1e-12)
        assert rate == pytest.approx(0.0, abs=1e-9)


def test_filter_is_stable_for_a_long_step():
    filt = ErrorFilter(highpass_cutoff_rad_s=20.0, highpass_order=2, derivative_cutoff_rad_s=300.0)
    for value in (0.0, 1.0, 1.0, 1.0):
        out = filt.step(value, 5.0)
        assert all(math.isfinite(v) and abs(v) < 10 for v in out)
