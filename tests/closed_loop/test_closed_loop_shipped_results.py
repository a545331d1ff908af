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
        'extend_start': (55.01, 0.331),
        'extend_stop': (35.32, 0.660),
        'retract_start': (68.87, 0.518),
        'retract_stop': (31.02, 0.790),
    },
    'pd': {
        'extend_start': (56.31, 0.326),
        'extend_stop': (23.84, 2.112),
        'retract_start': (71.27, 0.531),
        'retract_stop': (19.51, 0.672),
    },
    'fuzzy_pd': {
        'extend_start': (53.19, 0.273),
        'extend_stop': (22.08, 2.218),
        'retract_start': (71.85, 0.545),
        'retract_stop': (10.99, 0.649),
    },
    'pressure_feedback': {
        'extend_start': (50.88, 0.241),
        'extend_stop': (23.97, 1.413),
        'retract_start': (69.68, 0.517),
        'retract_stop': (57.38, 0.258),
    },
}
#: Paper targets the fuzzy PD meets: {event: (overshoot met, settling met)}.
FUZZY_MET: Final[dict[str, tuple[bool, bool]]] = {
    'extend_start': (False, False),
    'extend_stop': (True, False),
    'retract_start': (False, False),
    'retract_stop': (True, False),
}
#: Table 5: (real, imag) of the dominant pair, 1/s, per mode.
TABLE5: Final[dict[str, tuple[float, float]]] = {
    'off': (-6.749, 96.467),
    'fuzzy_pd': (-8.017, 99.988),
    'pd': (-6.740, 96.499),
    'pressure_feedback': (-21.853, 109.701),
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
        # Within 5 mm of no control, every mode on the vented-CBV machine.
        assert met[mode]['final_position_met'], mode
        assert met[mode]['valve_command_in_range'], mode


@pytest.mark.slow
def test_table5_of_every_mode_is_pinned() -> None:
    poles = table5_poles(LoopSetup.load())
    assert set(poles) == set(TABLE5)
    for mode, (real, imag) in TABLE5.items():
        assert poles[mode].real == pytest.approx(real, rel=0.01, abs=0.05), mode
        assert poles[mode].imag == pytest.approx(imag, rel=0.01), mode
