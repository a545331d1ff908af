"""The gate on the shipped machine: no pressure ratchet into the trapped chambers, end stops.

Issue 19: a correction must not pump pressure into the chambers the counterbalance valves hold
shut: before every start after the first, P1 and P2 (truth) stay within 10 % of no control's.
The check itself is shown able to fail: a fixed PD at Kp -700 1/m (the issue's ratchet limit)
pumps both chambers far beyond it without the gate, and within it with the shipped gate. And
the stop after retraction of ``train_three_quarter_heavy`` is a landing on the end stop, which
the lab scores apart.
"""

from __future__ import annotations

import dataclasses
from typing import Final

import pytest

from boomstab_lab.experiments import Knobs, LoopSetup, run_knobs, run_summary, suite_paths
from boomstab_lab.objective import (
    RATCHET_LIMIT,
    end_stop_events,
    ratchet_violations,
    scored_events,
)
from boomstab_sim.core.scenario import Scenario, load_scenario

#: (mode, case) that the shipped parameters fail, with the measured reason.
KNOWN_RATCHET: Final[dict[tuple[str, str], str]] = {}


def _ratchet(setup: LoopSetup, knobs: Knobs, scenario: Scenario) -> list[str]:
    off = run_summary(run_knobs(setup, Knobs(mode='off'), scenario=scenario), mode='off',
                      command_headroom=1.0)
    run = run_summary(run_knobs(setup, knobs, scenario=scenario), mode=knobs.mode,
                      command_headroom=knobs.command_headroom)
    assert off['pre_start_pressures_pa'], 'the case has no second start'
    return ratchet_violations(off, run)


@pytest.fixture(scope='module')
def setup() -> LoopSetup:
    return LoopSetup.load()


def _case(name: str) -> Scenario:
    path = next(p for p in suite_paths('training') if p.stem == name)
    return load_scenario(path)


def _params() -> list[object]:
    out = []
    for mode in ('fuzzy_pd', 'pd'):
        for case in ('paper', 'train_three_quarter_heavy'):
            reason = KNOWN_RATCHET.get((mode, case))
            marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
            out.append(pytest.param(mode, case, id=f'{mode}-{case}', marks=marks))
    return out


@pytest.mark.slow
@pytest.mark.parametrize(('mode', 'case'), _params())
def test_shipped_corrections_do_not_ratchet_the_trapped_chambers(
        setup: LoopSetup, mode: str, case: str) -> None:
    assert RATCHET_LIMIT == 0.10
    assert _ratchet(setup, setup.shipped_knobs(mode), _case(case)) == []


@pytest.mark.slow
def test_a_high_gain_ratchets_ungated_and_the_gate_stops_it(setup: LoopSetup) -> None:
    """Kp -700 1/m (issue 19's ratchet limit): ungated, P1 and P2 before the 10 s start far
    beyond 10 % of no control's (the check can fail); gated as shipped, within it."""
    high = dataclasses.replace(setup.shipped_knobs('pd'), kp_fixed=-700.0, kd_fixed=0.0)
    ungated = _ratchet(setup, dataclasses.replace(high, gate_enabled=False), _case('paper'))
    assert [text.split()[0] for text in ungated] == ['P1', 'P2']
    assert _ratchet(setup, high, _case('paper')) == []


@pytest.mark.slow
def test_the_heavy_cases_retraction_stop_is_a_landing_on_the_end_stop(setup: LoopSetup) -> None:
    record = run_knobs(setup, Knobs(mode='off'), scenario=_case('train_three_quarter_heavy'))
    summary = run_summary(record, mode='off', command_headroom=1.0)
    assert [e['end_stop'] for e in summary['events']] == [False, False, False, True]
    assert [e.name for e in scored_events(summary, summary)] == [
        'extend_start', 'extend_stop', 'retract_start']
    assert [e.name for e in end_stop_events(summary, summary)] == ['retract_stop']
