"""Deadline accounting of a real-time loop: misses and command latency per control period.

Period k is the wall-clock interval ``[due_k, due_k + period_s)``, where ``due_k`` is when the
plant's schedule wanted step k (its start, not when the plant got round to it). The plant
publishes step k's pressures at ``published_k >= due_k``; the valve command answering period k
is the one stamped ``t_k``. Then:

- **deadline miss**: that command was not received by the end of period k,
  ``received_k > due_k + period_s``, or never (counted among the misses and apart as
  ``unanswered``);
- **command latency**: ``received_k - published_k`` (wall seconds), for every command that
  arrived, on time or late.

A period counts once its end has passed (:meth:`DeadlineAccount.summary` takes the clock), so a
summary taken mid-run does not count the period still open as missed. Latency percentiles are
nearest-rank (``p``-th percentile = the ``ceil(p/100 * n)``-th smallest sample), over every
received command.

No ROS, no clock of its own: the wall times are arguments (seconds of one monotonic clock), so
the accounting is tested with made-up times.
"""

from __future__ import annotations

import math
import re
from array import array
from dataclasses import asdict, dataclass
from typing import Final

__all__ = [
    'DeadlineAccount',
    'DeadlineSummary',
    'format_summary_line',
    'parse_summary_line',
    'percentile',
]

SUMMARY_PREFIX: Final = 'deadlines:'  # the plant's last line on stderr in real time
_DEFAULT_HORIZON: Final = 10_000  # periods a period waits for its command before giving up
_SLACK: Final = 1e-6  # [periods] rounding allowed where one period starts as the last ends


def percentile(sorted_values: array[float] | list[float], p: float) -> float:
    """Nearest-rank percentile of ascending ``sorted_values`` (NaN if there are none).

    Raises:
        ValueError: ``p`` outside [0, 100].
    """
    if not 0.0 <= p <= 100.0:
        raise ValueError(f'p: must be in [0, 100], got {p}')
    n = len(sorted_values)
    if n == 0:
        return math.nan
    rank = max(1, math.ceil(p / 100.0 * n))
    return float(sorted_values[rank - 1])


@dataclass(frozen=True, kw_only=True)
class DeadlineSummary:
    """The deadline figures of a run so far (see the module docstring).

    Attributes:
        period_s: Control period [s].
        periods: Periods whose end has passed.
        misses: Of those, the periods whose command was not received by the period's end.
        unanswered: Of the misses, the periods whose command has not been received at all.
        late_received: Commands received after their period's end (each also a miss).
        unexpected: Commands for no period started (a stamp the plant never published, or a
            second command for the same period).
        latency_p50_s: Median command latency [s] (NaN without a received command).
        latency_p99_s: 99th percentile command latency [s].
        latency_max_s: Largest command latency [s].
        slipped_periods: Periods that started after the previous one had ended (the loop
            itself was late: the schedule slipped, and plant time fell behind wall time).
        slip_s: Wall time lost to those slips [s].
    """

    period_s: float
    periods: int
    misses: int
    unanswered: int
    late_received: int
    unexpected: int
    latency_p50_s: float
    latency_p99_s: float
    latency_max_s: float
    slipped_periods: int = 0
    slip_s: float = 0.0

    @property
    def miss_fraction(self) -> float:
        """Misses per period (0 before the first period ended)."""
        return self.misses / self.periods if self.periods else 0.0

    def as_dict(self) -> dict[str, float | int]:
        """The fields and ``miss_fraction``, for /diagnostics and metrics.json."""
        return {**asdict(self), 'miss_fraction': self.miss_fraction}


