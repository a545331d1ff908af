"""The score of a closed-loop run: Table 6 reductions against no control, and the targets.

Everything here reads run summaries (``boomstab_sim.core.run_record.summary_metrics`` dicts),
never records:
the paper's Table 6 rows, the relative reductions of P1 overshoot and settling time per event
against the ``off`` run of the same machine, the final-position shift, and :func:`objective`,
the cost the search minimises.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from boomstab_sim.core.paper import EVENT_NAMES, PAPER_NO_CONTROL, PAPER_PROPOSED

__all__ = [
    'FINAL_SHIFT_LIMIT_M',
    'NEVER_WORSE_PCT',
    'PAPER_REDUCTIONS',
    'ScoredEvent',
    'case_cost',
    'event_reductions',
    'event_table',
    'final_shift_m',
    'never_worse_violations',
    'reductions',
    'relative_reduction',
    'scored_events',
    'suite_cost',
]



def relative_reduction(before: float, after: float) -> float:
    """100 (before - after) / before; 0 when before is 0 and after is 0, -100 if only after."""
    if before > 0.0 and math.isfinite(before):
        return 100.0 * (before - after) / before
    return 0.0 if after <= 0.0 else -100.0


#: The paper's relative reductions per event: {event: (overshoot %, settling %)}
#: (17.4/30.2/18.1/47.1 % and 32.4/30.1/30.3/27.9 %): the targets, never loosened.
PAPER_REDUCTIONS: Final = {
    name: (relative_reduction(os_off, os_on), relative_reduction(ts_off, ts_on))
    for (name, os_off, ts_off), (_, os_on, ts_on) in zip(PAPER_NO_CONTROL, PAPER_PROPOSED,
                                                         strict=True)}

#: Largest allowed |final position (controlled) - final position (off)|, m (issue 4).
FINAL_SHIFT_LIMIT_M: Final = 5e-3

# Objective weights (reasoning: meeting each of the paper's reductions matters more than
# exceeding another one, so the shortfall weighs 10x the reward; a missed limit outweighs any
# reduction).
_W_REWARD: Final = 0.5  # per % of mean (capped) reduction
_W_SHORTFALL: Final = 5.0  # per % of mean shortfall against the paper's reduction
_W_SHIFT: Final = 20.0  # per mm beyond FINAL_SHIFT_LIMIT_M
_REDUCTION_CAP: Final = 90.0  # % (reasoning: a reduction beyond this is not rewarded further)
_REDUCTION_FLOOR: Final = -200.0  # % (reasoning: a run that is worse is bad; how much worse
# does not matter, and a near-zero P_final can make the percentage explode)


def event_table(summary: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    """{event name: (overshoot %, settling s)} of a run summary (first of each name)."""
    table: dict[str, tuple[float, float]] = {}
    for event in summary['events']:
        table.setdefault(event['name'], (float(event['overshoot_pct']),
                                         float(event['settling_time_s'])))
    return table


def event_reductions(off: Mapping[str, Any], run: Mapping[str, Any]
                     ) -> list[tuple[str, float, float, float]]:
    """Per event, paired by index (repeated names work): name, time, reductions in %.

    Returns:
        ``(name, t_s, overshoot reduction %, settling reduction %)`` in event order.
    """
    rows = []
    for ev_off, ev_run in zip(off['events'], run['events'], strict=False):
        rows.append((ev_off['name'], float(ev_off['t_s']),
                     relative_reduction(ev_off['overshoot_pct'], ev_run['overshoot_pct']),
                     relative_reduction(ev_off['settling_time_s'], ev_run['settling_time_s'])))
    return rows


def reductions(off: Mapping[str, Any], run: Mapping[str, Any]
               ) -> dict[str, tuple[float, float]]:
    """{event: (overshoot reduction %, settling reduction %)} of ``run`` against ``off``."""
    before = event_table(off)
    after = event_table(run)
    return {name: (relative_reduction(before[name][0], after[name][0]),
                   relative_reduction(before[name][1], after[name][1]))
            for name in before if name in after}


def final_shift_m(off: Mapping[str, Any], run: Mapping[str, Any]) -> float:
    """|final position of ``run`` - final position of ``off``| (m)."""
    return abs(float(run['final_position_m']) - float(off['final_position_m']))



#: Never worse: a controller's overshoot and settling time at any scored event may exceed no
#: control's by at most this much, relative (issue 10), plus the metric's resolution below.
NEVER_WORSE_PCT: Final = 2.0
#: Resolution of the two metrics, added to the 2 % so that a zero no-control value is not
#: "exceeded" by rounding: 0.1 percentage point of overshoot, one 1 ms control period of settling.
_RESOLUTION_OVERSHOOT_PCT: Final = 0.1
_RESOLUTION_SETTLING_S: Final = 1e-3
#: An event is scored when the command then holds for at least this long (s): the Table 6
#: metrics need a window that can settle (the 0.1 s steps of a ramp are not scored).
MIN_HOLD_S: Final = 0.5
_W_WORSE: Final = 5.0  # per % of mean worsening beyond NEVER_WORSE_PCT (as the shortfall)


@dataclass(frozen=True, kw_only=True)
class ScoredEvent:
    """One start or stop of a run beside the same event of the ``off`` run."""

    name: str
    t_s: float
    off_overshoot_pct: float
    overshoot_pct: float
    off_settling_s: float
    settling_s: float

    @property
    def overshoot_reduction_pct(self) -> float:
        """Relative reduction of the overshoot against off (%)."""
        return relative_reduction(self.off_overshoot_pct, self.overshoot_pct)

    @property
    def settling_reduction_pct(self) -> float:
        """Relative reduction of the settling time against off (%)."""
        return relative_reduction(self.off_settling_s, self.settling_s)

    @property
    def overshoot_worse(self) -> bool:
        """Overshoot above off's by more than 2 % relative (plus the resolution)."""
        return self.overshoot_pct > (self.off_overshoot_pct * (1 + NEVER_WORSE_PCT / 100)
                                     + _RESOLUTION_OVERSHOOT_PCT)

    @property
    def settling_worse(self) -> bool:
        """Settling time above off's by more than 2 % relative (plus the resolution)."""
        return self.settling_s > (self.off_settling_s * (1 + NEVER_WORSE_PCT / 100)
                                  + _RESOLUTION_SETTLING_S)


