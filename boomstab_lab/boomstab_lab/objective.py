"""The score of a closed-loop run: Table 6 reductions against no control, and the targets.

Everything here reads run summaries (``boomstab_sim.core.run_record.summary_metrics`` dicts),
never records:
the paper's Table 6 rows, the relative reductions of P1 overshoot and settling time per event
against the ``off`` run of the same machine (with absolute floors below which a difference is
no difference), the end-stop events scored apart, the final-position shift, and
:func:`case_cost_terms`, the cost the search minimises, term by term.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from boomstab_sim.core.paper import EVENT_NAMES, PAPER_NO_CONTROL, PAPER_PROPOSED

__all__ = [
    'COST_TERMS',
    'END_STOP_FLOOR_PA',
    'FINAL_SHIFT_LIMIT_M',
    'NEVER_WORSE_PCT',
    'OVERSHOOT_FLOOR_PCT',
    'PAPER_REDUCTIONS',
    'RATCHET_LIMIT',
    'SETTLING_FLOOR_S',
    'EndStopEvent',
    'ScoredEvent',
    'case_cost',
    'case_cost_terms',
    'end_stop_events',
    'event_reductions',
    'event_table',
    'final_shift_m',
    'floored_reduction',
    'never_worse_violations',
    'ratchet_violations',
    'reductions',
    'relative_reduction',
    'scored_events',
    'suite_cost',
    'suite_cost_terms',
]



def relative_reduction(before: float, after: float) -> float:
    """100 (before - after) / before; 0 when before is 0 and after is 0, -100 if only after."""
    if before > 0.0 and math.isfinite(before):
        return 100.0 * (before - after) / before
    return 0.0 if after <= 0.0 else -100.0


#: Absolute floors of the comparison with no control: a difference of the P1 overshoot below
#: 1 percentage point, or of the settling time below 20 ms, counts as no difference, both for
#: never-worse and for the relative reductions. Reasoning: where no control settles in
#: 39-82 ms or overshoots 0.0 % (ramps, quarter speed), a 30 ms or 0.2-point difference is a
#: relative change of -50 to -200 %: the ratio is ill-conditioned, not the machine worse. 20 ms
#: is a third of the boom mode's 63 ms period (about 100 rad/s, seed Table 5), 1 point of
#: overshoot 1-2 bar of P1 at the paper's 60-180 bar levels.
OVERSHOOT_FLOOR_PCT: Final = 1.0
SETTLING_FLOOR_S: Final = 0.020


def floored_reduction(before: float, after: float, *, floor: float) -> float:
    """:func:`relative_reduction`, 0 where ``|after - before| < floor`` (no difference)."""
    if math.isfinite(before) and math.isfinite(after) and abs(after - before) < floor:
        return 0.0
    return relative_reduction(before, after)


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
    """{event name: (overshoot %, settling s)} of a run summary (first of each name).

    End-stop events (``end_stop`` true) are skipped: they are not Table 6 events.
    """
    table: dict[str, tuple[float, float]] = {}
    for event in summary['events']:
        if event.get('end_stop', False):
            continue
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
                     floored_reduction(ev_off['overshoot_pct'], ev_run['overshoot_pct'],
                                       floor=OVERSHOOT_FLOOR_PCT),
                     floored_reduction(ev_off['settling_time_s'], ev_run['settling_time_s'],
                                       floor=SETTLING_FLOOR_S)))
    return rows


def reductions(off: Mapping[str, Any], run: Mapping[str, Any]
               ) -> dict[str, tuple[float, float]]:
    """{event: (overshoot reduction %, settling reduction %)} of ``run`` against ``off``.

    The first Table 6 event of each name (end-stop events skipped), with the floors.
    """
    before = event_table(off)
    after = event_table(run)
    return {name: (floored_reduction(before[name][0], after[name][0],
                                     floor=OVERSHOOT_FLOOR_PCT),
                   floored_reduction(before[name][1], after[name][1], floor=SETTLING_FLOOR_S))
            for name in before if name in after}


def final_shift_m(off: Mapping[str, Any], run: Mapping[str, Any]) -> float:
    """|final position of ``run`` - final position of ``off``| (m)."""
    return abs(float(run['final_position_m']) - float(off['final_position_m']))



#: Never worse: at any scored event a controller's overshoot and settling time may exceed no
#: control's by at most this much relative (issue 10), and by at least the floors above
#: (a smaller difference is none): worse = ``after - before > max(floor, 2 % of before)``.
NEVER_WORSE_PCT: Final = 2.0
#: An event is scored when the command then holds for at least this long (s): the Table 6
#: metrics need a window that can settle (the 0.1 s steps of a ramp are not scored).
MIN_HOLD_S: Final = 0.5
_W_WORSE: Final = 5.0  # per % of mean worsening beyond NEVER_WORSE_PCT (as the shortfall)
#: End-stop events: a difference of P1 below this counts as none (Pa). Reasoning: 1.6 times the
#: transducer model's 0.625 bar noise (docs/tuning.md), well below the 35 bar pumped against a
#: stop that made this term necessary (issue 19).
END_STOP_FLOOR_PA: Final = 1e5
_W_END_STOP: Final = 1.0  # per bar of P1 added at an end stop (level shift + extra excursion)
_BAR: Final = 1e5  # Pa per bar

#: No pressure ratchet (issue 19): before every start after the first, each chamber pressure
#: within this fraction of no control's (gauge).
RATCHET_LIMIT: Final = 0.10
_W_RATCHET: Final = 5.0  # per % beyond the limit (as a missed target)

#: The terms of :func:`case_cost_terms`, in print order.
COST_TERMS: Final = ('reward', 'shortfall', 'worse', 'end_stop', 'ratchet', 'shift',
                     'valve_range', 'fallback')


def _worse(before: float, after: float, floor: float) -> bool:
    # 1e-9 relative: a difference of exactly the allowance (in decimal) is allowed.
    allowance = max(floor, before * NEVER_WORSE_PCT / 100.0)
    return after - before > allowance * (1.0 + 1e-9)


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
        """Relative reduction of the overshoot against off (%), 0 within the floor."""
        return floored_reduction(self.off_overshoot_pct, self.overshoot_pct,
                                 floor=OVERSHOOT_FLOOR_PCT)

    @property
    def settling_reduction_pct(self) -> float:
        """Relative reduction of the settling time against off (%), 0 within the floor."""
        return floored_reduction(self.off_settling_s, self.settling_s, floor=SETTLING_FLOOR_S)

    @property
    def overshoot_worse(self) -> bool:
        """Overshoot above off's by more than 2 % relative and more than 1 point."""
        return _worse(self.off_overshoot_pct, self.overshoot_pct, OVERSHOOT_FLOOR_PCT)

    @property
    def settling_worse(self) -> bool:
        """Settling time above off's by more than 2 % relative and more than 20 ms."""
        return _worse(self.off_settling_s, self.settling_s, SETTLING_FLOOR_S)


