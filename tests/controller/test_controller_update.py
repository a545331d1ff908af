"""Controller.update: modes, PD law, headroom, fallback and recovery, robustness properties."""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boomstab_controller.core.controller import (
    FALLBACK_REASONS,
    Controller,
    ControllerInput,
    ControllerOutput,
)
from boomstab_controller.core.params import ControllerParams

E = math.e
BASE = ControllerParams()


def sample(t: float = 1.0, *, x_error: float = 0.002, dx_error: float = -0.01,
           x_norm: float = 0.0, dx_norm: float = 0.0, degraded: bool = False) -> ControllerInput:
    return ControllerInput(t=t, x_error=x_error, dx_error=dx_error, x_error_norm=x_norm,
                           dx_error_norm=dx_norm, degraded=degraded)


def test_off_passes_the_headroom_scaled_operator_command() -> None:
    controller = Controller(replace(BASE, mode='off', command_headroom=0.8))
    out = controller.update(1.0, 0.5, sample())
    assert out.u_valve == pytest.approx(0.4)
    assert (out.kp, out.kd, out.correction, out.fallback) == (0.0, 0.0, 0.0, False)
    assert Controller(replace(BASE, mode='off')).update(1.0, 0.5, None).u_valve == 0.5


def test_fixed_pd_law_on_physical_errors() -> None:
    params = replace(BASE, mode='pd', kp_fixed=-20.0, kd_fixed=-3.0, command_headroom=0.8)
    out = Controller(params).update(1.0, 0.5, sample(x_error=0.002, dx_error=-0.01))
    correction = -20.0 * 0.002 + -3.0 * -0.01  # = -0.04 + 0.03 = -0.01
    assert out.correction == pytest.approx(correction)
    assert out.u_valve == pytest.approx(0.8 * 0.5 + correction)
    assert (out.kp, out.kd, out.fallback) == (-20.0, -3.0, False)


def test_fuzzy_pd_gains_at_the_origin_are_the_big_ends() -> None:
    params = replace(BASE, kp_min=-10.0, kp_max=-100.0, kd_min=-1.0, kd_max=-5.0)
    out = Controller(params).update(1.0, 0.0, sample(x_error=0.001, dx_error=0.0))
    big = 1 - E**-4  # only ZO/ZO fires, Kp B and Kd B
    assert out.kp == pytest.approx(-10.0 + big * (-90.0))
    assert out.kd == pytest.approx(-1.0 + big * (-4.0))
    assert out.correction == pytest.approx(out.kp * 0.001)


def test_fuzzy_pd_schedules_small_kd_at_large_error() -> None:
    out = Controller(BASE).update(1.0, 0.0, sample(x_norm=1.0, dx_norm=0.0))
    assert out.kd == pytest.approx(BASE.kd_max * E**-4)  # PB/ZO: Kd S
    assert out.kp == pytest.approx(BASE.kp_max * (1 - E**-4))  # PB/ZO: Kp B
    assert out.x_error_norm == 1.0


def test_scheduled_gains_surface_matches_update() -> None:
    controller = Controller(BASE)
    kp, kd = controller.scheduled_gains([0.3, -0.7], [0.1, 0.9])
    out = controller.update(1.0, 0.0, sample(x_norm=-0.7, dx_norm=0.9))
    assert out.kp == pytest.approx(float(kp[1]))
    assert out.kd == pytest.approx(float(kd[1]))


def test_correction_limit_and_valve_saturation() -> None:
    params = replace(BASE, mode='pd', kp_fixed=-100.0, kd_fixed=0.0, correction_limit=0.3)
    controller = Controller(params)
    assert controller.update(1.0, 0.0, sample(x_error=0.01)).correction == -0.3
    assert controller.update(1.0, 0.0, sample(x_error=-0.01)).correction == 0.3
    out = controller.update(1.0, 1.0, sample(x_error=-0.01))
    assert out.u_valve == 1.0 and out.correction == 0.3  # saturated at full scale