def scored_events(off: Mapping[str, Any], run: Mapping[str, Any]) -> list[ScoredEvent]:
    """The starts and stops of ``run`` paired by index with ``off``'s (held >= 0.5 s)."""
    events_off = list(off['events'])
    rows: list[ScoredEvent] = []
    for index, (ev_off, ev_run) in enumerate(zip(events_off, run['events'], strict=False)):
        if ev_off['name'] not in EVENT_NAMES:
            continue
        t_next = (float(events_off[index + 1]['t_s']) if index + 1 < len(events_off)
                  else math.inf)
        if t_next - float(ev_off['t_s']) < MIN_HOLD_S:
            continue
        rows.append(ScoredEvent(
            name=ev_off['name'], t_s=float(ev_off['t_s']),
            off_overshoot_pct=float(ev_off['overshoot_pct']),
            overshoot_pct=float(ev_run['overshoot_pct']),
            off_settling_s=float(ev_off['settling_time_s']),
            settling_s=float(ev_run['settling_time_s'])))
    return rows


def never_worse_violations(off: Mapping[str, Any], run: Mapping[str, Any]) -> list[str]:
    """Every scored event and metric where ``run`` is worse than ``off`` beyond 2 %."""
    out = []
    for event in scored_events(off, run):
        if event.overshoot_worse:
            out.append(f'{event.name} at {event.t_s:g} s: overshoot {event.overshoot_pct:.1f} % '
                       f'vs off {event.off_overshoot_pct:.1f} %')
        if event.settling_worse:
            out.append(f'{event.name} at {event.t_s:g} s: settling {event.settling_s:.3f} s '
                       f'vs off {event.off_settling_s:.3f} s')
    return out


def case_cost(off: Mapping[str, Any], run: Mapping[str, Any]) -> float:
    """Cost of one case of a suite against ``off`` on the same machine (lower is better).

    ``-0.5 mean(r) + 5 mean(max(0, target - r)) + 5 mean(max(0, -r - 2))`` over the 2
    relative reductions r (%) of every scored event, each clipped to [-200, 90] and its target
    the paper's reduction for that kind of event, ``+ 20`` per mm of final-position shift
    beyond 5 mm, ``+ 1000`` if the valve command left [-1, 1], ``+ 10`` if the controller fell
    back.
    """
    events = scored_events(off, run)
    gains: list[float] = []
    shortfall: list[float] = []
    worse: list[float] = []
    for event in events:
        target_os, target_ts = PAPER_REDUCTIONS[event.name]
        for raw, target in ((event.overshoot_reduction_pct, target_os),
                            (event.settling_reduction_pct, target_ts)):
            got = max(raw, _REDUCTION_FLOOR)
            gains.append(min(got, _REDUCTION_CAP))
            shortfall.append(max(0.0, target - got))
            worse.append(max(0.0, -got - NEVER_WORSE_PCT))
    cost = 0.0
    if events:
        cost = (-_W_REWARD * float(np.mean(gains)) + _W_SHORTFALL * float(np.mean(shortfall))
                + _W_WORSE * float(np.mean(worse)))
    return cost + _penalties(off, run)


def _penalties(off: Mapping[str, Any], run: Mapping[str, Any]) -> float:
    # No term for a clipped correction: the controller clips to the valve's range by design
    # (at full command it can then only remove flow); the valve's range itself is a limit.
    cost = _W_SHIFT * max(0.0, (final_shift_m(off, run) - FINAL_SHIFT_LIMIT_M) * 1e3)
    if float(run['max_abs_valve_command']) > 1.0:
        cost += 1e3
    if int(run.get('fallback_samples', 0)) > 0:
        cost += 10.0
    return cost


def suite_cost(pairs: Sequence[tuple[Mapping[str, Any], Mapping[str, Any]]]) -> float:
    """Mean :func:`case_cost` over a suite's (off, run) summaries."""
    return float(np.mean([case_cost(off, run) for off, run in pairs]))
