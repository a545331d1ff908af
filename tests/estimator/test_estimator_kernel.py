"""The estimator's compiled kernel against the plain-Python run of the same source.

Inputs: the shipped plant driven open loop through an extension, a stop, a retraction and a
stop (its measured work-port pressures), with a valve command that differs from the
operator's by a small correction, and a few bad samples the input checks reject.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from boomstab_estimator.core import Estimator, load_estimator_params
from boomstab_estimator.core import kernel as kn
from boomstab_estimator.core.estimator import pack_constants
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.plant import Plant

DT = 1e-3


def _operator(t: float) -> float:
    if 0.2 <= t < 1.2:
        return 0.6
    if 2.0 <= t < 3.0:
        return -0.6
    return 0.0


@pytest.fixture(scope='module')
def inputs() -> list[tuple[float, float, float, float, float]]:
    """(t, P_we, P_wr, u_operator, u_valve) of 4 s of plant, with three bad samples."""
    plant = Plant(load_plant_params())
    rows = []
    for k in range(4000):
        t = k * DT
        sample = plant.sample()
        u_operator = _operator(t)
        u_valve = min(max(u_operator + 0.05 * math.sin(90.0 * t), -1.0), 1.0)
        rows.append((t, sample.p_work_extend, sample.p_work_retract, u_operator, u_valve))
        plant.advance(u_valve, DT)
    rows[1500] = (rows[1500][0], math.nan, *rows[1500][2:])
    rows[2500] = (rows[2500][0], 1e9, *rows[2500][2:])  # out of the valid range
    rows[3000] = (rows[2999][0] - DT, *rows[3000][1:])  # time runs backwards
    return rows


def _run(estimator: Estimator, rows: list[tuple[float, ...]]) -> list[tuple[object, ...]]:
    return [dataclasses.astuple(estimator.update(*row)) for row in rows]


def test_compiled_kernel_equals_plain_python_run(inputs):
    params = load_estimator_params()
    compiled = _run(Estimator(params), inputs)
    plain = _run(Estimator(params, compiled=False), inputs)
    assert len(compiled) == len(plain) == len(inputs)
    modes = {row[1] for row in compiled}
    assert len(modes) >= 4, f'the trace must visit the modes, saw {modes}'
    assert compiled[1500][-1] == 1 and compiled[3000][-1] == 3  # the rejected samples
    mismatches = [k for k, (a, b) in enumerate(zip(compiled, plain, strict=True)) if a != b]
    assert not mismatches, f'first mismatch at sample {mismatches[0]}: ' \
        f'{compiled[mismatches[0]]} != {plain[mismatches[0]]}'


def test_state_snapshot_restores_the_run(inputs):
    params = load_estimator_params()
    whole = Estimator(params)
    first = _run(whole, inputs[:2200])
    snapshot = whole.state()
    rest = _run(whole, inputs[2200:])
    resumed = Estimator(params).with_state(snapshot)
    assert _run(resumed, inputs[2200:]) == rest
    assert first[-1][0] == pytest.approx(inputs[2199][0])
    # The snapshot is a copy: running on did not change it.
    assert np.array_equal(snapshot, Estimator(params).with_state(snapshot).state(),
                          equal_nan=True)
    with pytest.raises(ValueError, match='state'):
        Estimator(params).with_state(np.zeros(3))


def _residual_scipy(p, p_previous, gain, inflow, p_work, p_pilot, k, crack, span, line_r):
    return kn.build_up_residual(p, p_previous, gain, inflow, p_work, p_pilot, k, crack, span,
                                line_r)


@pytest.mark.parametrize('seed', range(5))
def test_brent_root_matches_scipy_brentq_at_the_stated_tolerance(seed):
    rng = np.random.default_rng(seed)
    k = pack_constants(load_estimator_params())
    for _ in range(200):
        p_previous = rng.uniform(2e5, 250e5)
        p_work = rng.uniform(1e5, 200e5)
        p_pilot = rng.uniform(1e5, 150e5)
        inflow = rng.uniform(-2e-4, 2e-4)
        gain = 1e-3 * 1.2e9 / rng.uniform(5e-5, 8e-4)
        crack, span, line_r = k[kn.K_CRACK_PISTON], k[kn.K_SPAN_PISTON], k[kn.K_LINE_R_EXTEND]
        args = (p_previous, gain, inflow, p_work, p_pilot, k, crack, span, line_r)
        start = max(p_previous, k[kn.K_FLOOR])
        explicit = max(start - _residual_scipy(start, *args), k[kn.K_FLOOR])
        if explicit == start or (_residual_scipy(start, *args) < 0) == (
                _residual_scipy(explicit, *args) < 0):
            continue
        low, high = min(start, explicit), max(start, explicit)
        ours = kn.brent_root(low, high, *args)
        theirs = brentq(_residual_scipy, low, high, args=args, xtol=kn.BUILD_UP_XTOL_PA)
        assert ours == theirs
        # Within the stated tolerance of the root: the residual changes sign across it.
        step = kn.BUILD_UP_XTOL_PA + kn.BRENT_RTOL * abs(ours)
        assert (_residual_scipy(ours - step, *args) <= 0.0
                <= _residual_scipy(ours + step, *args))


def test_x_ideal_command_source(inputs):
    """'operator' integrates the operator's command; 'valve' the valve command sent."""
    base = load_estimator_params()
    operator_run = _run(Estimator(base), inputs)
    valve_params = dataclasses.replace(base, x_ideal_command_source='valve')
    valve_run = _run(Estimator(valve_params), inputs)
    x_ideal = 6
    # Same u_valve == u_operator inputs give the same x_ideal whichever the source.
    same = [(t, pe, pr, u, u) for t, pe, pr, u, _ in inputs[:1000]]
    assert _run(Estimator(base), same) == _run(Estimator(valve_params), same)
    # With the correction in the valve command they differ, by the integral of the
    # correction through the nominal spool: well above rounding.
    gap = max(abs(a[x_ideal] - b[x_ideal]) for a, b in zip(operator_run, valve_run,
                                                            strict=True))
    assert gap > 1e-5
    # The operator source ignores the valve command altogether.
    other_valve = [(t, pe, pr, u, -v) for t, pe, pr, u, v in inputs]
    assert [row[x_ideal] for row in _run(Estimator(base), other_valve)] == \
        [row[x_ideal] for row in operator_run]
    with pytest.raises(ValueError, match='x_ideal_command_source'):
        dataclasses.replace(base, x_ideal_command_source='spool')