@dataclass(frozen=True, kw_only=True)
class EndStopEvent:
    """A start or stop on an end stop (not a Table 6 event), beside off's.

    Scored on the P1 the controller adds there: the shift of P1's final level and the growth of
    its largest deviation from it (Pa), each beyond :data:`END_STOP_FLOOR_PA`.
    """

    name: str
    t_s: float
    off_p_final_pa: float
    p_final_pa: float
    off_excursion_pa: float
    excursion_pa: float

    @property
    def added_pa(self) -> float:
        """P1 added against the stop beyond the floor (Pa, >= 0)."""
        level = max(0.0, abs(self.p_final_pa - self.off_p_final_pa) - END_STOP_FLOOR_PA)
        swing = max(0.0, self.excursion_pa - self.off_excursion_pa - END_STOP_FLOOR_PA)
        return level + swing


def _pairs(off: Mapping[str, Any], run: Mapping[str, Any]
           ) -> list[tuple[dict[str, Any], dict[str, Any], bool]]:
    """Starts and stops held >= 0.5 s, paired by index: (off's, run's, on an end stop)."""
    events_off = list(off['events'])
    rows = []
    for index, (ev_off, ev_run) in enumerate(zip(events_off, run['events'], strict=False)):
        if ev_off['name'] not in EVENT_NAMES:
            continue
        t_next = (float(events_off[index + 1]['t_s']) if index + 1 < len(events_off)
                  else math.inf)
        if t_next - float(ev_off['t_s']) < MIN_HOLD_S:
            continue
        on_stop = bool(ev_off.get('end_stop', False) or ev_run.get('end_stop', False))
        rows.append((ev_off, ev_run, on_stop))
    return rows


