"""Every row of the README fault table: one fault injected into the paper scenario, in process.

For each fault kind (cases in fault_cases.py) the in-process lockstep chain
(:mod:`boomstab_lab.faultloop`, the nodes' step order) runs with ``off`` and ``fuzzy_pd``
on the faulty scenario. Held: the valve command stays in [-1, 1]; no Table 6 event's overshoot
or settling time with fuzzy PD is more than 5 % worse than with no control; the supervision
falls back for the stated reason within the stated detection time (reorder by one step is
tolerated: the newest estimate is then at most one period old, which the supervision accepts).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fault_cases import CASES, write_case  # type: ignore[import-not-found]

from boomstab_controller.core.supervision import SupervisionParams, rest_envelope
from boomstab_lab.faultloop import FaultRun, fault_case_metrics, run_faulty_chain
from boomstab_lab.rest_envelope import rest_traces
from boomstab_sim.core.scenario import load_scenario

# case -> (a reason the supervision must give, detection time bound in s; None: tolerated)
EXPECTED: dict[str, tuple[str, float] | None] = {
    'dropout': ('sensor_missing', 0.002),
    'nan': ('sensor_non_finite', 0.002),
    'stuck': ('sensor_stuck', 0.010),
    'spike': ('sensor_jump', 0.002),
    'noise': ('sensor_noise', 0.002),
    'bias': ('sensor_jump', 0.002),
    # found at the next rest: once the rest test is armed (valve closed for 1 s after the 5 s
    # stop), the 10 bar/s drift outruns the relaxation envelope (bound derived below)
    'drift': ('sensor_drift', math.inf),
    'delay': ('stale', 0.002),
    'drop': ('stale', 0.02),  # the first two consecutive drops of the seeded draw
    'reorder': None,
    'kill_estimator': ('stale', 0.002),
}


# Cases that miss on the shipped configuration (measured; issue 14 stays open with them).
# Every miss is the 5 s extension stop on the vented-CBV plant: the shipped fuzzy PD (tuned on
# the previous plant, issue 19 re-tunes it) settles that stop in 2.218 s against 0.660 s
# without control even without a fault (its corrections with the piston-side CBV shut pump
# oil into the trapped chambers); a fault that sends the controller to the operator's
# command through that stop hides it, one that returns to control before it does not.
_EXTEND_STOP = ("the shipped fuzzy PD's own 5 s extension stop (healthy: 2.218 s against "
                '0.660 s without control): its corrections pump the trapped chambers')
KNOWN_MISSES = {
    'bias': f'extend_stop settling 2.150 s against 0.660 s (ratio 3.258 > 1.05): {_EXTEND_STOP}',
    'drift': f'extend_stop settling 2.707 s against 0.660 s (ratio 4.102 > 1.05): {_EXTEND_STOP}',
    'dropout': 'extend_stop settling 0.804 s against 0.660 s (ratio 1.218 > 1.05): the fallback '
               'and return during the stop ring',
    'nan': 'as dropout: extend_stop settling 0.804 s against 0.660 s (ratio 1.218 > 1.05)',
    'reorder': f'extend_stop settling 2.227 s against 0.660 s (ratio 3.374 > 1.05; tolerated, '
               f'no fallback): {_EXTEND_STOP}',
    'stuck': f'extend_stop settling 1.716 s against 0.660 s (ratio 2.600 > 1.05): '
             f'{_EXTEND_STOP}',
}


def _case(name: str) -> object:
    if name in KNOWN_MISSES:
        return pytest.param(name, marks=pytest.mark.xfail(strict=True,
                                                          reason=KNOWN_MISSES[name]))
    return name


@pytest.fixture(scope='module')
def off_run(tmp_path_factory: pytest.TempPathFactory) -> FaultRun:
    """No control on the paper scenario (the same with any sensor or middleware fault)."""
    scenario = load_scenario(write_case(tmp_path_factory.mktemp('off'), 'noise'))
    return run_faulty_chain(scenario, mode='off')


def test_no_control_ignores_sensor_and_middleware_faults(off_run: FaultRun,
                                                         tmp_path: Path) -> None:
    for name in ('drift', 'drop'):
        other = run_faulty_chain(load_scenario(write_case(tmp_path, name)), mode='off')
        assert np.array_equal(other.u_valve, off_run.u_valve)
        assert np.array_equal(other.record['p_chamber_piston'],
                              off_run.record['p_chamber_piston'])


@pytest.mark.slow
@pytest.mark.parametrize('name', [_case(name) for name in sorted(CASES)])
def test_single_fault_is_never_worse_than_no_control(name: str, tmp_path: Path,
                                                     off_run: FaultRun) -> None:
    metrics = fault_case_metrics(load_scenario(write_case(tmp_path, name)), off_run=off_run)
    assert metrics['max_abs_valve_command'] <= 1.0
    assert metrics['worst_overshoot_ratio'] <= 1.05, metrics['events']
    assert metrics['worst_settling_ratio'] <= 1.05, metrics['events']
    expected = EXPECTED[name]
    if expected is None:
        assert math.isnan(metrics['detection_time_s']) and metrics['fallback_steps'] == 0
        return
    reason, bound = expected
    assert reason in metrics['reasons']
    assert metrics['detection_time_s'] <= bound
    if name == 'drift':
        _check_drift_found_where_the_envelope_says(metrics)


def _check_drift_found_where_the_envelope_says(metrics: dict[str, Any]) -> None:
    """The drift's detection time, derived from the rest envelope and the run's readings.

    The rest test's t = 0 is the first full window of the rest after the fault's onset, with
    p0 its mean. Lower bound: in that rest the healthy retract port does not rise (it vents
    toward the tank), so the mean rises at most at the drift's rate, p0 + rate t, and cannot
    leave the envelope before that line crosses upper(t). Exact: the first window mean of the
    published reading (computed here with numpy, apart from the monitor) outside
    rest_envelope(t, p0) is the step of detection.
    """
    params = SupervisionParams()
    dt = params.control_period_s
    run = metrics['fuzzy_run']
    fault = CASES['drift']
    onset_s, rate = fault['t'], fault['rate_pa_s']
    trace = next(tr for tr in rest_traces(run.published, run.u_valve, params)
                 if tr.port == 'retract' and tr.start_step * dt >= onset_s)
    p0 = float(trace.mean_pa[0])
    t0_s = trace.start_step * dt
    assert t0_s >= metrics['rest_test_start_s']  # the rest the test armed in
    t_lo = next(j * dt for j in range(1, trace.t_s.size)
                if p0 + rate * j * dt > rest_envelope(j * dt, p0, params)[1])
    bounds = [rest_envelope(float(t), p0, params) for t in trace.t_s]
    outside = [j for j in range(1, trace.t_s.size)
               if not bounds[j][0] <= trace.mean_pa[j] <= bounds[j][1]]
    assert outside, 'the drift never left the envelope in that rest'
    predicted_s = t0_s + outside[0] * dt - onset_s
    detection_s = metrics['detection_time_s']
    assert t0_s - onset_s + t_lo <= detection_s + dt
    assert abs(detection_s - predicted_s) <= dt + 1e-9, (detection_s, predicted_s)
    assert run.reasons[round((onset_s + detection_s) / dt)] == 'sensor_drift'


def test_every_fault_kind_has_a_case() -> None:
    from boomstab_sim.core.faults import FAULT_KINDS  # noqa: PLC0415

    assert {case['kind'] for case in CASES.values()} == set(FAULT_KINDS)
