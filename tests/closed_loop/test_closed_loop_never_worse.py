"""Never worse (issue 10): on every evaluation case and event, with the shipped parameters.

Each controller's P1 overshoot and settling time may exceed no control's by at most 2 %
(relative, plus the metrics' resolution: 0.1 percentage point, 1 ms) at every scored start and
stop of every case of the shipped evaluation suite (``boomstab_sim/config/scenarios/eval_*``,
which tuning never sees). A case where a shipped controller misses it is marked
``xfail(strict=True)`` with the violations ``boomstab compare --suite evaluation`` reports.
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
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 8 s: settling 0.636 s vs off 0.609 s; pd: retract_start at 8 s: '
        'settling 0.634 s vs off 0.609 s; pressure_feedback: extend_stop at 4 s: settling 2.600 s'
        ' vs off 0.363 s; pressure_feedback: retract_start at 8 s: settling 1.497 s vs off 0.609 '
        's; pressure_feedback: retract_stop at 9.5 s: overshoot 42.3 % vs off 33.6 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.999 s vs off 0.456 s'),
    'eval_bulk_1p15': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 8 s: settling 0.595 s vs off 0.570 s; pd: retract_start at 8 s: '
        'settling 0.592 s vs off 0.570 s; pressure_feedback: extend_stop at 4 s: overshoot 59.2 %'
        ' vs off 34.5 %; pressure_feedback: extend_stop at 4 s: settling 3.999 s vs off 0.341 s; '
        'pressure_feedback: retract_start at 8 s: settling 1.499 s vs off 0.570 s; '
        'pressure_feedback: retract_stop at 9.5 s: overshoot 98.2 % vs off 35.8 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.999 s vs off 0.434 s'),
    'eval_cbv_0p9': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 8 s: overshoot 54.6 % vs off 53.4 %; pd: retract_start at 8 s: '
        'overshoot 54.9 % vs off 53.4 %; pressure_feedback: extend_stop at 4 s: settling 3.999 s '
        'vs off 0.364 s; pressure_feedback: retract_start at 8 s: settling 1.499 s vs off 0.754 '
        's; pressure_feedback: retract_stop at 9.5 s: overshoot 103.2 % vs off 37.5 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.999 s vs off 0.438 s'),
    'eval_cbv_1p1': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 8 s: settling 0.627 s vs off 0.603 s; pd: retract_start at 8 s: '
        'settling 0.626 s vs off 0.603 s; pressure_feedback: extend_stop at 4 s: settling 1.637 s'
        ' vs off 0.358 s; pressure_feedback: retract_start at 8 s: settling 1.499 s vs off 0.603 '
        's; pressure_feedback: retract_stop at 9.5 s: overshoot 112.5 % vs off 34.1 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.999 s vs off 0.446 s'),
    'eval_friction_0p5': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 8 s: settling 0.612 s vs off 0.587 s; pd: retract_start at 8 s: '
        'settling 0.610 s vs off 0.587 s; pressure_feedback: extend_stop at 4 s: settling 3.999 s'
        ' vs off 0.617 s; pressure_feedback: retract_start at 8 s: settling 1.499 s vs off 0.587 '
        's; pressure_feedback: retract_stop at 9.5 s: overshoot 88.3 % vs off 35.6 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.999 s vs off 0.876 s'),
    'eval_friction_2': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 8 s: settling 0.611 s vs off 0.587 s; pd: retract_start at 8 s: '
        'settling 0.609 s vs off 0.587 s; pressure_feedback: extend_stop at 4 s: settling 1.776 s'
        ' vs off 0.192 s; pressure_feedback: retract_start at 8 s: settling 1.499 s vs off 0.587 '
        's; pressure_feedback: retract_stop at 9.5 s: overshoot 51.9 % vs off 34.0 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.999 s vs off 0.229 s'),
    'eval_half_speed': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 10 s: settling 1.033 s vs off 1.001 s; pd: retract_start at 10 s: '
        'settling 1.026 s vs off 1.001 s; pressure_feedback: extend_stop at 5 s: settling 2.616 s'
        ' vs off 0.227 s; pressure_feedback: retract_start at 10 s: overshoot 75.1 % vs off 47.8 '
        '%; pressure_feedback: retract_start at 10 s: settling 1.999 s vs off 1.001 s; '
        'pressure_feedback: retract_stop at 12 s: overshoot 96.9 % vs off 27.1 %; '
        'pressure_feedback: retract_stop at 12 s: settling 1.499 s vs off 0.301 s'),
    'eval_mass_0p5': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 8 s: settling 0.678 s vs off 0.663 s; pressure_feedback: extend_start '
        'at 1.5 s: overshoot 91.3 % vs off 54.5 %; pressure_feedback: extend_start at 1.5 s: '
        'settling 2.499 s vs off 0.379 s; pressure_feedback: extend_stop at 4 s: settling 2.160 s'
        ' vs off 0.154 s; pressure_feedback: retract_start at 8 s: settling 1.499 s vs off 0.663 '
        's; pressure_feedback: retract_stop at 9.5 s: overshoot 135.2 % vs off 21.4 %; '
        'pressure_feedback: retract_stop at 9.5 s: settling 0.887 s vs off 0.168 s'),
    'eval_mass_1p5': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 8 s: overshoot 44.1 % vs off 39.1 %; fuzzy_pd: retract_start at 8 s: '
        'settling 0.550 s vs off 0.518 s; pd: retract_start at 8 s: overshoot 44.0 % vs off 39.1 '
        '%; pd: retract_start at 8 s: settling 0.548 s vs off 0.518 s; pressure_feedback: '
        'extend_stop at 4 s: settling 1.127 s vs off 0.552 s; pressure_feedback: retract_start at'
        ' 8 s: settling 0.760 s vs off 0.518 s; pressure_feedback: retract_stop at 9.5 s: '
        'overshoot 64.4 % vs off 41.8 %; pressure_feedback: retract_stop at 9.5 s: settling 0.999'
        ' s vs off 0.736 s'),
    'eval_operator_sequence': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 12 s: overshoot 54.1 % vs off 50.8 %; fuzzy_pd: retract_start at 17 s: '
        'settling 0.588 s vs off 0.574 s; fuzzy_pd: retract_start at 23.5 s: overshoot 55.9 % vs '
        'off 52.3 %; fuzzy_pd: retract_start at 23.5 s: settling 0.573 s vs off 0.550 s; pd: '
        'retract_start at 12 s: overshoot 53.7 % vs off 50.8 %; pd: retract_start at 17 s: '
        'settling 0.587 s vs off 0.574 s; pd: retract_start at 23.5 s: overshoot 56.1 % vs off '
        '52.3 %; pd: retract_start at 23.5 s: settling 0.571 s vs off 0.550 s; pressure_feedback:'
        ' extend_stop at 4 s: settling 1.499 s vs off 0.407 s; pressure_feedback: retract_start '
        'at 5.5 s: overshoot 47.9 % vs off 44.2 %; pressure_feedback: retract_stop at 6.5 s: '
        'overshoot 42.1 % vs off 14.3 %; pressure_feedback: retract_stop at 6.5 s: settling 0.968'
        ' s vs off 0.225 s; pressure_feedback: retract_start at 12 s: overshoot 58.5 % vs off '
        '50.8 %; pressure_feedback: retract_start at 12 s: settling 0.574 s vs off 0.545 s; '
        'pressure_feedback: retract_stop at 13.2 s: overshoot 31.5 % vs off 28.8 %; '
        'pressure_feedback: retract_stop at 13.2 s: settling 1.299 s vs off 0.533 s; '
        'pressure_feedback: extend_start at 14.5 s: overshoot 17.1 % vs off 2.4 %; '
        'pressure_feedback: extend_stop at 16 s: settling 0.251 s vs off 0.228 s; '
        'pressure_feedback: retract_start at 17 s: overshoot 52.0 % vs off 49.3 %; '
        'pressure_feedback: retract_start at 17 s: settling 0.908 s vs off 0.574 s; '
        'pressure_feedback: retract_stop at 19.5 s: overshoot 99.1 % vs off 8.7 %; '
        'pressure_feedback: retract_stop at 19.5 s: settling 1.499 s vs off 0.076 s; '
        'pressure_feedback: extend_start at 21 s: overshoot 47.8 % vs off 24.3 %; '
        'pressure_feedback: extend_stop at 22 s: settling 1.499 s vs off 0.393 s; '
        'pressure_feedback: retract_start at 23.5 s: settling 1.297 s vs off 0.550 s; '
        'pressure_feedback: retract_stop at 24.8 s: overshoot 102.4 % vs off 36.5 %; '
        'pressure_feedback: retract_stop at 24.8 s: settling 1.699 s vs off 0.474 s'),
    'eval_quarter_speed': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'extend_start at 2 s: overshoot 0.2 % vs off 0.0 %; fuzzy_pd: retract_start at 10 s: '
        'settling 0.950 s vs off 0.919 s; pd: extend_start at 2 s: overshoot 0.1 % vs off 0.0 %; '
        'pd: retract_start at 10 s: settling 0.949 s vs off 0.919 s; pressure_feedback: '
        'extend_start at 2 s: overshoot 1.1 % vs off 0.0 %; pressure_feedback: extend_stop at 5 '
        's: settling 4.031 s vs off 0.082 s; pressure_feedback: retract_start at 10 s: overshoot '
        '121.7 % vs off 39.5 %; pressure_feedback: retract_start at 10 s: settling 1.999 s vs off'
        ' 0.919 s; pressure_feedback: retract_stop at 12 s: overshoot 216.9 % vs off 14.5 %; '
        'pressure_feedback: retract_stop at 12 s: settling 1.495 s vs off 0.118 s'),
    'eval_ramp': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'extend_stop at 3.6 s: overshoot 4.2 % vs off 1.4 %; fuzzy_pd: extend_stop at 3.6 s: '
        'settling 0.096 s vs off 0.039 s; fuzzy_pd: retract_stop at 9.6 s: overshoot 8.7 % vs off'
        ' 8.0 %; pd: extend_stop at 3.6 s: overshoot 3.4 % vs off 1.4 %; pd: extend_stop at 3.6 '
        's: settling 0.096 s vs off 0.039 s; pd: retract_stop at 9.6 s: overshoot 8.4 % vs off '
        '8.0 %; pressure_feedback: extend_stop at 3.6 s: overshoot 1.6 % vs off 1.4 %; '
        'pressure_feedback: extend_stop at 3.6 s: settling 2.858 s vs off 0.039 s; '
        'pressure_feedback: retract_stop at 9.6 s: overshoot 25.0 % vs off 8.0 %'),
    'eval_start_stop': (
        'worse than no control beyond 2 % (boomstab compare --suite evaluation): fuzzy_pd: '
        'retract_start at 7 s: overshoot 19.2 % vs off 16.9 %; pd: retract_start at 7 s: '
        'overshoot 19.2 % vs off 16.9 %; pressure_feedback: extend_stop at 3.2 s: settling 0.999 '
        's vs off 0.378 s; pressure_feedback: extend_stop at 4.8 s: settling 1.788 s vs off 0.408'
        ' s; pressure_feedback: retract_stop at 7.5 s: overshoot 70.9 % vs off 32.7 %; '
        'pressure_feedback: retract_stop at 7.5 s: settling 0.998 s vs off 0.574 s; '
        'pressure_feedback: retract_stop at 9 s: overshoot 98.8 % vs off 38.4 %; '
        'pressure_feedback: retract_stop at 9 s: settling 0.999 s vs off 0.502 s; '
        'pressure_feedback: retract_start at 10 s: overshoot 106.5 % vs off 10.9 %; '
        'pressure_feedback: retract_stop at 10.5 s: overshoot 65.9 % vs off 43.0 %; '
        'pressure_feedback: retract_stop at 10.5 s: settling 1.038 s vs off 0.404 s'),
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
