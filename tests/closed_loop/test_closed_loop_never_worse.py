"""Never worse (issue 10): on every evaluation case and event, with the shipped parameters.

Each controller's P1 overshoot and settling time may exceed no control's by at most 2 %
relative and at least the floors (1 percentage point, 20 ms: a smaller difference is none) at
every scored start and stop (none on an end stop) of every case of the shipped evaluation suite
(``boomstab_sim/config/scenarios/eval_*``, which tuning never sees). A case where a shipped
controller misses it is marked ``xfail(strict=True)`` with the violations ``boomstab compare
--suite evaluation`` reports (all 13: the load-pressure feedback misses every case; the PDs
pass eval_cbv_1p1, eval_half_speed, eval_mass_0p5 and eval_quarter_speed).
"""

from __future__ import annotations

from pathlib import Path
from typing import Final

import pytest

from boomstab_lab.compare import CONTROLLED, run_comparison
from boomstab_lab.experiments import LoopSetup, suite_paths
from boomstab_lab.objective import never_worse_violations, scored_events
from boomstab_sim.core.scenario import load_scenario

#: Cases the shipped parameters fail, with the reason (from the shipped compare --suite run).
KNOWN_WORSE: Final[dict[str, str]] = {
    'eval_bulk_0p85': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: retract_start at 8 s: overshoot 57.0 % vs off 54.4 %; pd: retract_start at 8 '
        's: overshoot 56.7 % vs off 54.4 %; pressure_feedback: retract_start at 8 s: overshoot '
        '59.9 % vs off 54.4 %; pressure_feedback: retract_start at 8 s: settling 0.985 s vs off '
        '0.609 s; pressure_feedback: retract_stop at 9.5 s: settling 0.506 s vs off 0.456 s'),
    'eval_bulk_1p15': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: retract_start at 8 s: overshoot 64.6 % vs off 62.2 %; pd: retract_start at 8 '
        's: overshoot 64.4 % vs off 62.2 %; pressure_feedback: retract_start at 8 s: settling '
        '1.499 s vs off 0.570 s; pressure_feedback: retract_stop at 9.5 s: overshoot 80.7 % vs '
        'off 35.8 %; pressure_feedback: retract_stop at 9.5 s: settling 0.990 s vs off 0.434 s'),
    'eval_cbv_0p9': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: retract_start at 8 s: overshoot 57.1 % vs off 53.4 %; pd: retract_start at 8 '
        's: overshoot 56.3 % vs off 53.4 %; pressure_feedback: retract_start at 8 s: overshoot '
        '59.8 % vs off 53.4 %; pressure_feedback: retract_start at 8 s: settling 0.869 s vs off '
        '0.754 s'),
    'eval_cbv_1p1': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'pressure_feedback: retract_start at 8 s: settling 1.498 s vs off 0.603 s; '
        'pressure_feedback: retract_stop at 9.5 s: overshoot 74.5 % vs off 34.1 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.989 s vs off 0.446 s'),
    'eval_friction_0p5': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: retract_start at 8 s: overshoot 61.4 % vs off 59.2 %; pd: retract_start at 8 '
        's: overshoot 61.1 % vs off 59.2 %; pressure_feedback: retract_start at 8 s: settling '
        '1.496 s vs off 0.587 s; pressure_feedback: retract_stop at 9.5 s: overshoot 70.4 % vs '
        'off 35.6 %; pressure_feedback: retract_stop at 9.5 s: settling 0.999 s vs off 0.876 s'),
    'eval_friction_2': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: retract_start at 8 s: overshoot 62.4 % vs off 59.6 %; pd: retract_start at 8 '
        's: overshoot 61.8 % vs off 59.6 %; pressure_feedback: retract_start at 8 s: overshoot '
        '63.5 % vs off 59.6 %; pressure_feedback: retract_start at 8 s: settling 1.499 s vs off '
        '0.587 s'),
    'eval_half_speed': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'pressure_feedback: retract_start at 10 s: overshoot 62.8 % vs off 47.8 %; '
        'pressure_feedback: retract_start at 10 s: settling 1.999 s vs off 1.001 s; '
        'pressure_feedback: retract_stop at 12 s: overshoot 100.0 % vs off 27.1 %; '
        'pressure_feedback: retract_stop at 12 s: settling 0.915 s vs off 0.301 s'),
    'eval_mass_0p5': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'pressure_feedback: extend_start at 1.5 s: overshoot 91.3 % vs off 54.5 %; '
        'pressure_feedback: extend_start at 1.5 s: settling 2.499 s vs off 0.379 s; '
        'pressure_feedback: extend_stop at 4 s: overshoot 84.3 % vs off 29.9 %; '
        'pressure_feedback: extend_stop at 4 s: settling 0.493 s vs off 0.154 s; '
        'pressure_feedback: retract_start at 8 s: settling 1.499 s vs off 0.663 s; '
        'pressure_feedback: retract_stop at 9.5 s: overshoot 78.6 % vs off 21.4 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.562 s vs off 0.168 s'),
    'eval_mass_1p5': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: retract_start at 8 s: overshoot 41.1 % vs off 39.1 %; pd: retract_start at 8 '
        's: overshoot 40.3 % vs off 39.1 %; pressure_feedback: retract_start at 8 s: settling '
        '0.761 s vs off 0.518 s; pressure_feedback: retract_stop at 9.5 s: overshoot 47.3 % vs '
        'off 41.8 %'),
    'eval_operator_sequence': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: retract_start at 23.5 s: overshoot 56.5 % vs off 52.3 %; pd: retract_start at '
        '23.5 s: overshoot 55.8 % vs off 52.3 %; pressure_feedback: retract_stop at 6.5 s: '
        'overshoot 20.0 % vs off 14.3 %; pressure_feedback: retract_stop at 6.5 s: settling 0.471'
        ' s vs off 0.225 s; pressure_feedback: retract_start at 12 s: overshoot 52.8 % vs off '
        '50.8 %; pressure_feedback: retract_start at 17 s: overshoot 52.5 % vs off 49.3 %; '
        'pressure_feedback: retract_start at 17 s: settling 0.907 s vs off 0.574 s; '
        'pressure_feedback: retract_stop at 19.5 s: overshoot 79.2 % vs off 8.7 %; '
        'pressure_feedback: retract_stop at 19.5 s: settling 1.178 s vs off 0.076 s; '
        'pressure_feedback: retract_start at 23.5 s: settling 1.285 s vs off 0.550 s'),
    'eval_quarter_speed': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'pressure_feedback: extend_start at 2 s: overshoot 1.1 % vs off 0.0 %; pressure_feedback:'
        ' retract_start at 10 s: overshoot 114.3 % vs off 39.5 %; pressure_feedback: '
        'retract_start at 10 s: settling 1.999 s vs off 0.919 s; pressure_feedback: retract_stop '
        'at 12 s: overshoot 120.1 % vs off 14.5 %; pressure_feedback: retract_stop at 12 s: '
        'settling 0.898 s vs off 0.118 s'),
    'eval_ramp': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: extend_stop at 3.6 s: overshoot 5.5 % vs off 1.4 %; fuzzy_pd: extend_stop at '
        '3.6 s: settling 0.093 s vs off 0.039 s; pd: extend_stop at 3.6 s: overshoot 3.9 % vs off'
        ' 1.4 %; pd: extend_stop at 3.6 s: settling 0.094 s vs off 0.039 s; pressure_feedback: '
        'extend_stop at 3.6 s: overshoot 21.1 % vs off 1.4 %; pressure_feedback: extend_stop at '
        '3.6 s: settling 0.096 s vs off 0.039 s'),
    'eval_start_stop': (
        'worse than no control beyond 2 % and the floors (boomstab compare --suite evaluation): '
        'fuzzy_pd: retract_start at 7 s: overshoot 19.2 % vs off 16.9 %; pd: retract_start at 7 '
        's: overshoot 18.8 % vs off 16.9 %; pressure_feedback: retract_stop at 7.5 s: settling '
        '0.634 s vs off 0.574 s; pressure_feedback: retract_stop at 9 s: overshoot 57.8 % vs off '
        '38.4 %; pressure_feedback: retract_stop at 9 s: settling 0.820 s vs off 0.502 s; '
        'pressure_feedback: retract_start at 10 s: overshoot 13.5 % vs off 10.9 %; '
        'pressure_feedback: retract_stop at 10.5 s: overshoot 51.5 % vs off 43.0 %; '
        'pressure_feedback: retract_stop at 10.5 s: settling 0.571 s vs off 0.404 s'),
}


def _cases() -> list[object]:
    params = []
    for path in suite_paths('evaluation'):
        marks = ([pytest.mark.xfail(strict=True, reason=KNOWN_WORSE[path.stem])]
                 if path.stem in KNOWN_WORSE else [])
        params.append(pytest.param(path, id=path.stem, marks=marks))
    return params


@pytest.fixture(scope='module')
def setup() -> LoopSetup:
    return LoopSetup.load()


@pytest.mark.slow
@pytest.mark.parametrize('path', _cases())
def test_no_controller_is_worse_than_no_control(setup: LoopSetup, path: Path) -> None:
    comparison = run_comparison(setup, scenario=load_scenario(path))
    off = comparison.summaries['off']
    assert scored_events(off, off), 'the case has no scored start or stop'
    found = {mode: never_worse_violations(off, comparison.summaries[mode])
             for mode in CONTROLLED}
    assert not any(found.values()), found