def test_headroom_gives_authority_at_full_command() -> None:
    params = replace(BASE, mode='pd', kp_fixed=0.0, kd_fixed=-3.0)
    stopping = sample(x_error=0.0, dx_error=-0.05)  # correction +0.15
    without = Controller(params).update(1.0, 1.0, stopping)
    with_headroom = Controller(replace(params, command_headroom=0.8)).update(1.0, 1.0, stopping)
    assert without.u_valve == 1.0  # the correction is lost in saturation
    assert with_headroom.u_valve == pytest.approx(0.95)


@pytest.mark.parametrize(('inputs', 'reason'), [
    (None, 'missing'),
    (sample(t=0.9), 'stale'),
    (sample(t=1.1), 'stale'),
    (sample(degraded=True), 'degraded'),
    (sample(x_error=math.nan), 'non_finite'),
    (sample(dx_norm=math.inf), 'non_finite'),
    (sample(t=math.nan), 'bad_time'),
    (sample(x_error=1e308, dx_error=-1e308), 'non_finite'),  # the correction overflows
])
def test_unusable_inputs_fall_back_to_the_operator(inputs: ControllerInput | None,
                                                   reason: str) -> None:
    controller = Controller(replace(BASE, command_headroom=0.9))
    out = controller.update(1.0, 0.5, inputs)
    assert out.fallback and out.fallback_reason == reason
    assert out.u_valve == pytest.approx(0.45)
    assert (out.kp, out.kd, out.correction) == (0.0, 0.0, 0.0)
    assert controller.diagnostics().by_reason[reason] == 1


def test_stale_timeout_boundary() -> None:
    controller = Controller(replace(BASE, stale_timeout_s=0.005))
    assert not controller.update(1.004, 0.0, sample(t=1.0)).fallback
    assert controller.update(1.006, 0.0, sample(t=1.0)).fallback_reason == 'stale'


def test_resumes_when_fresh_inputs_return_and_counts_entries() -> None:
    controller = Controller(BASE)
    outs = [controller.update(0.000, 0.2, sample(t=0.000)),
            controller.update(0.001, 0.2, None),
            controller.update(0.020, 0.2, sample(t=0.000)),
            controller.update(0.021, 0.2, sample(t=0.021)),
            controller.update(0.022, 0.2, sample(t=0.022, degraded=True)),
            controller.update(0.023, 0.2, sample(t=0.023))]
    assert [out.fallback for out in outs] == [False, True, True, False, True, False]
    stats = controller.diagnostics()
    assert (stats.updates, stats.fallback_updates, stats.fallback_entries) == (6, 3, 2)
    assert stats.by_reason == {'bad_time': 0, 'missing': 1, 'non_finite': 0, 'stale': 1,
                               'degraded': 1}
    controller.reset()
    assert controller.diagnostics().updates == 0


def test_operator_command_clipped_or_rejected_and_counted() -> None:
    controller = Controller(replace(BASE, mode='off'))
    assert controller.update(0.0, 1.7, None).u_operator == 1.0
    assert controller.update(0.0, -3.0, None).u_valve == -1.0
    rejected = controller.update(0.0, math.nan, None)
    assert (rejected.u_operator, rejected.u_valve) == (0.0, 0.0)
    assert controller.update(0.0, math.inf, None).u_valve == 0.0
    stats = controller.diagnostics()
    assert (stats.operator_clipped, stats.operator_rejected) == (2, 2)


def test_warnings_are_logged_at_powers_of_ten(caplog: pytest.LogCaptureFixture) -> None:
    controller = Controller(BASE)
    with caplog.at_level(logging.WARNING, logger='boomstab_controller.core.controller'):
        for step in range(12):
            controller.update(step * 1e-3, 0.0, None)
    messages = [record.getMessage() for record in caplog.records]
    assert len(messages) == 2
    assert 'missing' in messages[0] and 'occurrence 1' in messages[0]
    assert 'occurrence 10' in messages[1]