class DeadlineAccount:
    """Counts deadline misses and command latencies of a real-time loop.

    Periods follow one another: period k is due no earlier than the end of period k-1 (a
    schedule that slips after an overrun, as the plant's, is fine), so once period k starts,
    every earlier period has ended.

    Args:
        period_s: Control period [s] (> 0).
        horizon_periods: How many periods after its own a period's command is still waited for;
            a command later than that counts as unexpected and its period stays unanswered
            (bounds the memory of a run whose controller went silent).

    Raises:
        ValueError: A period or horizon that is not positive.
    """

    def __init__(self, *, period_s: float, horizon_periods: int = _DEFAULT_HORIZON) -> None:
        if not (period_s > 0 and math.isfinite(period_s)):
            raise ValueError(f'period_s: must be a finite number > 0, got {period_s!r}')
        if horizon_periods < 1:
            raise ValueError(f'horizon_periods: must be >= 1, got {horizon_periods}')
        self.period_s = period_s
        self.horizon_periods = horizon_periods
        self._pending: dict[int, tuple[float, float]] = {}  # k -> (end, published), unanswered
        self._started = 0
        self._newest: tuple[int, float] | None = None  # (k, end) of the newest period
        self._newest_on_time = False  # the newest period was answered before its end
        self._on_time = 0
        self._late = 0
        self._unexpected = 0
        self._expired = 0  # periods forgotten past the horizon, never answered
        self._slipped = 0
        self._slip_s = 0.0
        self._latencies: array[float] = array('d')
        self._sorted = True

    def start_period(self, k: int, *, due_s: float, published_s: float) -> None:
        """Period k began: its step was due at ``due_s`` and published at ``published_s``.

        Raises:
            ValueError: A period started out of order, before the previous one ended, or
                published before it was due.
        """
        if self._newest is not None:
            newest_k, newest_end = self._newest
            if k <= newest_k:
                raise ValueError(f'period {k}: started after period {newest_k}')
            slack = _SLACK * self.period_s  # the rounding of due + period
            if due_s < newest_end - slack:
                raise ValueError(f'period {k}: due at {due_s} s, before period {newest_k} '
                                 f'ended ({newest_end} s)')
            if due_s > newest_end + slack:
                self._slipped += 1
                self._slip_s += due_s - newest_end
        if published_s < due_s:
            raise ValueError(f'period {k}: published at {published_s} s before it was due '
                             f'({due_s} s)')
        end_s = due_s + self.period_s
        self._newest = (k, end_s)
        self._newest_on_time = False
        self._started += 1
        self._pending[k] = (end_s, published_s)
        for old in [j for j in self._pending if j < k - self.horizon_periods]:
            del self._pending[old]
            self._expired += 1

    def command_received(self, k: int, *, received_s: float) -> None:
        """The command answering period k (stamp ``t_k``) was received at ``received_s``."""
        started = self._pending.pop(k, None)
        if started is None:
            self._unexpected += 1
            return
        end_s, published_s = started
        self._latencies.append(received_s - published_s)
        self._sorted = False
        if received_s <= end_s:
            self._on_time += 1
            if self._newest is not None and k == self._newest[0]:
                self._newest_on_time = True
        else:
            self._late += 1

    def summary(self, *, now_s: float) -> DeadlineSummary:
        """The figures of every period that ended by ``now_s``."""
        periods, on_time = self._started, self._on_time
        unanswered = self._expired + len(self._pending)
        if self._newest is not None and self._newest[1] > now_s:  # the newest is still open
            periods -= 1
            if self._newest_on_time:
                on_time -= 1
            elif self._newest[0] in self._pending:
                unanswered -= 1
        if not self._sorted:
            self._latencies = array('d', sorted(self._latencies))
            self._sorted = True
        values = self._latencies
        return DeadlineSummary(
            period_s=self.period_s, periods=periods, misses=periods - on_time,
            unanswered=unanswered, late_received=self._late, unexpected=self._unexpected,
            latency_p50_s=percentile(values, 50.0), latency_p99_s=percentile(values, 99.0),
            latency_max_s=float(values[-1]) if values else math.nan,
            slipped_periods=self._slipped, slip_s=self._slip_s)


def format_summary_line(summary: DeadlineSummary) -> str:
    """One line ``deadlines: periods=... misses=...`` (the plant prints it at the end)."""
    fields = ' '.join(f'{key}={value!r}' for key, value in asdict(summary).items())
    return f'{SUMMARY_PREFIX} {fields}'


_FIELD = re.compile(r'(\w+)=(\S+)')
_INT_FIELDS: Final = ('periods', 'misses', 'unanswered', 'late_received', 'unexpected',
                      'slipped_periods')


def parse_summary_line(line: str) -> DeadlineSummary | None:
    """The summary of a :func:`format_summary_line` line; None for any other line.

    Raises:
        ValueError: A ``deadlines:`` line with a missing or malformed field.
    """
    text = line.strip()
    if not text.startswith(SUMMARY_PREFIX):
        return None
    values = dict(_FIELD.findall(text[len(SUMMARY_PREFIX):]))
    try:
        return DeadlineSummary(
            period_s=float(values['period_s']),
            **{key: int(values[key]) for key in _INT_FIELDS},
            latency_p50_s=float(values['latency_p50_s']),
            latency_p99_s=float(values['latency_p99_s']),
            latency_max_s=float(values['latency_max_s']),
            slip_s=float(values['slip_s']))
    except (KeyError, ValueError) as exc:
        raise ValueError(f'malformed {SUMMARY_PREFIX} line {text!r}: {exc}') from exc
