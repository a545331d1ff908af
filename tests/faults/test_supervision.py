"""SupervisedController on its own: fallback at the step, resume hold, linear blend, bounds;
the drift-at-rest envelope of SensorMonitor on synthetic readings."""

from __future__ import annotations

import math
import random
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boomstab_controller.core import Controller, ControllerInput, load_controller_params
from boomstab_controller.core.supervision import (
    SensorMonitor,
    SupervisedController,
    SupervisionParams,
)

DT = 1e-3
PARAMS = replace(load_controller_params(), mode='pd', kp_fixed=0.0, kd_fixed=-3.0)


def _input(k: int, dx_error: float = 0.05) -> ControllerInput:
    return ControllerInput(t=k * DT, x_error=0.0, dx_error=dx_error, x_error_norm=0.0,
                           dx_error_norm=0.5)


def test_fallback_at_the_step_then_hold_then_linear_blend() -> None:
    sup = SupervisedController(Controller(PARAMS), SupervisionParams())
    pressures = (50e5, 20e5)
    outputs = []
    for k in range(200):
        reading = math.nan if k == 10 else pressures[0] + 1e3 * k
        outputs.append(sup.update(k * DT, 0.5, _input(k), pressures=(reading, pressures[1]
                                                                       + 1e3 * k)))
    conventional = PARAMS.command_headroom * 0.5
    correction = -3.0 * 0.05
    assert not outputs[9].fallback
    assert outputs[10].fallback and outputs[10].fallback_reason == 'sensor_non_finite'
    assert [o.fallback_reason for o in outputs[11:61]] == ['resuming'] * 50
    blend = [o.u_valve for o in outputs[61:81]]
    expected = [conventional + (i + 1) / 20 * correction for i in range(20)]
    assert max(abs(a - b) for a, b in zip(blend, expected, strict=True)) < 1e-12
    assert outputs[81].u_valve == outputs[9].u_valve
    assert math.isclose(sup.diagnostics().max_resume_step, abs(correction) / 20)


def test_estimate_older_than_one_period_falls_back_on_the_second_step() -> None:
    sup = SupervisedController(Controller(PARAMS), SupervisionParams())
    last = _input(5)
    assert not sup.update(5 * DT, 0.5, last).fallback
    assert not sup.update(6 * DT, 0.5, last).fallback  # one period old: usable
    out = sup.update(7 * DT, 0.5, last)
    assert out.fallback and out.fallback_reason == 'stale'


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.floats(), st.floats(), st.floats(), st.one_of(st.none(), st.floats()),
                          st.integers(0, 5)), min_size=1, max_size=40))
def test_valve_command_always_in_range(steps: list[tuple[float, float, float, float | None,
                                                         int]]) -> None:
    sup = SupervisedController(Controller(load_controller_params()), SupervisionParams())
    rejected = 0
    for k, (u_operator, x_error, dx_error, reading, more) in enumerate(steps):
        rejected += more
        inputs = ControllerInput(t=k * DT, x_error=x_error, dx_error=dx_error,
                                 x_error_norm=0.0, dx_error_norm=0.0)
        out = sup.update(k * DT, u_operator, inputs, rejected_samples=rejected,
                         pressures=(reading, 1e5))
        assert math.isfinite(out.u_valve) and -1.0 <= out.u_valve <= 1.0


SHIPPED = SupervisionParams()
# step of the first full rest window (the envelope's t = 0) with the valve closed from step 0:
# at rest from step settle (closed for more than settle steps), window full N - 1 steps later
P0_STEP = SHIPPED.steps(SHIPPED.rest_settle_s) + SHIPPED.rest_window_samples - 1


def _first_drift(reading_at: object, steps: int, *, other: float = 20e5) -> int | None:
    """First step SensorMonitor calls 'sensor_drift' on port 0 (valve closed throughout)."""
    monitor = SensorMonitor(SHIPPED)
    for k in range(steps):
        reason = monitor.check((reading_at(k), other), 0.0, step=k)  # type: ignore[operator]
        if reason is not None:
            assert reason == 'sensor_drift', (k, reason)
            return k
    return None


@pytest.mark.parametrize(('p_start', 'p_eq'), [(30e5, 70e5), (60e5, 101325.0), (45e5, 20e5),
                                                (1.0e5, 101325.0)])
def test_healthy_relaxation_at_tau_min_with_transducer_noise_passes(p_start: float,
                                                                    p_eq: float) -> None:
    noise = random.Random(7)
    tau = SHIPPED.rest_tau_min_s

    def reading(k: int) -> float:
        t = max(0, k - P0_STEP) * DT
        return p_eq + (p_start - p_eq) * math.exp(-t / tau) + noise.gauss(0.0, 0.625e5)

    assert _first_drift(reading, P0_STEP + 10_000) is None  # 10 s of rest


