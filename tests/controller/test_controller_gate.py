"""The correction's gate (core/gate.py): by the estimator's mode and x_error, bumpless."""

from __future__ import annotations

import dataclasses
import itertools

import numba
import numpy as np
import pytest

from boomstab_controller.core import Controller, ControllerInput, ControllerParams
from boomstab_controller.core.gate import (
    GATE_INITIAL,
    MODE_EXTENSION,
    MODE_REST,
    MODE_RETRACTION,
    MODE_STOP_AFTER_EXTENSION,
    MODE_STOP_AFTER_RETRACTION,
    MODE_UNKNOWN,
    gate_step,
)
from boomstab_estimator.core.modes import EstimatorMode

DT = 1e-3
#: extend delay, retract delay, fade, ring threshold, stop max, envelope time
SETTINGS = (0.0, 0.2, 0.05, 2e-4, 0.5, 0.05)


def _run(modes_and_errors: list[tuple[int, float]], state: tuple[float, float, float, int]
         = GATE_INITIAL) -> list[float]:
    gains = []
    for mode, x_error in modes_and_errors:
        state = gate_step(*state, mode, x_error, DT, *SETTINGS)
        gains.append(state[0])
    return gains


def test_modes_are_the_estimators() -> None:
    assert (MODE_REST, MODE_EXTENSION, MODE_RETRACTION, MODE_STOP_AFTER_EXTENSION,
            MODE_STOP_AFTER_RETRACTION) == (
        EstimatorMode.REST, EstimatorMode.EXTENSION, EstimatorMode.RETRACTION,
        EstimatorMode.STOP_AFTER_EXTENSION, EstimatorMode.STOP_AFTER_RETRACTION)


def test_off_at_rest_and_fades_in_when_lifting() -> None:
    gains = _run([(MODE_REST, 1e-3)] * 200 + [(MODE_EXTENSION, 1e-3)] * 100)
    assert max(gains[:200]) == 0.0
    # Linear fade over 50 ms: half open after 25 steps, fully open after 50.
    assert gains[224] == pytest.approx(0.5, abs=1e-9)
    assert gains[249] == pytest.approx(1.0)
    steps = [abs(b - a) for a, b in itertools.pairwise(gains)]
    assert max(steps) <= DT / 0.05 + 1e-12  # bumpless


def test_shut_through_the_start_of_lowering() -> None:
    gains = _run([(MODE_REST, 0.0)] * 10 + [(MODE_RETRACTION, 1.5e-3)] * 400)
    start = 10
    assert max(gains[start:start + 200]) == 0.0  # 0.2 s: the pilot builds, the CBV opens
    assert gains[start + 200 + 60] == pytest.approx(1.0)


def test_a_stop_rings_open_then_shuts_once_the_ring_has_died() -> None:
    state = (1.0, 1.0, 1e-3, MODE_EXTENSION)
    ring = [(MODE_STOP_AFTER_EXTENSION, 1e-3 * (0.5 ** (k / 20.0))) for k in range(400)]
    gains = _run(ring, state)
    assert min(gains[:50]) == 1.0  # ringing: the correction acts
    # The envelope falls below 0.2 mm about 2.3 decay lengths in; the gate then fades out.
    died = next(k for k, g in enumerate(gains) if g < 1.0)
    assert 50 < died < 200
    assert gains[died + 50] == 0.0


def test_a_stop_that_keeps_ringing_shuts_at_the_latest_after_stop_max() -> None:
    state = (1.0, 1.0, 1e-3, MODE_RETRACTION)
    gains = _run([(MODE_STOP_AFTER_RETRACTION, 1e-3)] * 700, state)
    assert gains[498] == 1.0
    assert gains[499 + 50] == 0.0


def test_unknown_mode_leaves_the_law_as_written() -> None:
    assert _run([(MODE_UNKNOWN, 0.0)] * 3) == [1.0, 1.0, 1.0]


def _inputs(t: float, mode: int, x_error: float = 1e-3) -> ControllerInput:
    return ControllerInput(t=t, x_error=x_error, dx_error=0.0, x_error_norm=0.5,
                           dx_error_norm=0.0, mode=mode)


def test_controller_applies_the_gate_and_reopens_it_bumplessly_after_a_fallback() -> None:
    params = ControllerParams(mode='pd', kp_fixed=-100.0, kd_fixed=0.0)
    controller = Controller(params)
    at_rest = controller.update(0.0, 0.0, _inputs(0.0, MODE_REST))
    assert (at_rest.gate, at_rest.correction) == (0.0, 0.0)
    outputs = [controller.update(k * DT, 0.5, _inputs(k * DT, MODE_EXTENSION))
               for k in range(1, 80)]
    assert outputs[-1].gate == 1.0
    assert outputs[-1].correction == pytest.approx(-0.1)
    assert outputs[10].correction == pytest.approx(-0.1 * outputs[10].gate)
    lost = controller.update(0.08, 0.5, None)
    assert lost.fallback and lost.gate == 0.0
    back = controller.update(0.081, 0.5, _inputs(0.081, MODE_EXTENSION))
    assert back.gate == 0.0  # fades in again from shut
    ungated = Controller(dataclasses.replace(params, gate_enabled=False))
    assert ungated.update(0.0, 0.0, _inputs(0.0, MODE_REST)).correction == pytest.approx(-0.1)


def test_gate_settings_are_validated() -> None:
    with pytest.raises(ValueError, match='gate_fade_s'):
        ControllerParams(gate_fade_s=0.0)
    with pytest.raises(ValueError, match='gate_retract_delay_s'):
        ControllerParams(gate_retract_delay_s=-0.1)


def test_gate_step_compiles_as_it_stands_and_agrees_with_the_plain_function() -> None:
    """The kernels work may compile it with numba: it must need no change for that."""
    compiled = numba.njit(cache=False)(gate_step)
    rng = np.random.default_rng(19)
    plain_state = compiled_state = GATE_INITIAL
    for _ in range(2000):
        mode = int(rng.integers(-1, 5))
        x_error = float(rng.normal(0.0, 5e-4))
        plain_state = gate_step(*plain_state, mode, x_error, DT, *SETTINGS)
        compiled_state = compiled(*compiled_state, mode, x_error, DT, *SETTINGS)
        assert compiled_state == pytest.approx(plain_state, rel=1e-12, abs=1e-15)