def scored_events(off: Mapping[str, Any], run: Mapping[str, Any]) -> list[ScoredEvent]:
    """The Table 6 events of ``run`` beside ``off``'s, none on an end stop.

    Starts and stops held >= 0.5 s, paired by index; those on an end stop are
    :func:`end_stop_events`.
    """
    return [ScoredEvent(
        name=ev_off['name'], t_s=float(ev_off['t_s']),
        off_overshoot_pct=float(ev_off['overshoot_pct']),
        overshoot_pct=float(ev_run['overshoot_pct']),
        off_settling_s=float(ev_off['settling_time_s']),
        settling_s=float(ev_run['settling_time_s']))
        for ev_off, ev_run, on_stop in _pairs(off, run) if not on_stop]


def _excursion_pa(event: Mapping[str, Any]) -> float:
    """Largest |P1 - P_final| of an event (Pa), from its level reading."""
    level = event.get('overshoot_level_pct')
    p_final = float(event.get('p_final_pa', 0.0))
    if level is None or not math.isfinite(float(level)):
        return 0.0
    return abs(p_final) * float(level) / 100.0


def end_stop_events(off: Mapping[str, Any], run: Mapping[str, Any]) -> list[EndStopEvent]:
    """The starts and stops held >= 0.5 s at which either run sits on an end stop."""
    return [EndStopEvent(
        name=ev_off['name'], t_s=float(ev_off['t_s']),
        off_p_final_pa=float(ev_off.get('p_final_pa', 0.0)),
        p_final_pa=float(ev_run.get('p_final_pa', 0.0)),
        off_excursion_pa=_excursion_pa(ev_off), excursion_pa=_excursion_pa(ev_run))
        for ev_off, ev_run, on_stop in _pairs(off, run) if on_stop]


def _ratchet_excess(off: Mapping[str, Any], run: Mapping[str, Any]
                   ) -> list[tuple[float, str, float, float, float]]:
    """Per start and chamber: (t, name, off's Pa, run's Pa, % beyond the 10 % limit)."""
    rows = []
    for (t_s, p1_off, p2_off), (_, p1, p2) in zip(off.get('pre_start_pressures_pa', []),
                                                  run.get('pre_start_pressures_pa', []),
                                                  strict=False):
        for name, ref, got in (('P1', p1_off, p1), ('P2', p2_off, p2)):
            relative = abs(got - ref) / max(abs(ref), END_STOP_FLOOR_PA)
            rows.append((float(t_s), name, float(ref), float(got),
                         100.0 * (relative - RATCHET_LIMIT)))
    return rows


def ratchet_violations(off: Mapping[str, Any], run: Mapping[str, Any]) -> list[str]:
    """Every start before which P1 or P2 differs from no control's by more than 10 %."""
    return [f'{name} before the start at {t_s:g} s: {got / _BAR:.1f} bar vs off '
            f'{ref / _BAR:.1f} bar'
            for t_s, name, ref, got, excess in _ratchet_excess(off, run) if excess > 0.0]


def never_worse_violations(off: Mapping[str, Any], run: Mapping[str, Any]) -> list[str]:
    """Every scored event and metric where ``run`` is worse than ``off`` beyond the limits."""
    out = []
    for event in scored_events(off, run):
        if event.overshoot_worse:
            out.append(f'{event.name} at {event.t_s:g} s: overshoot {event.overshoot_pct:.1f} % '
                       f'vs off {event.off_overshoot_pct:.1f} %')
        if event.settling_worse:
            out.append(f'{event.name} at {event.t_s:g} s: settling {event.settling_s:.3f} s '
                       f'vs off {event.off_settling_s:.3f} s')
    return out


