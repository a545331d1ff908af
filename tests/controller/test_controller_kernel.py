"""The controller's compiled kernel against the plain-Python run of the same source."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from boomstab_controller.core import Controller, ControllerInput, ControllerParams
from boomstab_controller.core import kernel as kn
from boomstab_controller.core.inference import FuzzyGainScheduler, normalised_gains_reference
from boomstab_controller.core.supervision import SensorMonitor, SupervisionParams

MODES = ('off', 'pd', 'fuzzy_pd', 'pressure_feedback')


def _inputs(seed: int, n: int = 3000) -> list[tuple[float, float, ControllerInput | None]]:
    """(t, u_operator, inputs): a ringing error, a stale and a missing stretch, a NaN."""
    rng = np.random.default_rng(seed)
    rows: list[tuple[float, float, ControllerInput | None]] = []
    for k in range(n):
        t = k * 1e-3
        ring = math.exp(-2.0 * t) * math.sin(100.0 * t)
        x_error = 2e-3 * ring + 1e-5 * rng.standard_normal()
        dx_error = 0.2 * ring + 1e-3 * rng.standard_normal()
        stamp = t - 0.02 if 1200 <= k < 1210 else t  # stale for 10 steps
        inputs: ControllerInput | None = ControllerInput(
            t=stamp, x_error=x_error, dx_error=dx_error,
            x_error_norm=float(np.clip(x_error / 2.5e-3, -1, 1)),
            dx_error_norm=float(np.clip(dx_error / 0.1, -1, 1)),
            p_chamber_piston=80e5 + 10e5 * ring, p_chamber_rod=20e5 - 5e5 * ring)
        if 2000 <= k < 2005:
            inputs = None
        if k == 2500:
            inputs = dataclasses.replace(inputs, p_chamber_rod=math.nan)  # type: ignore[type-var]
        u_operator = 0.8 if k < 1500 else -0.6
        rows.append((t, u_operator, inputs))
    return rows


@pytest.mark.parametrize('mode', MODES)
@pytest.mark.parametrize('lowpass', [0.0, 200.0])
def test_compiled_kernel_equals_plain_python_run(mode, lowpass):
    params = ControllerParams(mode=mode, kp_min=-50.0, kp_max=-300.0, kd_min=-1.0,
                              kd_max=-8.0, kp_fixed=-200.0, kd_fixed=-3.0,
                              command_headroom=0.9, correction_limit=0.3,
                              correction_lowpass_rad_s=lowpass)
    rows = _inputs(1)
    compiled = Controller(params)
    plain = Controller(params, compiled=False)
    outputs = [(compiled.update(*row), plain.update(*row)) for row in rows]
    assert all(a == b for a, b in outputs)
    assert compiled.diagnostics() == plain.diagnostics()
    if mode != 'off':
        assert compiled.diagnostics().fallback_updates >= 15
        corrections = [a.correction for a, _ in outputs if not a.fallback]
        assert max(abs(c) for c in corrections) > 1e-3  # the correction acts


def test_state_snapshot_restores_the_run():
    params = ControllerParams(mode='pressure_feedback', correction_lowpass_rad_s=100.0)
    rows = _inputs(2)
    whole = Controller(params)
    for row in rows[:1000]:
        whole.update(*row)
    snapshot = whole.state()
    rest = [whole.update(*row) for row in rows[1000:]]
    resumed = Controller(params).with_state(snapshot)
    assert [resumed.update(*row) for row in rows[1000:]] == rest
    assert resumed.diagnostics() == whole.diagnostics()
    with pytest.raises(ValueError, match='state'):
        Controller(params).with_state(np.zeros(2))


def test_kernel_gains_equal_the_reference_rule_loop():
    k = FuzzyGainScheduler().constants  # the shipped rule base, packed for the kernel
    for x in np.linspace(-1.2, 1.2, 37):
        for dx in np.linspace(-1.2, 1.2, 41):
            ours = kn.normalised_gains(float(x), float(dx), k)
            assert ours == pytest.approx(normalised_gains_reference(float(x), float(dx)),
                                         abs=1e-12)


def test_exact_sum_is_math_fsum():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        values = rng.normal(60e5, 2e5, size=int(rng.integers(1, 40)))
        values[rng.random(values.size) < 0.1] *= -1e-3
        assert kn.exact_sum(values, 0, values.size) == math.fsum(values)
    assert kn.exact_sum(np.array([1.0, 1e100, 1.0, -1e100]), 0, 4) == 2.0


def test_sensor_tests_compiled_equal_plain():
    """Both ports' tests, compiled and plain, on readings that trip every test."""
    params = SupervisionParams()
    rng = np.random.default_rng(3)
    compiled, plain = SensorMonitor(params), SensorMonitor(params, compiled=False)
    seen = set()
    for k in range(6000):
        base = 30e5 + 1e5 * math.sin(k * 1e-3)
        extend = base + 0.6e5 * rng.standard_normal()
        retract = 10e5 + 0.6e5 * rng.standard_normal()
        if 1000 <= k < 1020:
            retract = 12e5  # stuck
        if k == 2000:
            extend += 50e5  # a jump
        if 3000 <= k < 3100:
            extend += 20e5 * rng.standard_normal()  # noise burst
        if k >= 4000:
            retract = 10e5 + 5000.0 * (k - 4000)  # drift while the valve is closed
        u_valve = 0.5 if k < 3500 else 0.0
        pressures = (None if k == 2500 else extend, retract)
        a = compiled.check(pressures, u_valve, step=k)
        b = plain.check(pressures, u_valve, step=k)
        assert a == b, k
        seen.add(a)
    assert {'sensor_jump', 'sensor_stuck', 'sensor_noise', 'sensor_drift',
            'sensor_missing'} <= seen
