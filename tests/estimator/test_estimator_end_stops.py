"""End stops recognised from the fed port's stall at the relief bound the position drift.

Synthetic inputs check the rule (stall at the relief, spool open that way, ``x_hat`` near that
end, held for the confirm time; ``x_error`` does not see the re-referencing); a run of the
shipped plant with an estimator whose ``Q_max`` is 3 % low checks it on the real signature.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

from boomstab_estimator.core import Estimator, EstimatorParams, load_estimator_params
from boomstab_lab.closed_loop import run_closed_loop
from boomstab_lab.estimator_study import Operator
from boomstab_sim.core.params import load_plant_params
from boomstab_sim.core.run_record import RunRecord
from boomstab_sim.core.scenario import CommandStep, Scenario

DT = 1e-3  # s, 1 kHz
ATM = 101325.0  # Pa


def _stall(params: EstimatorParams, *, direction: int, seconds: float = 0.2) -> list:
    """The fed port at the relief (the pump's flow over it), the spool open ``direction``."""
    stalled = ATM + params.relief_setting_pa + params.relief_override_pa
    drained = ATM + 0.3e5  # the return port at tank: nothing flows out
    p_we, p_wr = (stalled, drained) if direction > 0 else (drained, stalled)
    est = Estimator(params)
    return [est.update(k * DT, p_we, p_wr, float(direction), float(direction))
            for k in range(round(seconds / DT) + 1)]


@pytest.mark.parametrize(('direction', 'start', 'end'), [(1, 0.305, 0.325), (-1, 0.02, 0.0)],
                         ids=['extension', 'retraction'])
def test_stall_at_the_relief_near_an_end_puts_x_hat_on_it(direction, start, end):
    params = EstimatorParams(initial_position_m=start)
    outs = _stall(params, direction=direction, seconds=0.3)
    confirm = round(params.end_stop_confirm_time_s / DT)
    # Not before the stall has lasted the confirm time, then on the end for good.
    assert abs(outs[confirm - 5].x_hat - start) < 2e-3
    assert outs[confirm + 5].x_hat == end
    assert outs[-1].x_hat == end
    # The re-referencing is not boom motion: x_error is the one without it.
    plain = _stall(dataclasses.replace(params, end_stop_recognition=False), direction=direction,
                   seconds=0.3)
    assert max(abs(a.x_error - b.x_error) for a, b in zip(outs, plain, strict=True)) < 1e-5


def test_stall_far_from_the_end_is_not_taken_for_the_stop():
    # A boom blocked mid-stroke (x_hat 40 mm off the end, beyond the 30 mm window) stalls
    # at the relief too: the position is not moved.
    params = EstimatorParams(initial_position_m=0.285)
    outs = _stall(params, direction=1)
    assert abs(outs[-1].x_hat - 0.285) < 2e-3


def test_fed_port_at_the_relief_with_outflow_is_not_the_stop():
    # A retraction start: the rod port at the relief while the piston-side CBV opens, but oil
    # leaves the piston side (the return port 10 bar above tank): the boom moves.
    params = EstimatorParams(initial_position_m=0.02)
    est = Estimator(params)
    stalled = ATM + params.relief_setting_pa + params.relief_override_pa
    for k in range(301):
        out = est.update(k * DT, ATM + 10e5, stalled, -1.0, -1.0)
    assert est.end_stops_recognised == 0
    assert out.x_hat > 0.0


def test_recognition_off_leaves_the_flow_integral():
    params = EstimatorParams(initial_position_m=0.305, end_stop_recognition=False)
    outs = _stall(params, direction=1)
    assert abs(outs[-1].x_hat - 0.305) < 2e-3


def test_end_stop_settings_are_validated():
    with pytest.raises(ValueError, match='end_stop_margin_pa'):
        EstimatorParams(end_stop_margin_pa=200e5)
    with pytest.raises(ValueError, match='end_stop_window_m'):
        EstimatorParams(end_stop_window_m=0.2)
    with pytest.raises(ValueError, match='end_stop_recognition'):
        EstimatorParams(end_stop_recognition=1)  # type: ignore[arg-type]


# Full extension onto the stop (held 1 s against it), stop, full retraction onto the other.
TO_BOTH_STOPS = Scenario(name='both_end_stops', duration_s=12.0, command=(
    CommandStep(t=0.0, u=0.0), CommandStep(t=0.5, u=1.0), CommandStep(t=6.0, u=0.0),
    CommandStep(t=7.0, u=-1.0), CommandStep(t=11.0, u=0.0)))


@functools.cache
def _run(recognition: bool) -> RunRecord:
    params = load_estimator_params()
    params = dataclasses.replace(params, valve_max_flow_m3s=0.97 * params.valve_max_flow_m3s,
                                 end_stop_recognition=recognition)
    return run_closed_loop(TO_BOTH_STOPS, plant_params=load_plant_params(),
                           estimator=Estimator(params))


@pytest.mark.parametrize('t_check', [6.9, 11.9], ids=['after_extension', 'after_retraction'])
def test_shipped_plant_end_stops_remove_a_flow_error(t_check):
    # Q_max 3 % low: 13 mm behind on the extension stop from the flow integral alone.
    k = round(t_check / DT)
    without = _run(False)
    with_ = _run(True)
    error_without = without.estimator['x_hat'][k] - without.signals['position'][k]
    error_with = with_.estimator['x_hat'][k] - with_.signals['position'][k]
    if t_check < 7.0:
        assert error_without < -5e-3, error_without
    assert abs(error_with) < 0.5e-3, error_with


def test_shipped_plant_end_stop_leaves_x_error_alone():
    # x_error (what the controller acts on) with and without the re-referencing: the same
    # up to the high-passed tail of the flow error.
    with_ = _run(True).estimator['x_error']
    without = _run(False).estimator['x_error']
    assert np.max(np.abs(with_ - without)) < 0.5e-3


def test_operator_drives_onto_the_stops_when_asked():
    operator = Operator(seed=3, stroke_m=0.325, end_stop_share=1.0)
    assert operator.command(5.0, 0.1) > 0.0  # far end from 0.1 m: full extension
    assert operator.command(5.1, 0.3245) > 0.0  # on the stop: keeps pressing 0.3-1 s
    assert operator.command(6.2, 0.325) == 0.0
    with pytest.raises(ValueError, match='end_stop_share'):
        Operator(seed=3, stroke_m=0.325, end_stop_share=1.5)


def test_operator_without_end_stops_keeps_its_seeded_sequence():
    # end_stop_share=0 draws no extra random numbers: the sequence of the drift table.
    plain = Operator(seed=5, stroke_m=0.325)
    zero = Operator(seed=5, stroke_m=0.325, end_stop_share=0.0)
    x = 0.01
    for k in range(20000):
        t = k * 0.01
        a, b = plain.command(t, x), zero.command(t, x)
        assert a == b
        x = min(max(x + 0.001 * a, 0.0), 0.325)
