"""The controller's compiled kernel against the plain-Python run of the same source."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from boomstab_controller.core import Controller, ControllerInput, ControllerParams
from boomstab_controller.core import kernel as kn
from boomstab_controller.core.inference import FuzzyGainScheduler, normalised_gains_reference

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