@pytest.mark.parametrize('p0', [60e5, 80e5])
def test_ramp_at_rest_is_found_at_the_step_the_envelope_gives(p0: float) -> None:
    rate = 10e5  # Pa/s, the drift case of fault_cases.py
    p = SHIPPED

    lag = (p.rest_window_samples - 1) / 2  # steps, a window mean of a ramp is its centre

    def reading(k: int) -> float:  # its window mean j steps after P0_STEP: p0 + rate j DT
        return p0 + rate * (k - P0_STEP + lag) * DT

    def upper(t: float) -> float:  # the envelope written out (module docstring)
        relaxed = p.rest_p_eq_high_pa - (p.rest_p_eq_high_pa - p0) * math.exp(
            -t / p.rest_tau_min_s)
        return max(p0, relaxed) + p.rest_band_pa

    expected = next(j for j in range(1, 100_000) if p0 + rate * j * DT > upper(j * DT) + 1.0)
    found = _first_drift(reading, P0_STEP + 100_000)
    assert found is not None
    assert found - P0_STEP in (expected - 1, expected)  # + 1.0 Pa: rounding of the mean
    if p0 >= p.rest_p_eq_high_pa:  # above every equilibrium: the band at the ramp's rate
        assert math.isclose((found - P0_STEP) * DT, p.rest_band_pa / rate, abs_tol=2 * DT)


def test_opening_the_valve_ends_the_rest() -> None:
    monitor = SensorMonitor(SHIPPED)
    for k in range(P0_STEP + 100):
        assert monitor.check((40e5, 20e5), 0.0, step=k) is None
    for j in range(1, 300):  # moving at 100 bar/s, 30 bar beyond the envelope: no rest test
        readings = (40e5 + 1e4 * j, 20e5 - 1e3 * j)
        assert monitor.check(readings, 0.5, step=P0_STEP + 100 + j) is None


@pytest.mark.parametrize('change', [{'rest_tau_min_s': 0.0}, {'rest_band_pa': math.nan},
                                    {'rest_p_eq_high_pa': 1e5}, {'rest_window_samples': 0}])
def test_bad_rest_parameters_are_a_value_error(change: dict[str, float]) -> None:
    with pytest.raises(ValueError, match=next(iter(change))):
        SupervisionParams(**change)  # type: ignore[arg-type]


def test_rest_measurement_recovers_the_time_constants_of_synthetic_relaxations() -> None:
    import numpy as np  # noqa: PLC0415

    from boomstab_lab.rest_envelope import (  # noqa: PLC0415
        envelope_slack,
        required_time_constants,
        rest_traces,
    )

    t = np.arange(6000) * DT
    relaxed = np.exp(-np.maximum(t - 1.0, 0.0) / 1.0), np.exp(-np.maximum(t - 1.0, 0.0) / 3.0)
    published = np.column_stack([70e5 - 40e5 * relaxed[0],  # rises 30 -> 70 bar, tau 1 s
                                 101325.0 + 50e5 * relaxed[1]])  # falls to the tank, tau 3 s
    u_valve = np.zeros(t.size)
    u_valve[:500] = 0.3  # closed from step 500: held closed over the steps after it
    traces = rest_traces(published, u_valve, SHIPPED)
    assert [tr.port for tr in traces] == ['extend', 'retract']
    armed = 500 + SHIPPED.steps(SHIPPED.rest_settle_s) + 1
    assert traces[0].start_step == armed + SHIPPED.rest_window_samples - 1
    tau_rise, tau_fall = required_time_constants(traces, p_eq_low_pa=101325.0,
                                                 p_eq_high_pa=70e5, band_pa=0.0)
    assert math.isclose(tau_rise, 1.0, rel_tol=1e-6)
    assert math.isclose(tau_fall, 3.0, rel_tol=1e-6)
    faster = replace(SHIPPED, rest_p_eq_high_pa=70e5, rest_tau_min_s=0.9, rest_band_pa=1.0)
    slower = replace(faster, rest_tau_min_s=1.1)
    assert envelope_slack(traces, faster) > 0 > envelope_slack(traces, slower)


FLOOR = SHIPPED.p_work_valid_min_abs_pa
P_TANK = 101325.0  # Pa abs, the plant's tank (plant_node.yaml tank_pressure_abs_pa)


def _first_rejected_fallback(readings: object, steps: int, *, params: SupervisionParams = SHIPPED,
                             with_pressures: bool = True) -> tuple[int, str] | None:
    """First fallback step and reason; the estimator's counter rises on out-of-range readings."""
    sup = SupervisedController(Controller(PARAMS), params)
    rejected = 0
    for k in range(steps):
        pressures = readings(k)  # type: ignore[operator]
        rejected += min(pressures) < FLOOR
        out = sup.update(k * DT, 0.0, _input(k, dx_error=0.0), rejected_samples=rejected,
                         pressures=pressures if with_pressures else None)
        if out.fallback and k > 0:
            return k, out.fallback_reason
    return None


