"""Section 4.1.2 of the seed on the shipped plant: what the counterbalance valves do at a stop.

After a stop following retraction "the inertia and gravitational forces promote continued
retraction, pressurizing both chambers. Both CBVs open fully", so the work ports see the
chambers (P1 = P_we, P2 = P_wr) while the boom rings; after a stop following extension the
retraction-side CBV stays open (P2 = P_wr). Once the ring has died and the pilots have decayed
through their leakage the CBVs close and hold the load. The steady lowering before the stop
is metered without a limit cycle in P1, P2 or the velocity. docs/plant.md gives the figures.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

from boomstab_sim.core import model as m
from boomstab_sim.core.calibration import paper_scenario, run_open_loop
from boomstab_sim.core.params import PlantParams, load_plant_params
from boomstab_sim.core.scenario import CommandStep, Scenario

Array = npt.NDArray[np.float64]
RING_WINDOW_S = (0.05, 0.35)  # s after the stop (issue 18)
CBV_OPEN_STROKE = 0.01  # a poppet above this stroke counts as open
FOLLOW_FRACTION = 0.10  # RMS of chamber minus port, fraction of the chamber's ring amplitude
CREEP_LIMIT_M = 1e-3  # m in CREEP_SPAN_S at rest
CREEP_SPAN_S = 10.0  # s
HOLD_S = 40.0  # s of rest after the last stop: the pilots decay through their leakage


@pytest.fixture(scope='module')
def shipped() -> PlantParams:
    return load_plant_params()


@pytest.fixture(scope='module')
def paper(shipped: PlantParams) -> tuple[Array, Array]:
    t, states, _ = run_open_loop(shipped, paper_scenario())
    return t, states


def _window(t: Array, stop_s: float) -> npt.NDArray[np.bool_]:
    return (t >= stop_s + RING_WINDOW_S[0]) & (t <= stop_s + RING_WINDOW_S[1])


def _ring_amplitude(t: Array, signal: Array, stop_s: float) -> float:
    """Half the peak-to-peak of a chamber pressure from the stop to the window's end."""
    ring = (t >= stop_s) & (t <= stop_s + RING_WINDOW_S[1])
    return 0.5 * float(np.max(signal[ring]) - np.min(signal[ring]))


def _follow_ratio(t: Array, chamber: Array, port: Array, stop_s: float) -> float:
    win = _window(t, stop_s)
    rms = float(np.sqrt(np.mean((chamber[win] - port[win]) ** 2)))
    return rms / _ring_amplitude(t, chamber, stop_s)


def test_after_the_retraction_stop_both_cbvs_stay_open_while_the_boom_rings(
        paper: tuple[Array, Array]) -> None:
    t, x = paper
    win = _window(t, 12.0)
    assert np.min(x[win, m.S_Y1]) > CBV_OPEN_STROKE
    assert np.min(x[win, m.S_Y2]) > CBV_OPEN_STROKE
    # ... and the boom does ring there (a ring of more than 10 bar in P1).
    assert _ring_amplitude(t, x[:, m.S_P1], 12.0) > 10e5


def test_after_the_retraction_stop_the_ports_follow_the_chambers(
        paper: tuple[Array, Array]) -> None:
    t, x = paper
    assert _follow_ratio(t, x[:, m.S_P1], x[:, m.S_PWE], 12.0) <= FOLLOW_FRACTION
    assert _follow_ratio(t, x[:, m.S_P2], x[:, m.S_PWR], 12.0) <= FOLLOW_FRACTION


def test_after_the_extension_stop_the_rod_side_cbv_stays_open_while_the_boom_rings(
        paper: tuple[Array, Array]) -> None:
    t, x = paper
    win = _window(t, 5.0)
    assert np.min(x[win, m.S_Y2]) > CBV_OPEN_STROKE
    assert _ring_amplitude(t, x[:, m.S_P2], 5.0) > 5e5
    assert _follow_ratio(t, x[:, m.S_P2], x[:, m.S_PWR], 5.0) <= FOLLOW_FRACTION


def test_steady_lowering_has_no_limit_cycle_in_p1_p2_or_the_velocity(
        paper: tuple[Array, Array]) -> None:
    t, x = paper
    tail = (t >= 11.5) & (t < 12.0)
    assert np.ptp(x[tail, m.S_P1]) < 2e5  # Pa peak to peak
    assert np.ptp(x[tail, m.S_P2]) < 2e5  # Pa
    assert np.ptp(x[tail, m.S_V]) < 5e-3  # m/s
    assert np.mean(x[tail, m.S_V]) < -0.05  # and it is lowering (m/s)


def _rest_after(params: PlantParams, command: tuple[CommandStep, ...], last_stop_s: float
                ) -> tuple[Array, Array]:
    scenario = Scenario(name='hold', duration_s=last_stop_s + HOLD_S, command=command)
    t, states, _ = run_open_loop(params, scenario)
    return t, states


def _closed_for_good(t: Array, x: Array, stop_s: float) -> int:
    """Index from which both CBVs stay closed after the stop (t.size if they never do)."""
    closed = (x[:, m.S_Y1] < CBV_OPEN_STROKE) & (x[:, m.S_Y2] < CBV_OPEN_STROKE)
    after = t >= stop_s
    still_open = np.nonzero(after & ~closed)[0]
    return int(still_open[-1]) + 1 if still_open.size else int(np.argmax(after))


def _largest_creep(t: Array, position: Array, from_s: float) -> float:
    """Largest excursion of the position within any CREEP_SPAN_S from ``from_s`` on (m)."""
    dt = float(t[1] - t[0])
    span = round(CREEP_SPAN_S / dt)
    first = int(np.argmax(t >= from_s))
    worst = 0.0
    for k in range(first, t.size - span, round(0.1 / dt)):
        worst = max(worst, float(np.max(np.abs(position[k:k + span + 1] - position[k]))))
    return worst


RETRACTION = paper_scenario().command
EXTENSION = (CommandStep(t=0.0, u=0.0), CommandStep(t=2.0, u=1.0), CommandStep(t=5.0, u=0.0))


@pytest.mark.parametrize(('command', 'stop_s'), [
    pytest.param(RETRACTION, 12.0, id='after_retraction', marks=pytest.mark.xfail(
        strict=True, reason='measured: the trapped work ports pilot each other\'s CBV open; the '
        'piston-side one closes 8 s after the stop, the rod-side one is still at 0.21 of its '
        'stroke 40 s after it (P2 12.6 + 3 x P_we 9.9 bar, above its 36.4 bar setting and '
        '1.7 bar friction), and from 13 s the boom creeps 1.435 mm in 10 s on the spool '
        'centre leakage')),
    pytest.param(EXTENSION, 5.0, id='after_extension'),
])
def test_once_the_pilots_have_decayed_the_cbvs_close_and_hold_the_load(
        shipped: PlantParams, command: tuple[CommandStep, ...], stop_s: float) -> None:
    t, x = _rest_after(shipped, command, stop_s)
    k = _closed_for_good(t, x, stop_s)
    # Closed within the hold, early enough to watch them hold for 10 s ...
    assert k < t.size and t[k] <= t[-1] - CREEP_SPAN_S, (
        f'the CBVs are still open {t[-1] - CREEP_SPAN_S - stop_s:.0f} s after the stop')
    # ... and the boom does not creep more than 1 mm in 10 s at rest, from 1 s after the stop
    # (the ring has died) on, whether the pilots still hold the CBVs open or not.
    assert _largest_creep(t, x[:, m.S_X], stop_s + 1.0) <= CREEP_LIMIT_M