def case_cost_terms(off: Mapping[str, Any], run: Mapping[str, Any]) -> dict[str, float]:
    """The cost of one case against ``off`` on the same machine, term by term (sum = cost).

    Over the 2 floored relative reductions r (%) of every scored (Table 6) event, each clipped
    to [-200, 90] and its target the paper's reduction for that kind of event:
    ``reward = -0.5 mean(r)``, ``shortfall = 5 mean(max(0, target - r))``,
    ``worse = 5 mean(max(0, -r - 2))``; ``end_stop`` = 1 per bar of P1 added at an end-stop
    event (mean over those events); ``shift`` = 20 per mm of final-position shift beyond 5 mm;
    ``ratchet`` = 5 per % by which a chamber pressure before a later start differs from no
    control's beyond 10 % (mean over those starts of the worse chamber);
    ``valve_range`` = 1000 if the valve command left [-1, 1]; ``fallback`` = 10 if the
    controller fell back.
    """
    gains: list[float] = []
    shortfall: list[float] = []
    worse: list[float] = []
    for event in scored_events(off, run):
        target_os, target_ts = PAPER_REDUCTIONS[event.name]
        for raw, target in ((event.overshoot_reduction_pct, target_os),
                            (event.settling_reduction_pct, target_ts)):
            got = max(raw, _REDUCTION_FLOOR)
            gains.append(min(got, _REDUCTION_CAP))
            shortfall.append(max(0.0, target - got))
            worse.append(max(0.0, -got - NEVER_WORSE_PCT))
    stops = end_stop_events(off, run)
    terms = dict.fromkeys(COST_TERMS, 0.0)
    if gains:
        terms['reward'] = -_W_REWARD * float(np.mean(gains))
        terms['shortfall'] = _W_SHORTFALL * float(np.mean(shortfall))
        terms['worse'] = _W_WORSE * float(np.mean(worse))
    if stops:
        terms['end_stop'] = _W_END_STOP * float(np.mean([e.added_pa for e in stops])) / _BAR
    excess = _ratchet_excess(off, run)
    if excess:
        worst: dict[float, float] = {}
        for t_s, _, _, _, over in excess:
            worst[t_s] = max(worst.get(t_s, 0.0), over)
        terms['ratchet'] = _W_RATCHET * float(np.mean([max(0.0, v) for v in worst.values()]))
    # No term for a clipped correction: the controller clips to the valve's range by design
    # (at full command it can then only remove flow); the valve's range itself is a limit.
    terms['shift'] = _W_SHIFT * max(0.0, (final_shift_m(off, run) - FINAL_SHIFT_LIMIT_M) * 1e3)
    terms['valve_range'] = 1e3 if float(run['max_abs_valve_command']) > 1.0 else 0.0
    terms['fallback'] = 10.0 if int(run.get('fallback_samples', 0)) > 0 else 0.0
    return terms


def case_cost(off: Mapping[str, Any], run: Mapping[str, Any]) -> float:
    """The sum of :func:`case_cost_terms` (lower is better)."""
    return float(sum(case_cost_terms(off, run).values()))


def suite_cost_terms(pairs: Sequence[tuple[Mapping[str, Any], Mapping[str, Any]]]
                     ) -> dict[str, float]:
    """Each term of :func:`case_cost_terms`, averaged over a suite's (off, run) summaries."""
    per_case = [case_cost_terms(off, run) for off, run in pairs]
    return {name: float(np.mean([terms[name] for terms in per_case])) for name in COST_TERMS}


def suite_cost(pairs: Sequence[tuple[Mapping[str, Any], Mapping[str, Any]]]) -> float:
    """Mean :func:`case_cost` over a suite's (off, run) summaries."""
    return float(sum(suite_cost_terms(pairs).values()))