def test_shipped_range_floor_is_the_estimators() -> None:
    from boomstab_estimator.core import load_estimator_params  # noqa: PLC0415

    assert SHIPPED.p_work_valid_min_abs_pa == load_estimator_params().p_work_valid_min_abs_pa


def _below_floor_from_step_5(depth_pa: float) -> object:
    def readings(k: int) -> tuple[float, float]:
        wiggle = 100.0 * (k % 2)  # Pa: a live transducer, never bit-for-bit repeated
        return (P_TANK + wiggle if k < 5 else FLOOR - depth_pa + wiggle, 20e5 + wiggle)
    return readings


@pytest.mark.parametrize(('depth_pa', 'with_pressures', 'run'), [
    (0.5e5, True, SHIPPED.rejected_noise_run_samples),  # the noise floor: the long run
    (SHIPPED.rejected_noise_depth_pa - 1e3, True, SHIPPED.rejected_noise_run_samples),
    (SHIPPED.rejected_noise_depth_pa + 1e3, True, SHIPPED.rejected_run_samples),  # deeper
    (0.5e5, False, SHIPPED.rejected_run_samples),  # readings unknown: the short run
])
def test_rejected_run_length_depends_on_how_far_below_the_floor(depth_pa: float,
                                                                with_pressures: bool,
                                                                run: int) -> None:
    first = _first_rejected_fallback(_below_floor_from_step_5(depth_pa), 40,
                                     with_pressures=with_pressures)
    assert first == (5 + run - 1, 'rejected_sample')


def test_one_deep_rejection_makes_the_whole_run_short() -> None:
    deep = FLOOR - SHIPPED.rejected_noise_depth_pa - 1e3

    def readings(k: int) -> tuple[float, float]:
        return ({5: FLOOR - 0.3e5, 6: deep, 7: FLOOR - 0.2e5}.get(k, P_TANK + 10.0 * k), 20e5)
    assert _first_rejected_fallback(readings, 40) == (7, 'rejected_sample')


def _ports_at_tank_with_transducer_noise(seed: int) -> object:
    rng = random.Random(seed)
    draws: dict[int, tuple[float, float]] = {}

    def readings(k: int) -> tuple[float, float]:
        if k not in draws:
            draws[k] = (P_TANK + rng.gauss(0.0, 0.625e5), P_TANK + rng.gauss(0.0, 0.625e5))
        return draws[k]
    return readings


def test_both_ports_at_tank_with_transducer_noise_do_not_fall_back() -> None:
    # 20 s at rest with the suites' 0.625 bar model: about 21 runs of >= 3 rejected steps
    # (each step rejected with probability 0.107), none of 10 (6.1e-4 per hour)
    steps = 20_000
    assert _first_rejected_fallback(_ports_at_tank_with_transducer_noise(1), steps) is None
    old_rule = replace(SHIPPED, rejected_noise_run_samples=SHIPPED.rejected_run_samples)
    first = _first_rejected_fallback(_ports_at_tank_with_transducer_noise(1), steps,
                                     params=old_rule)
    assert first is not None and first[1] == 'rejected_sample'


@pytest.mark.parametrize('change', [{'rejected_noise_depth_pa': 0.0},
                                    {'rejected_noise_depth_pa': math.inf},
                                    {'rejected_noise_run_samples': 2},
                                    {'p_work_valid_min_abs_pa': math.nan},
                                    {'p_work_valid_min_abs_pa': -1.0}])
def test_bad_rejection_parameters_are_a_value_error(change: dict[str, float]) -> None:
    with pytest.raises(ValueError, match=next(iter(change))):
        SupervisionParams(**change)  # type: ignore[arg-type]


def test_noise_measurement_matches_the_monitor_and_white_noise() -> None:
    import numpy as np  # noqa: PLC0415

    from boomstab_lab.noise_floor import rejections, second_difference_rms  # noqa: PLC0415

    rng = np.random.default_rng(4)
    sigma = 0.625e5  # Pa
    reading = 50e5 + rng.normal(0.0, sigma, 20_000)
    rms = second_difference_rms(reading, SHIPPED.noise_window_samples)
    assert math.isclose(float(np.sqrt(np.mean(rms ** 2))), math.sqrt(6) * sigma, rel_tol=0.03)
    # the monitor's statistic at the step the window is first full is the first element
    limit = float(rms[0]) * 0.999
    monitor = SensorMonitor(replace(SHIPPED, noise_rms_pa=limit))
    reasons = [monitor.check((float(r), 20e5), 0.0, step=k)
               for k, r in enumerate(reading[:SHIPPED.noise_window_samples + 2])]
    assert reasons[-1] == 'sensor_noise' and set(reasons[:-1]) == {None}
    published = np.column_stack([np.array([1e5, -1e5, -2e5, 1e5, -0.5e5, 1e5]),
                                 np.full(6, 2e5)])
    found = rejections(published, floor_pa=0.0, top_pa=400e5)
    assert (found.steps, found.longest_run, found.above_range) == (3, 2, 0)
    assert found.deepest_below_floor_pa == 2e5