@dataclass(frozen=True)
class FakeEstimate:
    t: float
    x_error: float
    dx_error: float
    x_error_norm: float
    dx_error_norm: float
    degraded: bool
    x_hat: float = 0.1  # extra fields of the real Estimate are ignored


def test_input_from_an_estimate_like_object() -> None:
    estimate = FakeEstimate(t=2.0, x_error=0.001, dx_error=0.02, x_error_norm=0.1,
                            dx_error_norm=-0.2, degraded=False)
    inputs = ControllerInput.from_estimate(estimate)
    assert inputs == ControllerInput(t=2.0, x_error=0.001, dx_error=0.02, x_error_norm=0.1,
                                     dx_error_norm=-0.2, degraded=False)


any_float = st.floats(allow_nan=True, allow_infinity=True)


def check_output(out: ControllerOutput) -> None:
    for value in (out.u_valve, out.u_operator, out.kp, out.kd, out.correction,
                  out.x_error_norm, out.dx_error_norm):
        assert math.isfinite(value)
    assert -1.0 <= out.u_valve <= 1.0
    assert -1.0 <= out.u_operator <= 1.0
    assert out.fallback_reason in ('', *FALLBACK_REASONS)
    assert out.fallback == (out.fallback_reason != '')


@settings(max_examples=300, deadline=None)
@given(mode=st.sampled_from(['off', 'pd', 'fuzzy_pd']), t=any_float, u=any_float,
       t_in=any_float, x_error=any_float, dx_error=any_float, x_norm=any_float,
       dx_norm=any_float, degraded=st.booleans(), headroom=st.floats(0.05, 1.0),
       kp_fixed=st.floats(-1e300, 1e300), kd_fixed=st.floats(-1e300, 1e300))
def test_output_is_always_finite_and_in_range(mode: str, t: float, u: float, t_in: float,
                                              x_error: float, dx_error: float, x_norm: float,
                                              dx_norm: float, degraded: bool,
                                              headroom: float, kp_fixed: float,
                                              kd_fixed: float) -> None:
    params = replace(BASE, mode=mode, command_headroom=headroom, kp_fixed=kp_fixed,
                     kd_fixed=kd_fixed)
    controller = Controller(params)
    inputs = ControllerInput(t=t_in, x_error=x_error, dx_error=dx_error, x_error_norm=x_norm,
                             dx_error_norm=dx_norm, degraded=degraded)
    check_output(controller.update(t, u, inputs))
    check_output(controller.update(t, u, None))


@settings(max_examples=200, deadline=None)
@given(u=st.floats(-1.0, 1.0), x_error=st.floats(-0.05, 0.05), dx_error=st.floats(-1.0, 1.0),
       x_norm=st.floats(-1.0, 1.0), dx_norm=st.floats(-1.0, 1.0))
def test_valid_fresh_inputs_never_fall_back(u: float, x_error: float, dx_error: float,
                                            x_norm: float, dx_norm: float) -> None:
    params = replace(BASE, command_headroom=0.8, correction_limit=0.5)
    out = Controller(params).update(3.0, u, ControllerInput(
        t=3.0, x_error=x_error, dx_error=dx_error, x_error_norm=x_norm, dx_error_norm=dx_norm))
    assert not out.fallback
    assert abs(out.correction) <= 0.5
    assert out.u_valve == pytest.approx(max(-1.0, min(1.0, 0.8 * u + out.correction)))
    # gains stay inside their signed ranges
    assert params.kp_max <= out.kp <= params.kp_min
    assert params.kd_max <= out.kd <= params.kd_min


def test_update_accepts_an_estimate_like_object_directly() -> None:
    # The in-process closed loop passes the estimator's Estimate as it is.
    estimate = FakeEstimate(t=2.0, x_error=0.001, dx_error=0.02, x_error_norm=0.1,
                            dx_error_norm=-0.2, degraded=False)
    direct = Controller(BASE).update(2.0, 0.3, estimate)  # type: ignore[arg-type]
    converted = Controller(BASE).update(2.0, 0.3, ControllerInput.from_estimate(estimate))
    assert direct == converted and not direct.fallback
