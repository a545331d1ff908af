"""The shipped closed-loop results on the paper scenario, pinned: Table 6 and Table 5.

Regression pins of what ``boomstab compare`` prints with the shipped parameter files (plant,
estimator, controller) on ``paper.yaml``: P1 overshoot and settling time at all four events for
every mode, which paper targets the fuzzy PD meets, and Table 5's dominant pair for every mode.
A change to any core or file that moves these numbers must update them here and in the docs
(docs/tuning.md, the README's results) together.
"""

from __future__ import annotations

from typing import Final

import pytest

from boomstab_lab.compare import Comparison, run_comparison, targets
from boomstab_lab.experiments import LoopSetup
from boomstab_lab.poles import table5_poles
from boomstab_sim.core.paper import EVENT_NAMES

#: (overshoot %, settling s) per mode and event: ``boomstab compare`` on the shipped files.
TABLE6: Final[dict[str, dict[str, tuple[float, float]]]] = {
    'off': {
        'extend_start': (47.54, 0.432),
        'extend_stop': (33.11, 0.42),
        'retract_start': (58.3, 0.569),
        'retract_stop': (38.43, 0.487),
    },
    'pd': {
        'extend_start': (42.23, 0.367),
        'extend_stop': (16.2, 0.289),
        'retract_start': (58.55, 0.582),
        'retract_stop': (37.93, 0.426),
    },
    'fuzzy_pd': {
        'extend_start': (37.79, 0.31),
        'extend_stop': (14.95, 0.256),
        'retract_start': (58.18, 0.585),
        'retract_stop': (37.59, 0.444),
    },
    'pressure_feedback': {
        'extend_start': (31.43, 0.138),
        'extend_stop': (0.21, 0.063),
        'retract_start': (54.48, 0.583),
        'retract_stop': (40.81, 0.637),
    },
}
#: Paper targets the fuzzy PD meets: {event: (overshoot met, settling met)}.
FUZZY_MET: Final[dict[str, tuple[bool, bool]]] = {
    'extend_start': (True, False),
    'extend_stop': (True, True),
    'retract_start': (False, False),
    'retract_stop': (False, False),
}
#: Table 5: (real, imag) of the dominant pair, 1/s, per mode.
TABLE5: Final[dict[str, tuple[float, float]]] = {
    'off': (-6.515, 91.832),
    'fuzzy_pd': (-8.449, 93.842),
    'pd': (-6.510, 91.850),
    'pressure_feedback': (-21.414, 87.727),
}

OVERSHOOT_ABS_PCT: Final = 0.05  # percentage points: the report's resolution is 0.1
SETTLING_ABS_S: Final = 0.0015  # s: 1.5 control periods


@pytest.fixture(scope='module')
def comparison() -> Comparison:
    return run_comparison(LoopSetup.load())


@pytest.mark.slow
def test_table6_of_every_mode_is_pinned(comparison: Comparison) -> None:
    assert set(TABLE6) == set(comparison.summaries)
    for mode, summary in comparison.summaries.items():
        events = {e['name']: e for e in summary['events']}
        assert set(events) == set(EVENT_NAMES)
        for name, (overshoot, settling) in TABLE6[mode].items():
            assert events[name]['overshoot_pct'] == pytest.approx(
                overshoot, abs=OVERSHOOT_ABS_PCT), (mode, name)
            assert events[name]['settling_time_s'] == pytest.approx(
                settling, abs=SETTLING_ABS_S), (mode, name)


@pytest.mark.slow
def test_fuzzy_targets_met_and_limits(comparison: Comparison) -> None:
    met = targets(comparison)
    fuzzy = met['fuzzy_pd']
    assert {name: (e['overshoot_met'], e['settling_met'])
            for name, e in fuzzy['events'].items()} == FUZZY_MET
    for mode in ('pd', 'fuzzy_pd', 'pressure_feedback'):
        # Within 5 mm of no control: every mode (1.3-1.5 mm the PDs, 0.26 mm the load-pressure
        # feedback, which the gate stops at rest; docs/tuning.md section 6).
        assert met[mode]['final_position_met'], mode
        assert met[mode]['valve_command_in_range'], mode


@pytest.mark.slow
def test_table5_of_every_mode_is_pinned() -> None:
    poles = table5_poles(LoopSetup.load())
    assert set(poles) == set(TABLE5)
    for mode, (real, imag) in TABLE5.items():
        assert poles[mode].real == pytest.approx(real, rel=0.01, abs=0.05), mode
        assert poles[mode].imag == pytest.approx(imag, rel=0.01), mode
